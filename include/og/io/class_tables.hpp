#pragma once
// The benchmark class lists compiled into the program (ScanNet20, ScanNet200, NYU40, Replica):
// the one copy of their ids and names, read by eval's built-in tables and synth's classes.
#include <cstdint>
#include <span>
#include <string_view>

namespace og {

/// One class of a benchmark list.
struct BenchmarkClass {
  std::uint32_t id = 0;
  std::string_view name;
};

/// ScanNet200's frequency split of its classes.
enum class ScanNet200Split : std::uint8_t { Head, Common, Tail };

struct ScanNet200Class {
  std::uint32_t id = 0;
  std::string_view name;
  ScanNet200Split split = ScanNet200Split::Head;
};

/// The 40 NYU40 classes, ids 1–40 in order (nyu40_classes.tsv).
std::span<const BenchmarkClass> nyu40Classes();
/// The 20 ScanNet benchmark classes with their NYU40 ids (scannet20_classes.tsv).
std::span<const BenchmarkClass> scanNet20Classes();
/// The 200 ScanNet200 classes with their ScanNet ids (scannet200_classes.tsv).
std::span<const ScanNet200Class> scanNet200Classes();
/// The 102 classes of the official Replica evaluation; a class's id is its position.
std::span<const std::string_view> replicaClassNames();

/// NYU40 name of an id 1..40; empty for other ids.
std::string_view nyu40ClassName(std::uint32_t nyu40_id);

}  // namespace og
