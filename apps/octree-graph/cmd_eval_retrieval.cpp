// octree-graph eval retrieval: Sr3D-style queries generated from ground truth, Acc@0.1 / 0.25.
#include <optional>

#include "command.hpp"
#include "og/pipeline/evaluate_graphs.hpp"

namespace og::cli {
namespace {

struct EvalRetrievalArgs {
  RetrievalEvalRequest request;
  std::string encoder = "auto", data = defaultDataDir(), config_file, generator_file, json, csv;
  std::optional<int> queries, per_relation;
  std::optional<std::uint64_t> seed;
};

int runEvalRetrieval(const EvalRetrievalArgs& a) {
  RetrievalEvalRequest r = a.request;
  r.generator = configFromFile<QueryGeneratorConfig>(a.generator_file);
  if (a.queries) r.generator.max_queries = *a.queries;
  if (a.per_relation) r.generator.max_per_relation = *a.per_relation;
  if (a.seed) r.generator.seed = *a.seed;
  r.retrieval = configFromFile<RetrievalConfig>(a.config_file);
  r.encoder = parseTextEncoderKind(a.encoder);
  r.data_dir = a.data;
  return reportOutcome(evaluateRetrievalOnGraphs(r), a.json, a.csv);
}

std::function<int()> setupEvalRetrieval(CLI::App& app) {
  auto a = std::make_shared<EvalRetrievalArgs>();
  RetrievalEvalRequest& r = a->request;
  app.add_option("graph", r.graph,
                 "The .ogx Octree-Graph of the scene, or a folder of build outputs (`batch --out`): "
                 "every scene's scene.ogx against its scan's ground truth, pooled");
  app.add_option("--gt", r.gt,
                 "Ground truth: a scan folder with gt/objects.json (octree-graph synth / "
                 "render-cloud), an objects.json, or a folder of ScanNet <scene>_*_label_all.npy "
                 "arrays; with a folder of build outputs: a folder of scans, a batch manifest, or "
                 "nothing (each scene's own scan)");
  app.add_option("--scene", r.scene, "Scene of a ScanNet array folder with several");
  app.add_option("--classes", r.classes,
                 "Class table (id, name TSV) of ScanNet arrays (default "
                 "../scannet-meta/nyu40_classes.tsv beside the folder)");
  app.add_option("--queries", a->queries, "At most this many queries (relations take turns; 0 = all)");
  app.add_option("--per-relation", a->per_relation, "At most this many per relation (default 25; 0 = all)");
  app.add_option("--seed", a->seed, "Seed of the query selection and templates (default 0)");
  app.add_flag("--gt-graph", r.gt_graph, "Evaluate on a graph of the ground-truth boxes with label features (upper bound)");
  app.add_option("--save-graph", r.save_graph, "With --gt-graph: also write that graph (.ogx)");
  app.add_option("--encoder", a->encoder, "Text encoder: auto, clip, hash")->capture_default_str();
  app.add_option("--data", a->data, "Shared data folder (default $OG_DATA_DIR or ../shared/data)");
  app.add_option("--config", a->config_file, "JSON file with retrieval settings");
  app.add_option("--generator", a->generator_file, "JSON file with query generator settings");
  app.add_flag("--list", r.list, "Print every query with its outcome");
  app.add_option("--json", a->json, "Write the metrics and every query's outcome as JSON");
  app.add_option("--csv", a->csv, "With a folder of build outputs: the per-scene rows and the dataset row as CSV");
  app.footer(
      "Generates Sr3D-style queries from the ground truth (a target with same-class distractors,\n"
      "a unique anchor, a template utterance), parses and executes each on the graph, and counts\n"
      "a hit when the best node's box has IoU >= 0.1 / 0.25 with the target's (Acc@0.1, "
      "Acc@0.25),\nper relation, with the parser's coverage. See docs/retrieval.md.");
  return [a] { return runEvalRetrieval(*a); };
}

EvalRegistrar retrievalKind{{"retrieval", "Text retrieval: Acc@0.1 / Acc@0.25 on generated Sr3D-style queries", 30,
                             [](CLI::App& app, const GlobalOptions&) { return setupEvalRetrieval(app); }}};

}  // namespace
}  // namespace og::cli
