// octree-graph eval <kind>: score predictions with the papers' evaluation protocols. Each kind
// registers itself in evalRegistry() (command.hpp): semantic and instance here (predictions
// against ground truth), retrieval and planning in cmd_eval_graphs.cpp (graphs against it).
#include "command.hpp"
#include "og/eval/protocol.hpp"

namespace og::cli {
namespace {

struct SemanticArgs {
  SemanticEvalRequest request;
  ReportFiles report;
};

std::function<int()> setupSemantic(CLI::App& app, GlobalOptions&) {
  auto a = std::make_shared<SemanticArgs>();
  SemanticEvalConfig& cfg = a->request.config;
  app.add_option("--pred", a->request.pred,
                 "Predicted class id per vertex: .npy or .txt (ids <= 0 = unlabelled), a prediction folder in the "
                 "ScanNet benchmark layout (masks painted in file order), or a folder of build outputs (`batch "
                 "--out`): every scene's vertex_labels.npy, scored per scene and averaged (HOV-SG)")->required();
  app.add_option("--gt", a->request.gt,
                 "Ground truth: a dataset folder with ground truth, a folder of "
                 "<scene>_sem_label_all.npy (+ _vert_all.npy) arrays, or a benchmark <scene>.txt");
  app.add_option("--gt-semantic", a->request.gt_semantic,
                 "Ground-truth class id per vertex (.npy/.txt), instead of --gt");
  app.add_option("--positions", a->request.positions,
                 "Vertex positions for the k-NN fill (.npy (N,>=3) or .ply); default: from --gt");
  app.add_option("--scene", a->request.scene, "Scene to read from a multi-scene ground-truth folder");
  app.add_option("--classes", a->request.classes,
                 "Class table: scannet20, scannet200, nyu40, replica or a .tsv file (default: scannet20 for a "
                 "ScanNet scan under the paper protocol, else the ground truth's own table, else scannet20)");
  app.add_option_function<std::string>(
      "--protocol", [&r = a->request](const std::string& name) { r.protocol = evalProtocolFromName(name); },
      kEvalProtocolHelp);
  addConfigOption(app, cfg, "JSON file with semantic evaluation settings");
  app.add_option("--ignore", cfg.ignore,
                 "Ignored classes: auto (replica rule for the replica table, else scannet), "
                 "scannet (names with wall/floor/ceiling/door/window), replica (… or other), none");
  auto also_ignore = [&cfg](const std::vector<std::string>& names) {
    cfg.ignore_classes.insert(cfg.ignore_classes.end(), names.begin(), names.end());
  };
  app.add_option_function<std::vector<std::string>>("--ignore-class", also_ignore,
                                                    "Also ignore this class name (repeatable)");
  app.add_option("--fill", cfg.fill,
                 "k-NN fill: all (official: every vertex takes its k-NN majority), unlabelled, none");
  app.add_option("--k", cfg.k, "Neighbours of the k-NN majority vote");
  app.add_flag_callback("--exclude-ignored-pred", [&cfg] { cfg.count_pred_on_ignored = false; },
                        "Count predictions only where the ground truth is evaluated (the official code "
                        "also counts them on ignored vertices)");
  addReportOptions(app, a->report);
  app.footer(
      "Metrics (HOV-SG protocol as run by the paper's code): IoU_c = TP/(GT_c + PRED_c - TP) per "
      "non-ignored class present in the ground truth; mIoU = mean IoU; F-mIoU = IoU weighted by "
      "GT_c; mAcc = mean TP/GT_c; pAcc = sum TP / sum GT_c. See docs/evaluation.md.");
  return [a] {
    checkOptions(a->request.config);
    return reportOutcome(evaluateSemanticPredictions(a->request), a->report);
  };
}

Registrar semanticKind{{"semantic", "Per-vertex semantic segmentation: mIoU, F-mIoU, mAcc (HOV-SG protocol)", 10,
                        setupSemantic},
                       evalRegistry()};

std::function<int()> setupEval(CLI::App& app, GlobalOptions& global) {
  app.require_subcommand(1);
  const auto chosen = addCommands(app, evalRegistry(), global);
  return [chosen] { return *chosen ? (*chosen)() : 0; };
}

Registrar eval_command{{"eval", "Score predictions with the papers' evaluation protocols", 70, setupEval}};

struct InstanceArgs {
  InstanceEvalRequest request;
  ReportFiles report;
};

std::function<int()> setupInstance(CLI::App& app, GlobalOptions&) {
  auto a = std::make_shared<InstanceArgs>();
  InstanceEvalConfig& cfg = a->request.config;
  addConfigOption(app, cfg, "JSON file with instance evaluation settings");
  app.add_option("--pred", a->request.pred,
                 "Prediction folder in the ScanNet benchmark layout: <scene>.txt lines 'pred_mask/<scene>_<k>.txt "
                 "<class id> <confidence>' + mask files; or a folder of build outputs (`batch --out`): every scene's "
                 "pred/ (pred_agnostic/ with --class-agnostic), pooled into one AP as the benchmark does, with "
                 "per-scene rows")
      ->required();
  app.add_option("--gt", a->request.gt,
                 "Ground truth: a dataset folder with ground truth, a folder of <scene>_ins_label_all.npy + "
                 "_sem_label_all.npy arrays, or benchmark <scene>.txt file(s) (class*1000+instance per vertex)");
  app.add_option("--gt-instance", a->request.gt_instance,
                 "Ground-truth instance id per vertex (.npy/.txt, 0 = none), instead of --gt");
  app.add_option("--gt-semantic", a->request.gt_semantic,
                 "Ground-truth class id per vertex for --gt-instance (an instance's class = its most frequent id)");
  app.add_option("--scene", a->request.scenes,
                 "Scene(s) to evaluate (repeatable; default: every <scene>.txt in --pred)");
  app.add_option("--classes", a->request.classes,
                 "Class table: scannet200, scannet20, nyu40, replica or a .tsv file (default: the "
                 "ground truth's own table, else scannet200)");
  auto exclude = [&cfg](const std::vector<std::string>& names) {
    cfg.exclude_classes = names == std::vector<std::string>{"none"} ? std::vector<std::string>{} : names;
  };
  app.add_option_function<std::vector<std::string>>(
         "--exclude", exclude, "Classes left out (default wall,floor: ScanNet200 -> 198 classes; 'none' keeps all)")
      ->delimiter(',');
  app.add_flag("--class-agnostic", cfg.class_agnostic,
               "One class for every prediction; the ground-truth instances follow --protocol "
               "(paper: every GT id, the unannotated vertices one more instance, wall and floor "
               "included; benchmark: annotated instances of evaluated classes, the rest void)");
  app.add_option_function<std::string>("--protocol", [&cfg](const std::string& name) {
    cfg.agnostic_ground_truth = protocolRules(evalProtocolFromName(name)).agnostic_ground_truth;
  }, kEvalProtocolHelp);
  app.add_option("--min-region-size", cfg.min_region_size, "Smallest GT instance / prediction in vertices");
  app.add_flag("--all-classes", a->request.all_classes, "Print every class, also those without data");
  addReportOptions(app, a->report);
  app.footer(
      "AP as the ScanNet benchmark evaluator computes it: mean over overlaps 0.50:0.05:0.90 and "
      "classes with ground truth; AP50, AP25 at one overlap. See docs/evaluation.md.");
  return [a] {
    checkOptions(a->request.config);
    return reportOutcome(evaluateInstancePredictions(a->request), a->report);
  };
}

Registrar instanceKind{{"instance", "3D instance segmentation: AP, AP50, AP25 (ScanNet benchmark evaluator)", 20,
                        setupInstance},
                       evalRegistry()};

}  // namespace
}  // namespace og::cli
