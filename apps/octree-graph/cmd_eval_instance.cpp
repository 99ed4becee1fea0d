// octree-graph eval instance: 3D instance segmentation AP as the ScanNet benchmark evaluator
// computes it (og::evaluateInstancePredictions).
#include <optional>

#include "command.hpp"

namespace og::cli {
namespace {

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
  app.add_option("--protocol", a->protocol, kEvalProtocolHelp);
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
    config = configFromFile<InstanceEvalConfig>(a->config_file);
    if (a->exclude == std::vector<std::string>{"none"}) config.exclude_classes.clear();
    else if (!a->exclude.empty()) config.exclude_classes = a->exclude;
    if (a->class_agnostic) config.class_agnostic = true;
    if (!a->protocol.empty())
      config.agnostic_ground_truth = protocolRules(evalProtocolFromName(a->protocol)).agnostic_ground_truth;
    if (a->min_region_size) config.min_region_size = *a->min_region_size;
    return reportOutcome(evaluateInstancePredictions(r), a->json, a->csv);
  };
}

EvalRegistrar instanceKind{{"instance",
                            "3D instance segmentation: AP, AP50, AP25 (ScanNet benchmark evaluator)",
                            20, [](CLI::App& app, const GlobalOptions&) { return setupInstance(app); }}};

}  // namespace
}  // namespace og::cli
