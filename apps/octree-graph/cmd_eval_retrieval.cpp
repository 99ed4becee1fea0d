// octree-graph eval retrieval: Sr3D-style queries generated from ground truth, Acc@0.1 / 0.25.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "command.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/graph/ogx.hpp"
#include "og/eval/dataset_table.hpp"
#include "og/io/atomic_output.hpp"
#include "og/pipeline/batch.hpp"
#include "og/query/graph_encoder.hpp"
#include "og/query/retrieval_benchmark.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

struct EvalRetrievalArgs {
  std::string graph, gt, scene, classes, encoder = "auto", data = defaultDataDir(), config_file, generator_file, json,
      save_graph, csv;
  std::optional<int> queries, per_relation;
  std::optional<std::uint64_t> seed;
  bool gt_graph = false, list = false;
};

QueryGeneratorConfig generatorConfig(const EvalRetrievalArgs& a) {
  QueryGeneratorConfig gen = a.generator_file.empty()
                                 ? QueryGeneratorConfig{}
                                 : loadConfig<QueryGeneratorConfig>(loadJsonFile(a.generator_file),
                                                                    a.generator_file);
  if (a.queries) gen.max_queries = *a.queries;
  if (a.per_relation) gen.max_per_relation = *a.per_relation;
  if (a.seed) gen.seed = *a.seed;
  return gen;
}

RetrievalConfig retrievalConfig(const EvalRetrievalArgs& a) {
  return a.config_file.empty() ? RetrievalConfig{}
                               : loadConfig<RetrievalConfig>(loadJsonFile(a.config_file), a.config_file);
}

std::vector<double> tallyRow(const RetrievalTally& t) {
  return {t.acc010(), t.acc025(), t.bound025(), t.anchoredBound025(), t.coverage(), double(t.queries)};
}

/// Every scene of a folder of build outputs: queries generated per scene, accuracy pooled over
/// all queries (as Sr3D reports it) and per-scene rows.
int runRetrievalDataset(const EvalRetrievalArgs& a) {
  const QueryGeneratorConfig gen = generatorConfig(a);
  const RetrievalConfig config = retrievalConfig(a);
  DatasetTable table;
  table.columns = {"Acc@0.1", "Acc@0.25", "bound@.25", "anchored@.25", "coverage", "queries"};
  table.aggregation = "pooled over every scene's queries";
  RetrievalTally total;
  nlohmann::json scenes = nlohmann::json::array();
  for (const SceneOutput& s : sceneOutputs(a.graph)) {
    const GroundTruthLocation where = sceneGroundTruth(s, a.gt);
    const GroundTruthScene scene = loadBenchmarkScene(where.path, where.scene, a.classes);
    const std::vector<BenchmarkQuery> queries = generateQueries(scene, gen);
    const OctreeGraph graph = loadOgx(s.output / "scene.ogx");
    const GraphEncoder encoder = textEncoderForGraph(graph, parseTextEncoderKind(a.encoder), a.data);
    const RetrievalEvaluation ev = evaluateRetrieval(Retriever(graph, *encoder.encoder, config), scene, queries);
    total += ev.overall;
    table.scenes.push_back({s.name, tallyRow(ev.overall)});
    nlohmann::json j = toJson(ev, queries);
    j.erase("queries");
    j["scene"] = s.name;
    j["encoder"] = encoder.encoder->name();
    scenes.push_back(std::move(j));
  }
  table.dataset = {"dataset", tallyRow(total)};
  std::cout << table.text();
  if (!a.json.empty()) {
    const nlohmann::json j{{"kind", "retrieval"}, {"dataset", table.json()}, {"scenes", scenes},
                           {"generator", toJson(gen)}, {"retrieval", toJson(config)}};
    writeFileAtomic(a.json, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
  if (!a.csv.empty()) writeFileAtomic(a.csv, [&](std::ostream& out) { out << table.csv(); });
  return 0;
}

int runEvalRetrieval(const EvalRetrievalArgs& a) {
  if (a.graph.empty() == !a.gt_graph)
    throw InputError("give a graph file or --gt-graph (not both)");
  if (!a.gt_graph && isSceneOutputsFolder(a.graph)) return runRetrievalDataset(a);
  if (a.gt.empty()) throw InputError("eval retrieval needs --gt (the scan's ground truth)");
  const QueryGeneratorConfig gen = generatorConfig(a);
  const RetrievalConfig config = retrievalConfig(a);

  const GroundTruthScene scene = loadBenchmarkScene(a.gt, a.scene, a.classes);
  const std::vector<BenchmarkQuery> queries = generateQueries(scene, gen);

  OctreeGraph graph;
  GraphEncoder encoder;
  if (a.gt_graph) {
    const auto kind = parseTextEncoderKind(a.encoder);
    encoder.encoder = makeTextEncoder(kind, a.data);
    encoder.reason = "builds the ground-truth graph's features";
    graph = groundTruthGraph(scene, *encoder.encoder);
    if (!a.save_graph.empty()) saveOgx(graph, a.save_graph);
  } else {
    graph = loadOgx(a.graph);
    encoder = textEncoderForGraph(graph, parseTextEncoderKind(a.encoder), a.data);
  }
  const Retriever retriever(graph, *encoder.encoder, config);
  const RetrievalEvaluation ev = evaluateRetrieval(retriever, scene, queries);

  std::cout << fmt::format(
      "scene {} ({} objects) vs {} ({} nodes); encoder {} ({})\n{} queries generated (seed {})\n\n",
      scene.name, scene.objects.size(), a.gt_graph ? "its ground-truth graph" : a.graph,
      graph.nodes.size(), encoder.encoder->name(), encoder.reason, queries.size(), gen.seed);
  std::cout << formatRetrievalTable(ev);
  std::cout << fmt::format(
      "\nbound: the accuracy of always answering with the node that overlaps the target most "
      "(what the graph allows);\nanchored: the same, also missing where the engine cannot locate an "
      "anchor (none of the candidates for its noun lies on it).\nparsed as generated: {}/{}. Paper (Sr3D+, 526 queries, 8 "
      "ScanNet scenes): Acc@0.1 0.26, Acc@0.25 0.23.\n",
      ev.overall.plan_matches, ev.overall.queries);
  if (a.list) {
    std::cout << "\n";
    for (const QueryEvaluation& r : ev.results) {
      const BenchmarkQuery& q = queries[r.query];
      std::cout << fmt::format("{:<5} IoU {:.2f}  target {:>4}  answer {:>4}  \"{}\"{}\n",
                               r.iou >= 0.25f ? "hit" : "miss", r.iou, q.target_id,
                               r.answer_id ? std::to_string(*r.answer_id) : "-", q.utterance,
                               r.failure.empty() ? "" : "  (" + r.failure + ")");
    }
  }
  if (!a.json.empty()) {
    nlohmann::json j = toJson(ev, queries);
    j["kind"] = "retrieval";
    j["scene"] = scene.name;
    j["graph"] = a.gt_graph ? "ground truth" : a.graph;
    j["encoder"] = encoder.encoder->name();
    j["generator"] = toJson(gen);
    j["retrieval"] = toJson(config);
    writeFileAtomic(a.json, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
  return 0;
}

std::function<int()> setupEvalRetrieval(CLI::App& app) {
  auto a = std::make_shared<EvalRetrievalArgs>();
  app.add_option("graph", a->graph,
                 "The .ogx Octree-Graph of the scene, or a folder of build outputs (`batch --out`): "
                 "every scene's scene.ogx against its scan's ground truth, pooled");
  app.add_option("--gt", a->gt,
                 "Ground truth: a scan folder with gt/objects.json (octree-graph synth / "
                 "render-cloud), an objects.json, or a folder of ScanNet <scene>_*_label_all.npy "
                 "arrays; with a folder of build outputs: a folder of scans, a batch manifest, or "
                 "nothing (each scene's own scan)");
  app.add_option("--scene", a->scene, "Scene of a ScanNet array folder with several");
  app.add_option("--classes", a->classes,
                 "Class table (id, name TSV) of ScanNet arrays (default "
                 "../scannet-meta/nyu40_classes.tsv beside the folder)");
  app.add_option("--queries", a->queries, "At most this many queries (relations take turns; 0 = all)");
  app.add_option("--per-relation", a->per_relation, "At most this many per relation (default 25; 0 = all)");
  app.add_option("--seed", a->seed, "Seed of the query selection and templates (default 0)");
  app.add_flag("--gt-graph", a->gt_graph,
               "Evaluate on a graph of the ground-truth boxes with label features (upper bound)");
  app.add_option("--save-graph", a->save_graph, "With --gt-graph: also write that graph (.ogx)");
  app.add_option("--encoder", a->encoder, "Text encoder: auto, clip, hash")->capture_default_str();
  app.add_option("--data", a->data, "Shared data folder (default $OG_DATA_DIR or ../shared/data)");
  app.add_option("--config", a->config_file, "JSON file with retrieval settings");
  app.add_option("--generator", a->generator_file, "JSON file with query generator settings");
  app.add_flag("--list", a->list, "Print every query with its outcome");
  app.add_option("--json", a->json, "Write the metrics and every query's outcome as JSON");
  app.add_option("--csv", a->csv, "With a folder of build outputs: the per-scene rows and the dataset row as CSV");
  app.footer(
      "Generates Sr3D-style queries from the ground truth (a target with same-class distractors,\n"
      "a unique anchor, a template utterance), parses and executes each on the graph, and counts\n"
      "a hit when the best node's box has IoU >= 0.1 / 0.25 with the target's (Acc@0.1, "
      "Acc@0.25),\nper relation, with the parser's coverage. See docs/retrieval.md.");
  return [a] { return runEvalRetrieval(*a); };
}

EvalRegistrar retrievalKind{{"retrieval",
                             "Text retrieval: Acc@0.1 / Acc@0.25 on generated Sr3D-style queries",
                             30, [](CLI::App& app, const GlobalOptions&) {
                               return setupEvalRetrieval(app);
                             }}};

}  // namespace
}  // namespace og::cli
