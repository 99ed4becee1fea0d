// octree-graph eval <kind>: score predictions with the papers' evaluation protocols.
// Each kind registers itself with an EvalRegistrar (command.hpp): semantic here; instance,
// retrieval and planning in their own files.
#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>

#include "command.hpp"
#include "og/eval/protocol.hpp"
#include "og/io/atomic_output.hpp"
#include "og/pipeline/evaluate_outputs.hpp"

namespace og::cli {
namespace {

using Action = std::function<int()>;

// ---------------------------------------------------------------------------------------------
// eval semantic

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
  app.add_option("--protocol", a->protocol, kEvalProtocolHelp);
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
    r.config = configFromFile<SemanticEvalConfig>(a->config_file);
    if (a->k) r.config.k = *a->k;
    if (!a->fill.empty()) r.config.fill = a->fill;
    if (!a->ignore.empty()) r.config.ignore = a->ignore;
    for (const auto& c : a->ignore_classes) r.config.ignore_classes.push_back(c);
    if (a->exclude_ignored_pred) r.config.count_pred_on_ignored = false;
    return reportOutcome(evaluateSemanticPredictions(r), a->json, a->csv);
  };
}

// ---------------------------------------------------------------------------------------------

EvalRegistrar semanticKind{{"semantic",
                            "Per-vertex semantic segmentation: mIoU, F-mIoU, mAcc (HOV-SG protocol)",
                            10, [](CLI::App& app, const GlobalOptions&) { return setupSemantic(app); }}};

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

int reportOutcome(const EvalOutcome& outcome, const std::string& json, const std::string& csv) {
  std::cout << outcome.text;
  if (!json.empty()) writeFileAtomic(json, [&](std::ostream& out) { out << outcome.json.dump(2) << "\n"; });
  if (!csv.empty() && !outcome.csv.empty()) writeFileAtomic(csv, [&](std::ostream& out) { out << outcome.csv; });
  return 0;
}

}  // namespace og::cli
