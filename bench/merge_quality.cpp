// Merge diagnostics of one build against its scan's ground truth, for the ablation in
// docs/mapping.md#improved:
//   bench_merge_quality SCAN BUILD_DIR
// prints the pairs of distinct ground-truth objects of one class (not floor, wall or ceiling,
// ≥ 100 vertices) that one instance holds ≥ 50 % of each, and the floor: IoU of the best
// instance against the ground-truth floor's observed part (vertex_visibility.npy > 0) and how
// many instances are mostly floor.
#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "og/core/error.hpp"
#include "og/io/dataset.hpp"
#include "og/io/npy.hpp"

namespace {

bool isStructure(const std::string& name) {
  return name == "floor" || name == "wall" || name == "ceiling";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SCAN BUILD_DIR\n", argv[0]);
    return 2;
  }
  try {
    const std::string build = argv[2];
    const auto dataset = og::openDataset(argv[1]);
    const auto gt = dataset->groundTruth();
    if (!gt) throw og::InputError(std::string(argv[1]) + ": no ground truth");
    const auto pred = og::readNpy(build + "/vertex_instances.npy").as<std::int64_t>();
    const auto seen = og::readNpy(build + "/vertex_visibility.npy").as<std::int64_t>();
    const std::size_t n = gt->instance.size();
    if (pred.size() != n || seen.size() != n)
      throw og::InputError(build + ": per-vertex arrays do not match the scan's vertex count");
    std::map<std::uint32_t, std::string> class_name;
    for (const og::ClassInfo& c : gt->classes) class_name[c.id] = c.name;

    // Per GT object: its class (majority) and its vertices per predicted instance.
    std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> class_votes;
    std::map<std::uint32_t, std::map<std::int64_t, std::size_t>> held;
    std::map<std::uint32_t, std::size_t> object_size;
    for (std::size_t v = 0; v < n; ++v) {
      const std::uint32_t o = gt->instance[v];
      if (o == 0) continue;
      ++class_votes[o][gt->semantic[v]];
      ++object_size[o];
      if (pred[v] > 0) ++held[o][pred[v]];
    }
    std::map<std::uint32_t, std::string> object_class;
    for (const auto& [o, votes] : class_votes) {
      const auto best = std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) {
        return a.second < b.second;
      });
      object_class[o] = class_name.count(best->first) ? class_name[best->first] : "?";
    }
    // Objects each instance holds ≥ 50 % of, by class.
    std::map<std::int64_t, std::map<std::string, std::vector<std::uint32_t>>> holds;
    for (const auto& [o, by_instance] : held) {
      if (object_size[o] < 100 || isStructure(object_class[o])) continue;
      for (const auto& [inst, count] : by_instance)
        if (2 * count >= object_size[o]) holds[inst][object_class[o]].push_back(o);
    }
    std::size_t same_class_pairs = 0;
    for (const auto& [inst, by_class] : holds)
      for (const auto& [cls, objects] : by_class) {
        const std::size_t k = objects.size();
        if (k < 2) continue;
        same_class_pairs += k * (k - 1) / 2;
        std::printf("instance %lld holds %zu %s objects\n", static_cast<long long>(inst), k,
                    cls.c_str());
      }
    // Floor.
    std::size_t floor_seen = 0;
    std::map<std::int64_t, std::size_t> floor_in, size_of;
    for (std::size_t v = 0; v < n; ++v) {
      const bool is_floor = gt->instance[v] != 0 && object_class[gt->instance[v]] == "floor";
      if (pred[v] > 0) ++size_of[pred[v]];
      if (!is_floor) continue;
      if (seen[v] > 0) ++floor_seen;
      if (pred[v] > 0) ++floor_in[pred[v]];
    }
    double best_iou = 0;
    std::size_t pieces = 0;
    for (const auto& [inst, count] : floor_in) {
      if (2 * count > size_of[inst]) ++pieces;
      if (count >= 200)
        std::printf("instance %lld: %zu floor vertices of %zu\n", static_cast<long long>(inst),
                    count, size_of[inst]);
      const double uni = static_cast<double>(floor_seen + size_of[inst] - count);
      if (uni > 0) best_iou = std::max(best_iou, static_cast<double>(count) / uni);
    }
    std::printf("same_class_merged %zu floor_iou %.3f floor_pieces %zu\n", same_class_pairs,
                best_iou, pieces);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
