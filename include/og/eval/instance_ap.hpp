#pragma once
// 3D instance segmentation AP with the ScanNet benchmark evaluator's rules
// (evaluate_semantic_instance.py, ScanNet200 variant): AP over overlaps 0.50:0.05:0.90, AP50,
// AP25, minimum region 100 vertices, void-overlap handling, its precision-recall integration.
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "og/core/vertex_set.hpp"
#include "og/eval/class_table.hpp"

namespace og {

/// One predicted instance: its vertices, class id and confidence.
struct InstancePrediction {
  VertexSet vertices;
  std::uint32_t class_id = 0;
  double confidence = 1.0;
};

/// Ground truth and predictions of one scene.
struct InstanceScene {
  std::string name;
  std::vector<std::uint32_t> gt_instance;          ///< instance id per vertex, 0 = unannotated
  std::map<std::uint32_t, std::uint32_t> gt_class;  ///< instance id → class id
  std::vector<InstancePrediction> predictions;      ///< in file order (matching depends on it)
};

/// Tunables; defaults = the ScanNet / ScanNet200 benchmark.
struct InstanceEvalConfig {
  int min_region_size = 100;  ///< smaller GT instances are ignored, smaller predictions dropped
  /// Table classes left out of the evaluation (exact names): the benchmark drops wall and floor
  /// (ScanNet200: 198 classes; ScanNet: 18).
  std::vector<std::string> exclude_classes{"wall", "floor"};
  /// Every prediction as one class "object", scored against the ground-truth instances that
  /// `agnostic_ground_truth` defines.
  bool class_agnostic = false;
  /// Ground-truth instances of the class-agnostic evaluation:
  /// - "paper" (the authors' evaluation): every instance id modulo 1000 is one instance, all
  ///   unannotated vertices together one more, wall and floor included; nothing is void
  ///   (exclude_classes does not apply);
  /// - "benchmark": the annotated instances of evaluated classes; unannotated vertices and
  ///   excluded classes (wall, floor) are void, as in the class-aware evaluation.
  std::string agnostic_ground_truth = "paper";

  template <class V>
  void fields(V& v) {
    v("min_region_size", min_region_size);
    v("exclude_classes", exclude_classes);
    v("class_agnostic", class_agnostic);
    v("agnostic_ground_truth", agnostic_ground_truth);
  }
  void validate() const;
};

/// The evaluator's overlap thresholds, bit-exact with np.append(np.arange(0.5, 0.95, 0.05), 0.25):
/// 0.5, 0.55, 0.6000000000000001, …, 0.9000000000000004, then 0.25.
const std::vector<double>& evaluatorOverlaps();

/// AP of one class (NaN where the class has no ground truth in any scene).
struct ClassAp {
  std::uint32_t id = 0;
  std::string name;
  double ap = 0.0, ap50 = 0.0, ap25 = 0.0;
  std::vector<double> ap_per_overlap;  ///< parallel to evaluatorOverlaps()
  std::size_t gt_instances = 0;        ///< GT instances of ≥ min_region_size vertices
  std::size_t predictions = 0;         ///< predictions kept (valid class, ≥ min_region_size)
};

struct InstanceApResult {
  double ap = 0.0, ap50 = 0.0, ap25 = 0.0;  ///< means over classes with ground truth (NaN if none)
  std::vector<ClassAp> classes;             ///< every evaluated class, table order
  std::size_t scenes = 0;
};

/// Runs the evaluator over all scenes (matches pooled across scenes, as the benchmark does).
/// Throws InputError when a prediction indexes a vertex outside its scene.
InstanceApResult evaluateInstances(std::span<const InstanceScene> scenes, const ClassTable& table,
                                   const InstanceEvalConfig& config = {});

/// The AP of one stepwise precision-recall curve exactly as the evaluator integrates it, from
/// (score, is-true-positive ≠ 0) pairs and the count of unmatched GT instances. Exposed for
/// tests. Throws std::invalid_argument when the spans differ in length.
double evaluatorAveragePrecision(std::span<const double> scores,
                                 std::span<const std::uint8_t> is_true,
                                 std::size_t hard_false_negatives);

}  // namespace og
