#pragma once
// The instance map on disk: one .npz archive (docs/mapping.md, "The instance map file").
#include <filesystem>

#include "og/mapping/instance_map.hpp"

namespace og {

/// Writes `map` atomically as an .npz archive: vertex sets and per-vertex detection counts as
/// CSR arrays, features as float32 rows, captions, labels, confidences, views and frames.
void saveInstanceMap(const InstanceMap& map, const std::filesystem::path& file);

/// Reads a file written by saveInstanceMap. Throws InputError naming the file and the member
/// when it is not an instance map, a member is missing or shapes disagree.
InstanceMap loadInstanceMap(const std::filesystem::path& file);

}  // namespace og
