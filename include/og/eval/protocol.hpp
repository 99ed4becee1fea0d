#pragma once
// Evaluation protocols: the conventions `build` writes its predictions with and `eval` scores
// them by (docs/evaluation.md#protocols). The evaluators are the same under both; what differs
// is what they are fed.
#include <cstdint>
#include <string>
#include <vector>

#include "og/eval/class_table.hpp"
#include "og/eval/ground_truth_input.hpp"

namespace og {

enum class EvalProtocol {
  /// The authors' evaluation scripts, which produced the published figures (the default).
  Paper,
  /// ScanNet-benchmark conventions: ranked confidences, one vocabulary and IFA pass, smaller
  /// instances painted over larger ones, unannotated / wall / floor void in class-agnostic AP.
  Benchmark,
};

/// "paper" or "benchmark"; throws InputError naming both for anything else.
EvalProtocol evalProtocolFromName(const std::string& name);
std::string evalProtocolName(EvalProtocol protocol);

/// What a protocol decides.
struct ProtocolRules {
  /// Every instance prediction has confidence 1.0 (paper); else its label probability.
  bool unit_confidence = true;
  /// Instance predictions take their class from the second IFA feature
  /// (IfaConfig::instance_temperature, 10) instead of the map's (temperature 25).
  bool instance_temperature = true;
  /// Per-vertex labels of a ScanNet200 build, and their ground truth, use the 20 ScanNet
  /// classes (NYU40 ids) as the authors' ScanNet semantic evaluation does.
  bool scannet20_semantics = true;
  /// One-value-per-vertex views paint instances in map order, a later one overwriting an earlier
  /// (paper); else largest first, so smaller instances stay visible.
  bool paint_in_map_order = true;
  /// Class-agnostic predictions are the merged instances before IFA (paper); else the instance
  /// predictions themselves.
  bool agnostic_before_ifa = true;
  /// InstanceEvalConfig::agnostic_ground_truth: "paper" or "benchmark".
  std::string agnostic_ground_truth = "paper";
};

ProtocolRules protocolRules(EvalProtocol protocol);

/// Per-vertex semantic ground truth with the class table it is scored in.
struct SemanticTruth {
  ClassTable table;
  std::vector<std::uint32_t> ids;  ///< class id per vertex in `table`'s ids, 0 = none
};

/// The semantic ground truth a protocol scores against. `classes` (a table spec, may be empty)
/// wins; with a NYU40-id table (scannet20, nyu40) the ground truth's NYU40 ids are used when it
/// has them. Without `classes`: the paper protocol scores a ScanNet scan (one with NYU40 ids) in
/// scannet20; otherwise the ground truth's own table, else builtinClassTable(fallback).
SemanticTruth semanticTruth(const SceneGroundTruth& gt, EvalProtocol protocol,
                            const std::string& classes, const std::string& fallback = "scannet20");

}  // namespace og
