#pragma once
// Per-instance facts of per-vertex ground truth (GroundTruth in og/io/dataset.hpp).
#include <cstdint>
#include <map>
#include <span>

namespace og {

/// Class of each instance: the most frequent class id among its vertices, ties → the smallest
/// id; class 0 counts like any other. Instance 0 (unannotated) is skipped. When `counted` is not
/// empty, only vertices with counted[v] != 0 vote (an instance with none is left out). Throws
/// InputError when semantic (or a non-empty counted) differs in size from instance.
std::map<std::uint32_t, std::uint32_t> majorityClassPerInstance(
    std::span<const std::uint32_t> instance, std::span<const std::uint32_t> semantic,
    std::span<const std::uint8_t> counted = {});

}  // namespace og
