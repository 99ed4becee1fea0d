// octree-graph eval <kind>: score predictions with the papers' evaluation protocols.
// Each kind registers itself with an EvalRegistrar (command.hpp): the kinds here are semantic
// and instance; other files add theirs (retrieval, planning).
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "command.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/eval/class_table.hpp"
#include "og/eval/dataset_table.hpp"
#include "og/eval/ground_truth_input.hpp"
#include "og/eval/instance_ap.hpp"
#include "og/eval/prediction_layout.hpp"
#include "og/eval/protocol.hpp"
#include "og/eval/report.hpp"
#include "og/eval/semantic.hpp"
#include "og/io/atomic_output.hpp"
#include "og/pipeline/batch.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

using Action = std::function<int()>;

void writeJson(const std::string& file, const nlohmann::json& j) {
  writeFileAtomic(file, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
}

template <class Config>
Config configFrom(const std::string& file) {
  if (file.empty()) return Config{};
  return loadConfig<Config>(loadJsonFile(file), file);
}

/// The class table: --classes when given, else the ground truth's own, else `fallback`.
ClassTable pickClassTable(const std::string& spec, const SceneGroundTruth& gt,
                          const std::string& fallback) {
  if (!spec.empty()) return classTableFromSpec(spec);
  if (!gt.classes.empty()) return ClassTable(gt.source + " (ground-truth classes)", gt.classes);
  return builtinClassTable(fallback);
}

std::vector<std::uint32_t> idsFrom(const std::vector<std::int64_t>& values, const fs::path& file) {
  std::vector<std::uint32_t> ids(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] > static_cast<std::int64_t>(UINT32_MAX))
      throw InputError(file, "id " + std::to_string(values[i]) + " is too large");
    ids[i] = values[i] < 0 ? 0u : static_cast<std::uint32_t>(values[i]);
  }
  return ids;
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
  if (scenes.size() != 1)
    throw InputError(folder, fmt::format("expected one <scene>.txt, found {}", scenes.size()));
  return scenes.front();
}

void writeCsv(const std::string& file, const DatasetTable& table) {
  if (!file.empty()) writeFileAtomic(file, [&](std::ostream& out) { out << table.csv(); });
}

// ---------------------------------------------------------------------------------------------
// eval semantic

constexpr const char* kProtocolHelp =
    "Evaluation protocol: paper (the authors' evaluation scripts, default) or benchmark "
    "(ScanNet-benchmark conventions); see docs/evaluation.md#protocols";

struct SemanticArgs {
  std::string pred, gt, gt_semantic, positions, scene, classes, config_file, json, csv;
  std::string protocol = "paper";
  std::optional<int> k;
  std::string fill, ignore;
  std::vector<std::string> ignore_classes;
  bool exclude_ignored_pred = false;
};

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
                             const std::string& pred, const SemanticArgs& a,
                             const SemanticEvalConfig& config, EvalProtocol protocol) {
  checkSemanticGroundTruth(gt, config);
  SemanticTruth truth = semanticTruth(gt, protocol, a.classes);
  if (predicted.size() != gt.semantic.size())
    throw InputError(pred, "prediction has " + std::to_string(predicted.size()) +
                               " vertices but the ground truth (" + gt.source + ") has " +
                               std::to_string(gt.semantic.size()));
  SemanticResult result = evaluateSemantic(predicted, truth.ids, gt.positions, truth.table, config);
  return {std::move(result), std::move(truth.table)};
}

/// Every scene of a folder of build outputs, scored alone; the dataset row is their mean.
int runSemanticDataset(const SemanticArgs& a, const SemanticEvalConfig& config, EvalProtocol protocol) {
  DatasetTable table;
  table.columns = {"mIoU", "F-mIoU", "mAcc", "pAcc"};
  table.aggregation = "mean over scenes (HOV-SG)";
  nlohmann::json scenes = nlohmann::json::array();
  for (const SceneOutput& s : sceneOutputs(a.pred)) {
    const std::string name = onlyScene(s.output / "pred");
    const SceneGroundTruth gt = datasetGroundTruth(sceneGroundTruth(s, a.gt), name);
    const fs::path labels = s.output / "vertex_labels.npy";
    const ScoredSemantic scored =
        scoreSemantic(gt, readPerVertexValues(labels), labels.string(), a, config, protocol);
    const SemanticResult& r = scored.result;
    table.scenes.push_back({s.name, {r.miou, r.fmiou, r.macc, r.pacc}});
    nlohmann::json j = semanticResultJson(r);
    j["scene"] = s.name;
    j["class_table"] = scored.table.source();
    scenes.push_back(std::move(j));
  }
  table.dataset = meanOverScenes(table.scenes, table.columns.size());
  std::cout << table.text();
  if (!a.json.empty()) {
    writeJson(a.json, {{"kind", "semantic"},
                       {"protocol", evalProtocolName(protocol)},
                       {"dataset", table.json()},
                       {"scenes", scenes},
                       {"config", toJson(config)}});
  }
  writeCsv(a.csv, table);
  return 0;
}

Action setupSemantic(CLI::App& app) {
  auto a = std::make_shared<SemanticArgs>();
  app.add_option("--pred", a->pred,
                 "Predicted class id per vertex: .npy or .txt (ids <= 0 = unlabelled), a "
                 "prediction folder in the ScanNet benchmark layout (masks painted in file order), "
                 "or a folder of build outputs (`batch --out`): every scene's vertex_labels.npy, "
                 "scored per scene and averaged (HOV-SG)")
      ->required();
  app.add_option("--gt", a->gt,
                 "Ground truth: a dataset folder with ground truth, a folder of "
                 "<scene>_sem_label_all.npy (+ _vert_all.npy) arrays, or a benchmark <scene>.txt");
  app.add_option("--gt-semantic", a->gt_semantic,
                 "Ground-truth class id per vertex (.npy/.txt), instead of --gt");
  app.add_option("--positions", a->positions,
                 "Vertex positions for the k-NN fill (.npy (N,>=3) or .ply); default: from --gt");
  app.add_option("--scene", a->scene, "Scene to read from a multi-scene ground-truth folder");
  app.add_option("--classes", a->classes,
                 "Class table: scannet20, scannet200, nyu40, replica or a .tsv file (default: "
                 "scannet20 for a ScanNet scan under the paper protocol, else the ground truth's "
                 "own table, else scannet20)");
  app.add_option("--protocol", a->protocol, kProtocolHelp);
  app.add_option("--ignore", a->ignore,
                 "Ignored classes: auto (replica rule for the replica table, else scannet), "
                 "scannet (names with wall/floor/ceiling/door/window), replica (… or other), none");
  app.add_option("--ignore-class", a->ignore_classes, "Also ignore this class name (repeatable)");
  app.add_option("--fill", a->fill,
                 "k-NN fill: all (official: every vertex takes its k-NN majority), unlabelled, none");
  app.add_option("--k", a->k, "Neighbours of the k-NN majority vote (default 5)");
  app.add_flag("--exclude-ignored-pred", a->exclude_ignored_pred,
               "Count predictions only where the ground truth is evaluated (the official code "
               "also counts them on ignored vertices)");
  app.add_option("--config", a->config_file, "JSON file with semantic evaluation settings");
  app.add_option("--json", a->json, "Write the metrics as JSON to this file");
  app.add_option("--csv", a->csv, "With a folder of build outputs: the per-scene rows and the dataset row as CSV");
  app.footer(
      "Metrics (HOV-SG protocol as run by the paper's code): IoU_c = TP/(GT_c + PRED_c - TP) per "
      "non-ignored class present in the ground truth; mIoU = mean IoU; F-mIoU = IoU weighted by "
      "GT_c; mAcc = mean TP/GT_c; pAcc = sum TP / sum GT_c. See docs/evaluation.md.");

  return [a] {
    const EvalProtocol protocol = evalProtocolFromName(a->protocol);
    SemanticEvalConfig config = configFrom<SemanticEvalConfig>(a->config_file);
    if (a->k) config.k = *a->k;
    if (!a->fill.empty()) config.fill = a->fill;
    if (!a->ignore.empty()) config.ignore = a->ignore;
    for (const auto& c : a->ignore_classes) config.ignore_classes.push_back(c);
    if (a->exclude_ignored_pred) config.count_pred_on_ignored = false;
    try {
      config.validate();
    } catch (const ConfigError& e) {
      throw InputError(e.what());
    }

    if (isSceneOutputsFolder(a->pred)) return runSemanticDataset(*a, config, protocol);
    SceneGroundTruth gt;
    if (!a->gt_semantic.empty()) {
      gt.source = a->gt_semantic;
      gt.scene = a->scene;
      gt.semantic = idsFrom(readPerVertexValues(a->gt_semantic), a->gt_semantic);
    } else if (!a->gt.empty()) {
      gt = loadSceneGroundTruth(a->gt, a->scene);
    } else {
      throw InputError("eval semantic needs --gt or --gt-semantic");
    }
    if (!a->positions.empty()) gt.positions = readVertexPositions(a->positions);
    checkSemanticGroundTruth(gt, config);
    std::vector<std::int64_t> predicted;
    if (fs::is_directory(a->pred)) {
      std::string scene = gt.scene;
      fs::path index = fs::path(a->pred) / (scene + ".txt");
      if (scene.empty() || !fs::exists(index)) {
        const auto scenes = predictionScenes(a->pred);
        if (scenes.size() != 1)
          throw InputError(a->pred, "cannot tell which <scene>.txt to evaluate (" +
                                        std::to_string(scenes.size()) + " found)");
        index = fs::path(a->pred) / (scenes.front() + ".txt");
      }
      const auto preds = readInstancePredictions(index, gt.semantic.size());
      predicted = paintPredictions(preds, gt.semantic.size());
    } else {
      predicted = readPerVertexValues(a->pred);
    }
    const ScoredSemantic scored = scoreSemantic(gt, predicted, a->pred, *a, config, protocol);
    const SemanticResult& result = scored.result;
    std::cout << formatSemanticTable(result);
    if (!a->json.empty()) {
      nlohmann::json j = semanticResultJson(result);
      j["kind"] = "semantic";
      j["scene"] = gt.scene;
      j["class_table"] = scored.table.source();
      j["protocol"] = evalProtocolName(protocol);
      j["config"] = toJson(config);
      writeJson(a->json, j);
    }
    return 0;
  };
}

// ---------------------------------------------------------------------------------------------
// eval instance

struct InstanceArgs {
  std::string pred, gt, gt_instance, gt_semantic, classes, config_file, json, csv;
  std::vector<std::string> scenes, exclude;
  std::string protocol;
  std::optional<int> min_region_size;
  bool class_agnostic = false, all_classes = false;
};

/// One scene for the evaluator: ground truth (moved out of `gt`) and the predictions of `index`.
InstanceScene instanceScene(SceneGroundTruth& gt, const fs::path& index) {
  if (gt.instance.empty()) throw InputError(gt.source, "no instance ground truth");
  InstanceScene scene;
  scene.name = gt.scene;
  scene.predictions = readInstancePredictions(index, gt.instance.size());
  if (!gt.semantic.empty()) scene.gt_class = instanceClassesFromSemantic(gt.instance, gt.semantic);
  scene.gt_instance = std::move(gt.instance);
  return scene;
}

/// Every scene of a folder of build outputs: one AP pooled over all scenes (the benchmark's
/// rule) and each scene's own AP as a row.
int runInstanceDataset(const InstanceArgs& a, const InstanceEvalConfig& config) {
  std::vector<InstanceScene> scenes;
  std::optional<ClassTable> table;
  for (const SceneOutput& s : sceneOutputs(a.pred)) {
    const fs::path folder = s.output / (config.class_agnostic ? "pred_agnostic" : "pred");
    const std::string name = onlyScene(folder);
    SceneGroundTruth gt = datasetGroundTruth(sceneGroundTruth(s, a.gt), name);
    if (!table) table = pickClassTable(a.classes, gt, "scannet200");
    scenes.push_back(instanceScene(gt, folder / (name + ".txt")));
    scenes.back().name = s.name;
  }
  const InstanceApResult pooled = evaluateInstances(scenes, *table, config);
  DatasetTable rows;
  rows.columns = {"AP", "AP50", "AP25"};
  rows.aggregation = "pooled: all scenes' predictions matched per class, one AP per class (ScanNet benchmark)";
  for (const InstanceScene& scene : scenes) {
    const InstanceApResult r = evaluateInstances(std::span(&scene, 1), *table, config);
    rows.scenes.push_back({scene.name, {r.ap, r.ap50, r.ap25}});
  }
  rows.dataset = {"dataset", {pooled.ap, pooled.ap50, pooled.ap25}};
  std::cout << formatInstanceTable(pooled, a.all_classes) << "\n" << rows.text();
  if (!a.json.empty()) {
    nlohmann::json j = instanceResultJson(pooled);
    j["kind"] = "instance";
    j["class_table"] = table->source();
    j["config"] = toJson(config);
    j["dataset"] = rows.json();
    writeJson(a.json, j);
  }
  writeCsv(a.csv, rows);
  return 0;
}

Action setupInstance(CLI::App& app) {
  auto a = std::make_shared<InstanceArgs>();
  app.add_option("--pred", a->pred,
                 "Prediction folder in the ScanNet benchmark layout: <scene>.txt lines "
                 "'pred_mask/<scene>_<k>.txt <class id> <confidence>' + mask files; or a folder "
                 "of build outputs (`batch --out`): every scene's pred/ (pred_agnostic/ with "
                 "--class-agnostic), pooled into one AP as the benchmark does, with per-scene rows")
      ->required();
  app.add_option("--gt", a->gt,
                 "Ground truth: a dataset folder with ground truth, a folder of "
                 "<scene>_ins_label_all.npy + _sem_label_all.npy arrays, or benchmark "
                 "<scene>.txt file(s) (class*1000+instance per vertex)");
  app.add_option("--gt-instance", a->gt_instance,
                 "Ground-truth instance id per vertex (.npy/.txt, 0 = none), instead of --gt");
  app.add_option("--gt-semantic", a->gt_semantic,
                 "Ground-truth class id per vertex for --gt-instance (an instance's class = its "
                 "most frequent id)");
  app.add_option("--scene", a->scenes,
                 "Scene(s) to evaluate (repeatable; default: every <scene>.txt in --pred)");
  app.add_option("--classes", a->classes,
                 "Class table: scannet200, scannet20, nyu40, replica or a .tsv file (default: the "
                 "ground truth's own table, else scannet200)");
  app.add_option("--exclude", a->exclude,
                 "Classes left out (default wall,floor: ScanNet200 -> 198 classes; 'none' keeps all)")
      ->delimiter(',');
  app.add_flag("--class-agnostic", a->class_agnostic,
               "One class for every prediction; the ground-truth instances follow --protocol "
               "(paper: every GT id, the unannotated vertices one more instance, wall and floor "
               "included; benchmark: annotated instances of evaluated classes, the rest void)");
  app.add_option("--protocol", a->protocol, kProtocolHelp);
  app.add_option("--min-region-size", a->min_region_size,
                 "Smallest GT instance / prediction in vertices (default 100)");
  app.add_flag("--all-classes", a->all_classes, "Print every class, also those without data");
  app.add_option("--config", a->config_file, "JSON file with instance evaluation settings");
  app.add_option("--json", a->json, "Write the metrics as JSON to this file");
  app.add_option("--csv", a->csv, "With a folder of build outputs: the per-scene rows and the dataset row as CSV");
  app.footer(
      "AP as the ScanNet benchmark evaluator computes it: mean over overlaps 0.50:0.05:0.90 and "
      "classes with ground truth; AP50, AP25 at one overlap. See docs/evaluation.md.");

  return [a] {
    InstanceEvalConfig config = configFrom<InstanceEvalConfig>(a->config_file);
    if (a->exclude == std::vector<std::string>{"none"}) config.exclude_classes.clear();
    else if (!a->exclude.empty()) config.exclude_classes = a->exclude;
    if (a->class_agnostic) config.class_agnostic = true;
    if (!a->protocol.empty())
      config.agnostic_ground_truth =
          protocolRules(evalProtocolFromName(a->protocol)).agnostic_ground_truth;
    if (a->min_region_size) config.min_region_size = *a->min_region_size;
    try {
      config.validate();
    } catch (const ConfigError& e) {
      throw InputError(e.what());
    }

    if (isSceneOutputsFolder(a->pred)) return runInstanceDataset(*a, config);
    const auto pred_scenes = predictionScenes(a->pred);
    std::vector<SceneGroundTruth> gts;
    std::vector<fs::path> indexes;
    const auto indexFor = [&](const std::string& scene) {
      fs::path index = fs::path(a->pred) / (scene + ".txt");
      if (!fs::exists(index)) {
        if (!a->scenes.empty() || pred_scenes.size() != 1)
          throw InputError(index, "no prediction file for scene '" + scene + "'");
        index = fs::path(a->pred) / (pred_scenes.front() + ".txt");
      }
      return index;
    };

    if (!a->gt_instance.empty()) {
      SceneGroundTruth gt;
      gt.source = a->gt_instance;
      gt.instance = idsFrom(readPerVertexValues(a->gt_instance), a->gt_instance);
      if (!a->gt_semantic.empty())
        gt.semantic = idsFrom(readPerVertexValues(a->gt_semantic), a->gt_semantic);
      else if (!config.class_agnostic)
        throw InputError("--gt-instance needs --gt-semantic (or --class-agnostic)");
      if (!gt.semantic.empty() && gt.semantic.size() != gt.instance.size())
        throw InputError(a->gt_semantic, "has " + std::to_string(gt.semantic.size()) +
                                             " vertices but " + a->gt_instance + " has " +
                                             std::to_string(gt.instance.size()));
      gt.scene = a->scenes.empty() ? (pred_scenes.size() == 1 ? pred_scenes.front() : "")
                                   : a->scenes.front();
      if (gt.scene.empty())
        throw InputError(a->pred, "several scenes in the prediction folder; name one with --scene");
      indexes.push_back(indexFor(gt.scene));
      gts.push_back(std::move(gt));
    } else if (!a->gt.empty()) {
      const bool multi = fs::is_directory(a->gt) && !groundTruthScenes(a->gt).empty() &&
                         detectDatasetFormat(a->gt).empty();
      if (multi) {
        const auto scenes = a->scenes.empty() ? pred_scenes : a->scenes;
        if (scenes.empty()) throw InputError(a->pred, "no <scene>.txt prediction files");
        for (const auto& s : scenes) {
          gts.push_back(loadSceneGroundTruth(a->gt, s));
          indexes.push_back(indexFor(s));
        }
      } else {
        gts.push_back(loadSceneGroundTruth(a->gt, a->scenes.empty() ? "" : a->scenes.front()));
        indexes.push_back(indexFor(gts.back().scene));
      }
    } else {
      throw InputError("eval instance needs --gt or --gt-instance");
    }

    std::vector<InstanceScene> scenes;
    for (std::size_t i = 0; i < gts.size(); ++i) scenes.push_back(instanceScene(gts[i], indexes[i]));
    const ClassTable table = pickClassTable(a->classes, gts.front(), "scannet200");
    const InstanceApResult result = evaluateInstances(scenes, table, config);
    std::cout << formatInstanceTable(result, a->all_classes);
    if (!a->json.empty()) {
      nlohmann::json j = instanceResultJson(result);
      j["kind"] = "instance";
      j["class_table"] = table.source();
      j["config"] = toJson(config);
      j["scene_names"] = nlohmann::json::array();
      for (const auto& s : scenes) j["scene_names"].push_back(s.name);
      writeJson(a->json, j);
    }
    return 0;
  };
}

// ---------------------------------------------------------------------------------------------

EvalRegistrar semanticKind{{"semantic",
                            "Per-vertex semantic segmentation: mIoU, F-mIoU, mAcc (HOV-SG protocol)",
                            10, [](CLI::App& app, const GlobalOptions&) { return setupSemantic(app); }}};
EvalRegistrar instanceKind{{"instance",
                            "3D instance segmentation: AP, AP50, AP25 (ScanNet benchmark evaluator)",
                            20, [](CLI::App& app, const GlobalOptions&) { return setupInstance(app); }}};

Action setupEval(CLI::App& app, const GlobalOptions& global) {
  app.require_subcommand(1);
  auto chosen = std::make_shared<Action>();
  std::vector<EvalKind> kinds = evalRegistry();
  std::stable_sort(kinds.begin(), kinds.end(),
                   [](const EvalKind& a, const EvalKind& b) { return a.order < b.order; });
  for (const EvalKind& kind : kinds) {
    CLI::App* sub = app.add_subcommand(kind.name, kind.summary);
    Action run = kind.setup(*sub, global);
    sub->callback([chosen, run] { *chosen = run; });
  }
  return [chosen] { return *chosen ? (*chosen)() : 0; };
}

Registrar eval_command{{"eval", "Score predictions with the papers' evaluation protocols", 70, setupEval}};

}  // namespace
}  // namespace og::cli
