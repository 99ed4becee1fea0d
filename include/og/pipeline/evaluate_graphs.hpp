#pragma once
// `eval planning` and `eval retrieval` as library calls: one Octree-Graph against its scan's
// ground truth, or a folder of build outputs (`batch --out`), every scene scored and pooled.
#include <filesystem>
#include <string>

#include "og/pipeline/evaluate_outputs.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/eval/planning_protocol.hpp"
#include "og/eval/retrieval_benchmark.hpp"

namespace og {

/// `eval planning` (the options of the same names).
struct PlanningEvalRequest {
  std::string scene;  ///< a .ogx, or a folder of build outputs
  /// A scan folder with gt/free_space.json; with a folder of build outputs a folder of scans, a
  /// batch manifest or empty (each scene's own scan).
  std::string gt;
  std::string cloud;      ///< the dense baseline's PLY; empty: the scan's *_vh_clean_2.ply
  bool no_cloud = false;  ///< score the Octree-Graph only
  PlanningProtocolConfig config;
};
/// InputError for a missing --gt (one graph), unreadable files or an invalid config.
EvalOutcome evaluatePlanningOnGraphs(const PlanningEvalRequest& request);

/// `eval retrieval` (the options of the same names).
struct RetrievalEvalRequest {
  std::string graph;  ///< a .ogx, or a folder of build outputs; empty with gt_graph
  std::string gt;     ///< scan folder, objects.json or ScanNet array folder (see loadBenchmarkScene)
  std::string scene, classes;
  TextEncoderKind encoder = TextEncoderKind::Auto;
  std::filesystem::path data_dir;  ///< the CLIP table's folder
  bool gt_graph = false;  ///< evaluate on the ground-truth boxes' graph (the engine's bound)
  std::string save_graph;  ///< with gt_graph: also write that graph
  bool list = false;       ///< print every query with its outcome
  QueryGeneratorConfig generator;
  RetrievalConfig retrieval;
};
EvalOutcome evaluateRetrievalOnGraphs(const RetrievalEvalRequest& request);

}  // namespace og
