#include "og/pipeline/evaluate_scene.hpp"

#include "og/core/error.hpp"
#include "og/eval/class_table.hpp"
#include "og/eval/ground_truth_input.hpp"
#include "og/eval/report.hpp"
#include "og/io/ground_truth.hpp"

namespace og {

VertexLabels vertexLabels(const SceneBuild& b) {
  const std::vector<std::int32_t> painted = paintInstances(
      b.map, b.paint_in_map_order ? PaintOrder::MapOrder : PaintOrder::LargestFirst);
  VertexLabels v{std::vector<std::int32_t>(painted.size(), 0), std::vector<std::int32_t>(painted.size(), 0)};
  for (std::size_t i = 0; i < painted.size(); ++i) {
    v.instances[i] = painted[i] + 1;
    if (painted[i] >= 0) v.classes[i] = b.semantic_classes[static_cast<std::size_t>(painted[i])];
  }
  return v;
}

namespace {

InstanceApResult scoreInstances(const SceneGroundTruth& gt, std::vector<InstancePrediction> predictions,
                                const ClassTable& table, InstanceEvalConfig config) {
  InstanceScene scene;
  scene.name = gt.scene;
  scene.predictions = std::move(predictions);
  scene.gt_class = majorityClassPerInstance(gt.instance, gt.semantic);
  scene.gt_instance = gt.instance;
  config.validate();
  return evaluateInstances(std::span<const InstanceScene>(&scene, 1), table, config);
}

}  // namespace

SceneScores evaluateSceneBuild(const SceneBuild& b, const std::filesystem::path& gt_path, EvalProtocol protocol) {
  const SceneGroundTruth gt = loadSceneGroundTruth(gt_path);
  if (gt.instance.empty()) throw InputError(gt.source, "no instance ground truth");
  if (gt.instance.size() != b.scene.size())
    throw InputError(gt.source, "the ground truth has " + std::to_string(gt.instance.size()) +
                                    " vertices but the build's scene cloud has " + std::to_string(b.scene.size()));
  const ClassTable table = gt.classes.empty() ? builtinClassTable("scannet200")
                                              : ClassTable(gt.source + " (ground-truth classes)", gt.classes);
  const ProtocolRules rules = protocolRules(protocol);
  SceneScores s;
  s.class_table = table.source();

  std::vector<InstancePrediction> predictions;
  for (std::size_t i = 0; i < b.map.instances.size(); ++i)
    predictions.push_back({b.map.instances[i].vertices, b.instance_classes[i], b.instance_confidences[i]});
  std::vector<InstancePrediction> agnostic;
  if (b.agnostic_before_ifa)
    for (const VertexSet& v : b.agnostic_instances) agnostic.push_back({v, 0, 1.0});
  else
    agnostic = predictions;
  InstanceEvalConfig config;
  config.agnostic_ground_truth = rules.agnostic_ground_truth;
  s.instances = scoreInstances(gt, std::move(predictions), table, config);
  config.class_agnostic = true;
  s.agnostic = scoreInstances(gt, std::move(agnostic), table, config);

  const VertexLabels labels = vertexLabels(b);
  const std::vector<std::int64_t> predicted(labels.classes.begin(), labels.classes.end());
  const SemanticTruth truth = semanticTruth(gt, protocol, "");
  s.semantic = evaluateSemantic(predicted, truth.ids, gt.positions, truth.table);
  s.semantic_table = truth.table.source();
  return s;
}

nlohmann::json toJson(const SceneScores& s) {
  nlohmann::json instance = instanceResultJson(s.instances), agnostic = instanceResultJson(s.agnostic),
                 semantic = semanticResultJson(s.semantic);
  instance["class_table"] = agnostic["class_table"] = s.class_table;
  semantic["class_table"] = s.semantic_table;
  return {{"instance", instance}, {"agnostic", agnostic}, {"semantic", semantic}};
}

}  // namespace og
