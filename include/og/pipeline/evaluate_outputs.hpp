#pragma once
// `eval instance` and `eval semantic` as library calls: predictions in the ScanNet benchmark
// layout, per-vertex label files, or a folder of build outputs (`batch --out`, scored per scene
// and pooled), against any ground truth `eval` reads (docs/evaluation.md).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "og/eval/instance_ap.hpp"
#include "og/eval/protocol.hpp"
#include "og/eval/semantic.hpp"

namespace og {

/// What an evaluation gives: the JSON `--json` writes, the table printed, and with a folder of
/// build outputs the per-scene rows as CSV (else empty).
struct EvalOutcome {
  nlohmann::json json;
  std::string text;
  std::string csv;
};

/// `eval instance` (the options of the same names).
struct InstanceEvalRequest {
  std::string pred;         ///< a prediction folder or a folder of build outputs
  std::string gt;           ///< ground truth: a scan, a folder of arrays, benchmark .txt files
  std::string gt_instance;  ///< per-vertex instance ids instead of gt (with gt_semantic)
  std::string gt_semantic;
  std::string classes;      ///< class table spec; empty: the ground truth's, else scannet200
  std::vector<std::string> scenes;  ///< empty: every <scene>.txt in pred
  InstanceEvalConfig config;
  bool all_classes = false;  ///< print every class, also those without data
};
EvalOutcome evaluateInstancePredictions(const InstanceEvalRequest& request);

/// `eval semantic` (the options of the same names).
struct SemanticEvalRequest {
  std::string pred;         ///< per-vertex ids (.npy/.txt), a prediction folder, or build outputs
  std::string gt, gt_semantic, positions, scene, classes;
  EvalProtocol protocol = EvalProtocol::Paper;
  SemanticEvalConfig config;
};
EvalOutcome evaluateSemanticPredictions(const SemanticEvalRequest& request);

}  // namespace og
