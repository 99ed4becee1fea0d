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
#include "og/eval/protocol.hpp"
#include "og/io/atomic_output.hpp"
#include "og/pipeline/evaluate_outputs.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

using Action = std::function<int()>;

template <class Config>
Config configFrom(const std::string& file) {
  if (file.empty()) return Config{};
  return loadConfig<Config>(loadJsonFile(file), file);
}

/// Prints the outcome and writes --json and --csv (the CSV of a folder of build outputs).
int report(const EvalOutcome& outcome, const std::string& json, const std::string& csv) {
  std::cout << outcome.text;
  if (!json.empty()) writeFileAtomic(json, [&](std::ostream& out) { out << outcome.json.dump(2) << "\n"; });
  if (!csv.empty() && !outcome.csv.empty()) writeFileAtomic(csv, [&](std::ostream& out) { out << outcome.csv; });
  return 0;
}

// ---------------------------------------------------------------------------------------------
// eval semantic

constexpr const char* kProtocolHelp =
    "Evaluation protocol: paper (the authors' evaluation scripts, default) or benchmark "
    "(ScanNet-benchmark conventions); see docs/evaluation.md#protocols";

struct SemanticArgs {
  SemanticEvalRequest request;
  std::string config_file, json, csv;
  std::string protocol = "paper";
  std::optional<int> k;
  std::string fill, ignore;
  std::vector<std::string> ignore_classes;
  bool exclude_ignored_pred = false;
};

Action setupSemantic(CLI::App& app) {
  auto a = std::make_shared<SemanticArgs>();
  app.add_option("--pred", a->request.pred,
                 "Predicted class id per vertex: .npy or .txt (ids <= 0 = unlabelled), a "
                 "prediction folder in the ScanNet benchmark layout (masks painted in file order), "
                 "or a folder of build outputs (`batch --out`): every scene's vertex_labels.npy, "
                 "scored per scene and averaged (HOV-SG)")
      ->required();
  app.add_option("--gt", a->request.gt,
                 "Ground truth: a dataset folder with ground truth, a folder of "
                 "<scene>_sem_label_all.npy (+ _vert_all.npy) arrays, or a benchmark <scene>.txt");
  app.add_option("--gt-semantic", a->request.gt_semantic,
                 "Ground-truth class id per vertex (.npy/.txt), instead of --gt");
  app.add_option("--positions", a->request.positions,
                 "Vertex positions for the k-NN fill (.npy (N,>=3) or .ply); default: from --gt");
  app.add_option("--scene", a->request.scene, "Scene to read from a multi-scene ground-truth folder");
  app.add_option("--classes", a->request.classes,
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
    SemanticEvalRequest r = a->request;
    r.protocol = evalProtocolFromName(a->protocol);
    r.config = configFrom<SemanticEvalConfig>(a->config_file);
    if (a->k) r.config.k = *a->k;
    if (!a->fill.empty()) r.config.fill = a->fill;
    if (!a->ignore.empty()) r.config.ignore = a->ignore;
    for (const auto& c : a->ignore_classes) r.config.ignore_classes.push_back(c);
    if (a->exclude_ignored_pred) r.config.count_pred_on_ignored = false;
    return report(evaluateSemanticPredictions(r), a->json, a->csv);
  };
}

// ---------------------------------------------------------------------------------------------
// eval instance

struct InstanceArgs {
  InstanceEvalRequest request;
  std::string config_file, json, csv, protocol;
  std::vector<std::string> exclude;
  std::optional<int> min_region_size;
  bool class_agnostic = false;
};

Action setupInstance(CLI::App& app) {
  auto a = std::make_shared<InstanceArgs>();
  app.add_option("--pred", a->request.pred,
                 "Prediction folder in the ScanNet benchmark layout: <scene>.txt lines "
                 "'pred_mask/<scene>_<k>.txt <class id> <confidence>' + mask files; or a folder "
                 "of build outputs (`batch --out`): every scene's pred/ (pred_agnostic/ with "
                 "--class-agnostic), pooled into one AP as the benchmark does, with per-scene rows")
      ->required();
  app.add_option("--gt", a->request.gt,
                 "Ground truth: a dataset folder with ground truth, a folder of "
                 "<scene>_ins_label_all.npy + _sem_label_all.npy arrays, or benchmark "
                 "<scene>.txt file(s) (class*1000+instance per vertex)");
  app.add_option("--gt-instance", a->request.gt_instance,
                 "Ground-truth instance id per vertex (.npy/.txt, 0 = none), instead of --gt");
  app.add_option("--gt-semantic", a->request.gt_semantic,
                 "Ground-truth class id per vertex for --gt-instance (an instance's class = its "
                 "most frequent id)");
  app.add_option("--scene", a->request.scenes,
                 "Scene(s) to evaluate (repeatable; default: every <scene>.txt in --pred)");
  app.add_option("--classes", a->request.classes,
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
  app.add_flag("--all-classes", a->request.all_classes, "Print every class, also those without data");
  app.add_option("--config", a->config_file, "JSON file with instance evaluation settings");
  app.add_option("--json", a->json, "Write the metrics as JSON to this file");
  app.add_option("--csv", a->csv, "With a folder of build outputs: the per-scene rows and the dataset row as CSV");
  app.footer(
      "AP as the ScanNet benchmark evaluator computes it: mean over overlaps 0.50:0.05:0.90 and "
      "classes with ground truth; AP50, AP25 at one overlap. See docs/evaluation.md.");

  return [a] {
    InstanceEvalRequest r = a->request;
    InstanceEvalConfig& config = r.config;
    config = configFrom<InstanceEvalConfig>(a->config_file);
    if (a->exclude == std::vector<std::string>{"none"}) config.exclude_classes.clear();
    else if (!a->exclude.empty()) config.exclude_classes = a->exclude;
    if (a->class_agnostic) config.class_agnostic = true;
    if (!a->protocol.empty())
      config.agnostic_ground_truth = protocolRules(evalProtocolFromName(a->protocol)).agnostic_ground_truth;
    if (a->min_region_size) config.min_region_size = *a->min_region_size;
    return report(evaluateInstancePredictions(r), a->json, a->csv);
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
