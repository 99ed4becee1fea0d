#include "og/synth/classes.hpp"

#include <fmt/format.h>

#include <array>
#include <stdexcept>

#include "og/io/class_tables.hpp"

namespace og {

namespace {
std::uint32_t scanNet200Id(std::string_view name) {
  for (const auto& c : scanNet200Classes())
    if (c.name == name) return c.id;
  throw std::logic_error("synth class '" + std::string(name) + "' is not a ScanNet200 class");
}

// NYU40 ids as in ScanNet's scannetv2-labels.combined.tsv; ids and names from og/io/class_tables.
std::vector<SynthClass> makeClasses() {
  auto c = [](std::string_view name, std::uint32_t nyu) {
    return SynthClass{name, scanNet200Id(name), nyu, nyu40ClassName(nyu)};
  };
  return {
      c("wall", 1), c("chair", 5), c("floor", 2), c("table", 7), c("door", 8), c("couch", 6),
      c("cabinet", 3), c("shelf", 15), c("desk", 14), c("office chair", 5), c("bed", 4),
      c("pillow", 18), c("sink", 34), c("picture", 11), c("window", 9), c("toilet", 33),
      c("bookshelf", 10), c("monitor", 40), c("curtain", 16), c("book", 23), c("armchair", 5),
      c("coffee table", 7), c("box", 29), c("refrigerator", 24), c("lamp", 35),
      c("kitchen cabinet", 3), c("towel", 27), c("clothes", 21), c("tv", 25), c("nightstand", 32),
      c("counter", 12), c("dresser", 17), c("ceiling", 22), c("bathtub", 36), c("end table", 7),
      c("keyboard", 40), c("bag", 37), c("tv stand", 39), c("whiteboard", 30),
      c("shower curtain", 28), c("trash can", 39), c("microwave", 40), c("laptop", 40),
      c("paper", 26), c("person", 31), c("blinds", 13), c("mirror", 19), c("cup", 40), c("mat", 20),
      c("plant", 40), c("furniture", 39), c("bowl", 40), c("object", 40), c("ceiling light", 38),
      c("structure", 38),
  };
}

// NYU40 id → ScanNet200 name (documented in docs/synth.md).
constexpr std::array<std::string_view, 41> kNyu40ToScanNet200 = {
    "",          "wall",      "floor",      "cabinet",       "bed",
    "chair",     "couch",     "table",      "door",          "window",
    "bookshelf", "picture",   "counter",    "blinds",        "desk",
    "shelf",     "curtain",   "dresser",    "pillow",        "mirror",
    "mat",       "clothes",   "ceiling",    "book",          "refrigerator",
    "tv",        "paper",     "towel",      "shower curtain", "box",
    "whiteboard", "person",   "nightstand", "toilet",        "sink",
    "lamp",      "bathtub",   "bag",        "structure",     "furniture",
    "object"};
}  // namespace

const std::vector<SynthClass>& synthClasses() {
  static const std::vector<SynthClass> classes = makeClasses();
  return classes;
}

std::optional<SynthClass> findSynthClass(std::string_view name) {
  for (const auto& c : synthClasses())
    if (c.name == name) return c;
  return std::nullopt;
}

std::optional<SynthClass> findSynthClass(std::uint32_t scannet200_id) {
  for (const auto& c : synthClasses())
    if (c.scannet200_id == scannet200_id) return c;
  return std::nullopt;
}

std::optional<SynthClass> classForNyu40(std::uint32_t nyu40_id) {
  if (nyu40_id == 0 || nyu40_id >= kNyu40ToScanNet200.size()) return std::nullopt;
  return findSynthClass(kNyu40ToScanNet200[nyu40_id]);
}

std::string labelsTsv(const std::vector<SynthClass>& classes) {
  std::string out = "id\traw_category\tcategory\tcount\tnyu40id\tnyu40class\n";
  for (const auto& c : classes)
    out += fmt::format("{}\t{}\t{}\t1\t{}\t{}\n", c.scannet200_id, c.name, c.name, c.nyu40_id,
                       c.nyu40_name);
  return out;
}

}  // namespace og
