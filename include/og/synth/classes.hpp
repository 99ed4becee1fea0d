#pragma once
// The class names synthetic and rendered scans use: ScanNet200 names with their ScanNet200 ids
// and NYU40 ids (ids and names from og/io/class_tables.hpp), so that no table file is needed.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace og {

/// One class of the ScanNet200 benchmark with its NYU40 class.
struct SynthClass {
  std::string_view name;       ///< ScanNet200 name, e.g. "couch"
  std::uint32_t scannet200_id;  ///< the `id` column of scannetv2-labels.combined.tsv
  std::uint32_t nyu40_id;
  std::string_view nyu40_name;
};

/// Every class the scene generator and the cloud renderer can emit.
const std::vector<SynthClass>& synthClasses();
/// The class with this ScanNet200 name; nullopt when it is not in synthClasses().
std::optional<SynthClass> findSynthClass(std::string_view name);
/// The class with this ScanNet200 id; nullopt when it is not in synthClasses().
std::optional<SynthClass> findSynthClass(std::uint32_t scannet200_id);

/// The ScanNet200 class a NYU40 id maps to (see docs/synth.md: sofa → couch, night stand →
/// nightstand, television → tv, otherfurniture → furniture, otherprop → object, …); nullopt for 0
/// and ids above 40.
std::optional<SynthClass> classForNyu40(std::uint32_t nyu40_id);

/// A scannetv2-labels.combined.tsv with one row per class (header: id, raw_category, category,
/// count, nyu40id, nyu40class), rows in the given order.
std::string labelsTsv(const std::vector<SynthClass>& classes);

}  // namespace og
