#include "og/pipeline/evaluate_outputs.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/eval/class_table.hpp"
#include "og/eval/dataset_table.hpp"
#include "og/eval/ground_truth_input.hpp"
#include "og/eval/prediction_layout.hpp"
#include "og/eval/report.hpp"
#include "og/io/dataset.hpp"
#include "og/io/ground_truth.hpp"
#include "og/pipeline/batch.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

/// The class table: `spec` when given, else the ground truth's own, else `fallback`.
ClassTable pickClassTable(const std::string& spec, const SceneGroundTruth& gt, const std::string& fallback) {
  if (!spec.empty()) return classTableFromSpec(spec);
  if (!gt.classes.empty()) return ClassTable(gt.source + " (ground-truth classes)", gt.classes);
  return builtinClassTable(fallback);
}

/// Ground truth of one scene of a dataset, named as its predictions.
SceneGroundTruth datasetGroundTruth(const GroundTruthLocation& where, const std::string& scene) {
  SceneGroundTruth gt = loadSceneGroundTruth(where.path, where.scene.empty() ? "" : scene);
  gt.scene = scene;
  return gt;
}

/// The one scene of a build's prediction folder.
std::string onlyScene(const fs::path& folder) {
  const auto scenes = predictionScenes(folder);
  if (scenes.size() != 1) throw InputError(folder, fmt::format("expected one <scene>.txt, found {}", scenes.size()));
  return scenes.front();
}

// ---- semantic

void checkSemanticGroundTruth(const SceneGroundTruth& gt, const SemanticEvalConfig& config) {
  if (gt.semantic.empty()) throw InputError(gt.source, "no semantic ground truth");
  if (config.fill != "none" && gt.positions.empty())
    throw InputError("the k-NN fill (--fill " + config.fill +
                     ") needs vertex positions: give --positions or a --gt with them, or use "
                     "--fill none");
}

struct ScoredSemantic {
  SemanticResult result;
  ClassTable table;
};

/// Scores one scene's per-vertex predictions (`pred` names them in messages).
ScoredSemantic scoreSemantic(const SceneGroundTruth& gt, const std::vector<std::int64_t>& predicted,
                             const std::string& pred, const SemanticEvalRequest& r) {
  checkSemanticGroundTruth(gt, r.config);
  SemanticTruth truth = semanticTruth(gt, r.protocol, r.classes);
  if (predicted.size() != gt.semantic.size())
    throw InputError(pred, "prediction has " + std::to_string(predicted.size()) +
                               " vertices but the ground truth (" + gt.source + ") has " +
                               std::to_string(gt.semantic.size()));
  SemanticResult result = evaluateSemantic(predicted, truth.ids, gt.positions, truth.table, r.config);
  return {std::move(result), std::move(truth.table)};
}

/// Every scene of a folder of build outputs, scored alone; the dataset row is their mean.
EvalOutcome semanticDataset(const SemanticEvalRequest& r) {
  DatasetTable table;
  table.columns = {"mIoU", "F-mIoU", "mAcc", "pAcc"};
  table.aggregation = "mean over scenes (HOV-SG)";
  nlohmann::json scenes = nlohmann::json::array();
  for (const SceneOutput& s : sceneOutputs(r.pred)) {
    const std::string name = onlyScene(s.output / "pred");
    const SceneGroundTruth gt = datasetGroundTruth(sceneGroundTruth(s, r.gt), name);
    const fs::path labels = s.output / "vertex_labels.npy";
    const ScoredSemantic scored = scoreSemantic(gt, readPerVertexValues(labels), labels.string(), r);
    const SemanticResult& res = scored.result;
    table.scenes.push_back({s.name, {res.miou, res.fmiou, res.macc, res.pacc}});
    nlohmann::json j = semanticResultJson(res);
    j["scene"] = s.name;
    j["class_table"] = scored.table.source();
    scenes.push_back(std::move(j));
  }
  table.dataset = meanOverScenes(table.scenes, table.columns.size());
  return {{{"kind", "semantic"},
           {"protocol", evalProtocolName(r.protocol)},
           {"dataset", table.json()},
           {"scenes", scenes},
           {"config", toJson(r.config)}},
          table.text(),
          table.csv()};
}

// ---- instance

/// One scene for the evaluator: ground truth (moved out of `gt`) and the predictions of `index`.
InstanceScene instanceScene(SceneGroundTruth& gt, const fs::path& index) {
  if (gt.instance.empty()) throw InputError(gt.source, "no instance ground truth");
  InstanceScene scene;
  scene.name = gt.scene;
  scene.predictions = readInstancePredictions(index, gt.instance.size());
  if (!gt.semantic.empty()) scene.gt_class = majorityClassPerInstance(gt.instance, gt.semantic);
  scene.gt_instance = std::move(gt.instance);
  return scene;
}

/// Every scene of a folder of build outputs: one AP pooled over all scenes (the benchmark's
/// rule) and each scene's own AP as a row.
EvalOutcome instanceDataset(const InstanceEvalRequest& r) {
  const InstanceEvalConfig& config = r.config;
  std::vector<InstanceScene> scenes;
  std::optional<ClassTable> table;
  for (const SceneOutput& s : sceneOutputs(r.pred)) {
    const fs::path folder = s.output / (config.class_agnostic ? "pred_agnostic" : "pred");
    const std::string name = onlyScene(folder);
    SceneGroundTruth gt = datasetGroundTruth(sceneGroundTruth(s, r.gt), name);
    if (!table) table = pickClassTable(r.classes, gt, "scannet200");
    scenes.push_back(instanceScene(gt, folder / (name + ".txt")));
    scenes.back().name = s.name;
  }
  const InstanceApResult pooled = evaluateInstances(scenes, *table, config);
  DatasetTable rows;
  rows.columns = {"AP", "AP50", "AP25"};
  rows.aggregation = "pooled: all scenes' predictions matched per class, one AP per class (ScanNet benchmark)";
  for (const InstanceScene& scene : scenes) {
    const InstanceApResult res = evaluateInstances(std::span(&scene, 1), *table, config);
    rows.scenes.push_back({scene.name, {res.ap, res.ap50, res.ap25}});
  }
  rows.dataset = {"dataset", {pooled.ap, pooled.ap50, pooled.ap25}};
  nlohmann::json j = instanceResultJson(pooled);
  j["kind"] = "instance";
  j["class_table"] = table->source();
  j["config"] = toJson(config);
  j["dataset"] = rows.json();
  return {j, formatInstanceTable(pooled, r.all_classes) + "\n" + rows.text(), rows.csv()};
}

}  // namespace

/// A config error as bad input (exit code 2 from the command).
template <class Config>
void validated(const Config& config) {
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw InputError(e.what());
  }
}

EvalOutcome evaluateSemanticPredictions(const SemanticEvalRequest& r) {
  validated(r.config);
  if (isSceneOutputsFolder(r.pred)) return semanticDataset(r);
  SceneGroundTruth gt;
  if (!r.gt_semantic.empty()) {
    gt.source = r.gt_semantic;
    gt.scene = r.scene;
    gt.semantic = readPerVertexIds(r.gt_semantic);
  } else if (!r.gt.empty()) {
    gt = loadSceneGroundTruth(r.gt, r.scene);
  } else {
    throw InputError("eval semantic needs --gt or --gt-semantic");
  }
  if (!r.positions.empty()) gt.positions = readVertexPositions(r.positions);
  checkSemanticGroundTruth(gt, r.config);
  std::vector<std::int64_t> predicted;
  if (fs::is_directory(r.pred)) {
    fs::path index = fs::path(r.pred) / (gt.scene + ".txt");
    if (gt.scene.empty() || !fs::exists(index)) {
      const auto scenes = predictionScenes(r.pred);
      if (scenes.size() != 1)
        throw InputError(r.pred, "cannot tell which <scene>.txt to evaluate (" + std::to_string(scenes.size()) +
                                     " found)");
      index = fs::path(r.pred) / (scenes.front() + ".txt");
    }
    const auto preds = readInstancePredictions(index, gt.semantic.size());
    predicted = paintPredictions(preds, gt.semantic.size());
  } else {
    predicted = readPerVertexValues(r.pred);
  }
  const ScoredSemantic scored = scoreSemantic(gt, predicted, r.pred, r);
  nlohmann::json j = semanticResultJson(scored.result);
  j["kind"] = "semantic";
  j["scene"] = gt.scene;
  j["class_table"] = scored.table.source();
  j["protocol"] = evalProtocolName(r.protocol);
  j["config"] = toJson(r.config);
  return {j, formatSemanticTable(scored.result), ""};
}

EvalOutcome evaluateInstancePredictions(const InstanceEvalRequest& r) {
  const InstanceEvalConfig& config = r.config;
  validated(config);
  if (isSceneOutputsFolder(r.pred)) return instanceDataset(r);
  const auto pred_scenes = predictionScenes(r.pred);
  std::vector<SceneGroundTruth> gts;
  std::vector<fs::path> indexes;
  const auto indexFor = [&](const std::string& scene) {
    fs::path index = fs::path(r.pred) / (scene + ".txt");
    if (!fs::exists(index)) {
      if (!r.scenes.empty() || pred_scenes.size() != 1)
        throw InputError(index, "no prediction file for scene '" + scene + "'");
      index = fs::path(r.pred) / (pred_scenes.front() + ".txt");
    }
    return index;
  };

  if (!r.gt_instance.empty()) {
    SceneGroundTruth gt;
    gt.source = r.gt_instance;
    gt.instance = readPerVertexIds(r.gt_instance);
    if (!r.gt_semantic.empty())
      gt.semantic = readPerVertexIds(r.gt_semantic);
    else if (!config.class_agnostic)
      throw InputError("--gt-instance needs --gt-semantic (or --class-agnostic)");
    if (!gt.semantic.empty() && gt.semantic.size() != gt.instance.size())
      throw InputError(r.gt_semantic, "has " + std::to_string(gt.semantic.size()) + " vertices but " +
                                          r.gt_instance + " has " + std::to_string(gt.instance.size()));
    gt.scene = r.scenes.empty() ? (pred_scenes.size() == 1 ? pred_scenes.front() : "") : r.scenes.front();
    if (gt.scene.empty()) throw InputError(r.pred, "several scenes in the prediction folder; name one with --scene");
    indexes.push_back(indexFor(gt.scene));
    gts.push_back(std::move(gt));
  } else if (!r.gt.empty()) {
    const bool multi =
        fs::is_directory(r.gt) && !groundTruthScenes(r.gt).empty() && detectDatasetFormat(r.gt).empty();
    if (multi) {
      const auto scenes = r.scenes.empty() ? pred_scenes : r.scenes;
      if (scenes.empty()) throw InputError(r.pred, "no <scene>.txt prediction files");
      for (const auto& s : scenes) {
        gts.push_back(loadSceneGroundTruth(r.gt, s));
        indexes.push_back(indexFor(s));
      }
    } else {
      gts.push_back(loadSceneGroundTruth(r.gt, r.scenes.empty() ? "" : r.scenes.front()));
      indexes.push_back(indexFor(gts.back().scene));
    }
  } else {
    throw InputError("eval instance needs --gt or --gt-instance");
  }

  std::vector<InstanceScene> scenes;
  for (std::size_t i = 0; i < gts.size(); ++i) scenes.push_back(instanceScene(gts[i], indexes[i]));
  const ClassTable table = pickClassTable(r.classes, gts.front(), "scannet200");
  const InstanceApResult result = evaluateInstances(scenes, table, config);
  nlohmann::json j = instanceResultJson(result);
  j["kind"] = "instance";
  j["class_table"] = table.source();
  j["config"] = toJson(config);
  j["scene_names"] = nlohmann::json::array();
  for (const auto& s : scenes) j["scene_names"].push_back(s.name);
  return {j, formatInstanceTable(result, r.all_classes), ""};
}

}  // namespace og
