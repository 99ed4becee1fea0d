#pragma once
// A build scored against its scan's ground truth, in memory: what `eval instance`, `eval
// instance --class-agnostic` and `eval semantic` give on the folder writeSceneOutputs writes.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "og/eval/instance_ap.hpp"
#include "og/eval/protocol.hpp"
#include "og/eval/semantic.hpp"
#include "og/pipeline/build_scene.hpp"

namespace og {

/// Per scene vertex: the class id (semantic vocabulary, 0 = none) and the instance (1-based,
/// 0 = none) of the instance painted last on it — vertex_labels.npy and vertex_instances.npy.
struct VertexLabels {
  std::vector<std::int32_t> classes, instances;
};
VertexLabels vertexLabels(const SceneBuild& build);

struct SceneScores {
  InstanceApResult instances;  ///< class-aware AP (pred/)
  InstanceApResult agnostic;   ///< class-agnostic AP (pred_agnostic/)
  SemanticResult semantic;     ///< per-vertex labels, the protocol's fill
  std::string class_table, semantic_table;  ///< the tables scored against
};

/// Scores `build` against the ground truth at `gt` (a scan folder with ground truth, or any
/// --gt form `eval` reads) under `protocol`, with the default evaluation settings and class
/// tables (`eval`'s defaults). InputError when the ground truth is missing or does not fit.
SceneScores evaluateSceneBuild(const SceneBuild& build, const std::filesystem::path& gt,
                               EvalProtocol protocol = EvalProtocol::Paper);

/// {"instance": …, "agnostic": …, "semantic": …} as `eval … --json` writes each.
nlohmann::json toJson(const SceneScores& scores);

}  // namespace og
