#pragma once
// The retrieval benchmark: Sr3D-style referring queries generated from ground-truth objects, and
// their evaluation by Acc@0.1 / Acc@0.25 (docs/algorithm.md §6, docs/retrieval.md).
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "og/core/config.hpp"
#include "og/io/dataset.hpp"
#include "og/octree/octree.hpp"
#include "og/query/query_plan.hpp"
#include "og/query/retrieval.hpp"

namespace og {

/// One ground-truth object (world frame, metres).
struct GroundTruthObject {
  std::uint32_t id = 0;
  std::string label;
  Box3f bbox;
  std::uint32_t supported_by = 0;  ///< id of the object it rests on (0 = unknown / none)
};

/// The objects of one scene.
struct GroundTruthScene {
  std::string name;
  std::string source;  ///< the file or folder read
  std::vector<GroundTruthObject> objects;
  bool has_support = false;  ///< supported_by is known (synthetic scans)
  std::size_t unobserved = 0;  ///< objects left out: the scan holds none of their points
};

/// A scan's gt/objects.json (docs/synth.md); `path` is the scan folder or the file itself.
/// Objects whose "vertices" count is 0 are left out (counted in `unobserved`).
GroundTruthScene readObjectsJson(const std::filesystem::path& path);

/// Objects of per-vertex ground truth: one per instance id > 0, bbox of its vertices, label = the
/// name of its most frequent class (gt.classes; "class <id>" when the table lacks it).
std::vector<GroundTruthObject> objectsFromGroundTruth(std::span<const Eigen::Vector3f> positions,
                                                      const GroundTruth& gt);

/// A ScanNet array folder: <scene>_vert_all.npy (N, ≥3), <scene>_ins_label_all.npy and
/// <scene>_sem_label_all.npy, class names from `classes_tsv` (columns id and name, e.g.
/// scannet-meta/nyu40_classes.tsv). Throws InputError for missing or inconsistent files.
GroundTruthScene readScanNetArrays(const std::filesystem::path& folder, const std::string& scene,
                                   const std::filesystem::path& classes_tsv);

/// Either of the above: a scan folder with gt/objects.json, an objects.json file, or a ScanNet
/// array folder (`scene` picks one when it holds several; classes default to
/// ../scannet-meta/nyu40_classes.tsv beside the folder).
GroundTruthScene loadBenchmarkScene(const std::filesystem::path& path, const std::string& scene = {},
                                    const std::filesystem::path& classes_tsv = {});

/// An Octree-Graph of the ground-truth objects (the upper bound of the engine): each object's
/// points on its box faces every `spacing` metres, visual and caption features = the encoder's
/// embedding of its label (zero when the encoder cannot encode it), metadata recording the
/// encoder. Objects with an empty box or no label are left out.
OctreeGraph groundTruthGraph(const GroundTruthScene& scene, const TextEncoder& encoder,
                             float spacing = 0.05f);

/// How queries are generated. A target's class has at least one other instance (distractors); an
/// anchor's class has exactly one instance and differs from the target's; the relation holds for
/// the target and for none of its distractors (with the margins below).
struct QueryGeneratorConfig {
  std::uint64_t seed = 0;
  int max_queries = 0;       ///< 0 = no limit; relations take turns
  int max_per_relation = 25;  ///< 0 = no limit
  /// Classes never used as target or anchor (structure and catch-all classes).
  std::vector<std::string> excluded_classes = {"wall",   "floor",     "ceiling",        "object",
                                               "furniture", "structure", "otherfurniture",
                                               "otherprop", "otherstructure"};
  /// Relations generated (relation names); the default is all but inside/contains.
  std::vector<std::string> relations = {"closest", "farthest", "between", "on",    "under",
                                        "above",   "below",    "left",    "right", "front",
                                        "behind",  "near"};
  double distance_margin = 0.3;  ///< closest/farthest/between/near: the target wins by this (m)
  double near_distance = 0.3;    ///< near: target box within this of the anchor's box (m)
  double direction_cos = 0.866;  ///< left/…: the target's horizontal offset within 30° of the side
  double distractor_cos = 0.5;   ///< … and every distractor's beyond 60°
  double max_direction_distance = 3.0;  ///< left/…: centres at most this far apart (m)
  double support_gap = 0.05;     ///< on (geometric): bottom within this of the anchor's top (m)
  double support_overlap = 0.5;  ///< on (geometric): share of the footprint over the anchor's
  double vertical_tolerance = 0.02;  ///< above: bottom ≥ anchor top − this (m)

  template <class V>
  void fields(V& v) {
    v("seed", seed);
    v("max_queries", max_queries);
    v("max_per_relation", max_per_relation);
    v("excluded_classes", excluded_classes);
    v("relations", relations);
    v("distance_margin", distance_margin);
    v("near_distance", near_distance);
    v("direction_cos", direction_cos);
    v("distractor_cos", distractor_cos);
    v("max_direction_distance", max_direction_distance);
    v("support_gap", support_gap);
    v("support_overlap", support_overlap);
    v("vertical_tolerance", vertical_tolerance);
  }
  void validate() const;
};

/// One generated query.
struct BenchmarkQuery {
  std::string utterance;  ///< from a template, e.g. "find the chair that is closest to the door"
  QueryPlan plan;         ///< what the utterance means
  QueryRelation relation = QueryRelation::Closest;
  std::uint32_t target_id = 0;
  std::vector<std::uint32_t> anchor_ids;      ///< 1, or 2 for between
  std::vector<std::uint32_t> distractor_ids;  ///< same class as the target
};

/// Queries for a scene; deterministic for a seed. Order: relations take turns in config order.
std::vector<BenchmarkQuery> generateQueries(const GroundTruthScene& scene,
                                            const QueryGeneratorConfig& config = {});

/// The class names a scene's queries use (for the parser's vocabulary).
std::vector<std::string> sceneClassNames(const GroundTruthScene& scene);

/// Intersection over union of two axis-aligned boxes (0 when either is empty).
float boxIoU(const Box3f& a, const Box3f& b);

/// The outcome of one query.
struct QueryEvaluation {
  std::size_t query = 0;       ///< index into the queries
  bool parsed = false;         ///< the parser understood the utterance
  bool plan_matches = false;   ///< … into the generated plan
  std::string failure;         ///< why it was not parsed / not executed
  std::optional<std::uint32_t> answer_id;  ///< the best node's id
  float iou = 0;               ///< of the best node's bbox with the target's
  /// The highest IoU of any node's bbox with the target's: what a perfect choice among the
  /// graph's nodes would score (the oracle bound of the graph).
  float best_iou = 0;
  /// Every anchor is in the engine's candidate set for its noun through a node whose box
  /// overlaps it by at least kAnchorFoundIoU: the relation can be evaluated on the graph. When
  /// false the anchor is not in the map, or carries another label there.
  bool anchors_found = true;
};

/// The IoU at which a node locates an anchor (a relation needs its position, not its extent).
inline constexpr float kAnchorFoundIoU = 0.1f;

/// Counts over a set of queries.
struct RetrievalTally {
  std::size_t queries = 0, parsed = 0, plan_matches = 0, hits_010 = 0, hits_025 = 0;
  std::size_t oracle_010 = 0, oracle_025 = 0;  ///< queries some node of the graph would answer
  /// Misses whose target some node covers but one of whose anchors the engine cannot locate
  /// (QueryEvaluation::anchors_found false): the map's share of the gap to the bound.
  std::size_t anchor_missing_010 = 0, anchor_missing_025 = 0;
  double coverage() const { return queries ? double(parsed) / double(queries) : 0.0; }
  double acc010() const { return queries ? double(hits_010) / double(queries) : 0.0; }
  double acc025() const { return queries ? double(hits_025) / double(queries) : 0.0; }
  /// The oracle bound: the accuracy of always picking the node that overlaps the target most.
  double bound010() const { return queries ? double(oracle_010) / double(queries) : 0.0; }
  double bound025() const { return queries ? double(oracle_025) / double(queries) : 0.0; }
  /// The bound when the anchors count as well: the accuracy of an engine that misses only
  /// where no node covers the target or an anchor is not located. Between the accuracy and
  /// the bound; the gap to the accuracy is the engine's choice among candidates.
  double anchoredBound010() const {
    return queries ? double(oracle_010 - anchor_missing_010) / double(queries) : 0.0;
  }
  double anchoredBound025() const {
    return queries ? double(oracle_025 - anchor_missing_025) / double(queries) : 0.0;
  }
  /// Adds another tally's counts (pooling scenes: accuracies over all their queries).
  RetrievalTally& operator+=(const RetrievalTally& o) {
    queries += o.queries;
    parsed += o.parsed;
    plan_matches += o.plan_matches;
    hits_010 += o.hits_010;
    hits_025 += o.hits_025;
    oracle_010 += o.oracle_010;
    oracle_025 += o.oracle_025;
    anchor_missing_010 += o.anchor_missing_010;
    anchor_missing_025 += o.anchor_missing_025;
    return *this;
  }
};

/// Acc@0.1 / Acc@0.25 overall and per relation, and the parser's coverage.
struct RetrievalEvaluation {
  std::vector<QueryEvaluation> results;
  RetrievalTally overall;
  std::vector<std::pair<std::string, RetrievalTally>> per_relation;  ///< relation name order
};

/// Parses every utterance (vocabulary: the retriever's plus the scene's class names), executes
/// the plan and scores the best node's bbox against the target's. An utterance that does not
/// parse, or whose nouns the encoder cannot encode, counts as a miss.
RetrievalEvaluation evaluateRetrieval(const Retriever& retriever, const GroundTruthScene& scene,
                                      const std::vector<BenchmarkQuery>& queries);

/// {"overall": {...}, "per_relation": {name: {...}}, "queries": [...]} with coverage and
/// accuracies.
nlohmann::json toJson(const RetrievalEvaluation& evaluation,
                      const std::vector<BenchmarkQuery>& queries);
/// A table: one row per relation and the overall row.
std::string formatRetrievalTable(const RetrievalEvaluation& evaluation);

}  // namespace og
