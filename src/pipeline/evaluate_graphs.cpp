#include "og/pipeline/evaluate_graphs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/eval/dataset_table.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/ply.hpp"
#include "og/pipeline/batch.hpp"
#include "og/query/graph_encoder.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

// ---------------------------------------------------------------------------------------------
// planning

/// A column group's name: "OG-A*", "PC-JPS", "OG-multires".
std::string shortName(const PlanningScore& s) {
  const std::string algo = s.algorithm == "astar" ? "A*" : s.algorithm == "jps" ? "JPS" : s.algorithm;
  return fmt::format("{}-{}", s.representation == "octree-graph" ? "OG" : "PC", algo);
}

/// Per-scene rows and success rates and times pooled over every scene's pairs.
struct PlanningPool {
  const PlanningProtocolConfig& cfg;
  DatasetTable table;
  std::vector<std::string> keys;  // representation/algorithm of each column group
  std::map<std::string, std::pair<std::vector<double>, double>> sums;  // key → (SR·plans, s·plans)
  std::map<std::string, double> plans;

  std::size_t firstColumn(const std::string& key) const {
    return static_cast<std::size_t>(std::find(keys.begin(), keys.end(), key) - keys.begin()) *
           (cfg.thresholds.size() + 1);
  }
  void add(const std::string& scene, const PlanningEvaluation& ev) {
    for (const PlanningScore& sc : ev.scores) {
      const std::string key = shortName(sc);
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
      keys.push_back(key);
      for (double t : cfg.thresholds) table.columns.push_back(fmt::format("{} SR@{:g}", key, t));
      table.columns.push_back(key + " ms");
      sums[key].first.assign(cfg.thresholds.size(), 0.0);
    }
    DatasetTable::Row row{scene, std::vector<double>(table.columns.size(), NAN)};
    for (const PlanningScore& sc : ev.scores) {
      const std::string key = shortName(sc);
      const std::size_t first = firstColumn(key);
      for (std::size_t t = 0; t < sc.success_rate.size(); ++t) {
        row.values[first + t] = sc.success_rate[t];
        sums[key].first[t] += sc.success_rate[t] * double(sc.plans);
      }
      row.values[first + cfg.thresholds.size()] = 1e3 * sc.mean_seconds;
      sums[key].second += sc.mean_seconds * double(sc.plans);
      plans[key] += double(sc.plans);
    }
    table.scenes.push_back(std::move(row));
  }
  void finish() {
    table.dataset = {"dataset", std::vector<double>(table.columns.size(), NAN)};
    for (const std::string& key : keys) {
      const double n = plans[key];
      if (n <= 0) continue;
      const std::size_t first = firstColumn(key);
      for (std::size_t t = 0; t < cfg.thresholds.size(); ++t) table.dataset.values[first + t] = sums[key].first[t] / n;
      table.dataset.values[first + cfg.thresholds.size()] = 1e3 * sums[key].second / n;
    }
    for (auto& r : table.scenes) r.values.resize(table.columns.size(), NAN);
  }
};

EvalOutcome planningDataset(const PlanningEvalRequest& r) {
  PlanningPool pool{r.config, {}, {}, {}, {}};
  pool.table.aggregation = "pooled over every scene's pairs";
  nlohmann::json scenes = nlohmann::json::array();
  for (const SceneOutput& s : sceneOutputs(r.scene)) {
    const fs::path gt_dir = sceneGroundTruth(s, r.gt).path;
    PointCloud cloud;
    if (!r.no_cloud)
      if (const fs::path c = scanNetSceneMesh(gt_dir); !c.empty()) cloud = readPly(c).cloud;
    const PlanningEvaluation ev = evaluatePlanning(OctreeGraph::load(s.output / "scene.ogx"),
                                                   loadGroundTruthSpace(gt_dir), cloud.positions, r.config);
    pool.add(s.name, ev);
    nlohmann::json j = ev.toJson();
    j["scene"] = s.name;
    scenes.push_back(std::move(j));
  }
  pool.finish();
  return {{{"kind", "planning"}, {"dataset", pool.table.json()}, {"scenes", scenes}, {"config", toJson(r.config)}},
          pool.table.text(),
          pool.table.csv()};
}

// ---------------------------------------------------------------------------------------------
// retrieval

std::vector<double> tallyRow(const RetrievalTally& t) {
  return {t.acc010(), t.acc025(), t.bound025(), t.anchoredBound025(), t.coverage(), double(t.queries)};
}

/// Queries generated per scene, accuracy pooled over all queries (as Sr3D reports it).
EvalOutcome retrievalDataset(const RetrievalEvalRequest& r) {
  DatasetTable table;
  table.columns = {"Acc@0.1", "Acc@0.25", "bound@.25", "anchored@.25", "coverage", "queries"};
  table.aggregation = "pooled over every scene's queries";
  RetrievalTally total;
  nlohmann::json scenes = nlohmann::json::array();
  GraphEncoderCache encoders(r.encoder, r.data_dir);  // one CLIP model load for the dataset
  for (const SceneOutput& s : sceneOutputs(r.graph)) {
    const GroundTruthLocation where = sceneGroundTruth(s, r.gt);
    const GroundTruthScene scene = loadBenchmarkScene(where.path, where.scene, r.classes);
    const std::vector<BenchmarkQuery> queries = generateQueries(scene, r.generator);
    const OctreeGraph graph = loadOgx(s.output / "scene.ogx");
    const GraphEncoder& encoder = encoders.forGraph(graph);
    const RetrievalEvaluation ev = evaluateRetrieval(Retriever(graph, *encoder.encoder, r.retrieval), scene, queries);
    total += ev.overall;
    table.scenes.push_back({s.name, tallyRow(ev.overall)});
    nlohmann::json j = toJson(ev, queries);
    j.erase("queries");
    j["scene"] = s.name;
    j["encoder"] = encoder.encoder->name();
    scenes.push_back(std::move(j));
  }
  table.dataset = {"dataset", tallyRow(total)};
  return {{{"kind", "retrieval"}, {"dataset", table.json()}, {"scenes", scenes},
           {"generator", toJson(r.generator)}, {"retrieval", toJson(r.retrieval)}},
          table.text(),
          table.csv()};
}

std::string queryList(const RetrievalEvaluation& ev, const std::vector<BenchmarkQuery>& queries) {
  std::string out = "\n";
  for (const QueryEvaluation& q : ev.results)
    out += fmt::format("{:<5} IoU {:.2f}  target {:>4}  answer {:>4}  \"{}\"{}\n", q.iou >= 0.25f ? "hit" : "miss", q.iou,
                       queries[q.query].target_id, q.answer_id ? std::to_string(*q.answer_id) : "-",
                       queries[q.query].utterance, q.failure.empty() ? "" : "  (" + q.failure + ")");
  return out;
}

}  // namespace

EvalOutcome evaluatePlanningOnGraphs(const PlanningEvalRequest& r) {
  try {
    r.config.validate();
  } catch (const ConfigError& e) {
    throw InputError(e.what());
  }
  if (isSceneOutputsFolder(r.scene)) return planningDataset(r);
  if (r.gt.empty()) throw InputError("eval planning needs --gt (the scan's ground truth)");
  const OctreeGraph graph = OctreeGraph::load(r.scene);
  const GroundTruthSpace gt = loadGroundTruthSpace(r.gt);
  fs::path cloud_file;
  if (!r.no_cloud) cloud_file = r.cloud.empty() ? scanNetSceneMesh(r.gt) : fs::path(r.cloud);
  PointCloud cloud;
  if (!cloud_file.empty()) cloud = readPly(cloud_file).cloud;

  const PlanningEvaluation ev = evaluatePlanning(graph, gt, cloud.positions, r.config);
  const std::uintmax_t ogx_bytes = fs::file_size(r.scene);
  EvalOutcome out{ev.toJson(), ev.text(), {}};
  out.text += fmt::format("  .ogx file      {:>12} B (whole graph: octrees, features, captions, edges)\n", ogx_bytes);
  if (cloud_file.empty()) out.text += "  no scene cloud: the point-cloud baseline was not run\n";
  out.json["scene"] = r.scene;
  out.json["gt"] = r.gt;
  out.json["ogx_bytes"] = ogx_bytes;
  out.json["cloud"] = cloud_file.string();
  const PlanningScore* g = ev.score("octree-graph", "astar");
  const PlanningScore* c = ev.score("point-cloud", "astar");
  if (g && c && ev.representations.size() == 2 && g->mean_seconds > 0) {
    const double time_ratio = c->mean_seconds / g->mean_seconds;
    const double storage_ratio = double(ev.representations[1].storage_bytes) /
                                 double(std::max<std::size_t>(ev.representations[0].storage_bytes, 1));
    out.text += fmt::format(
        "  point cloud / octree-graph: A* time x{:.1f} (paper 2.154 / 0.032 s = x67.3), storage x{:.1f} "
        "(paper 71 MB / 268 KB = x265)\n",
        time_ratio, storage_ratio);
    out.json["ratios"] = {{"astar_time", time_ratio}, {"storage", storage_ratio}};
    if (const PlanningScore* m = ev.score("octree-graph", "multires"); m && m->mean_seconds > 0) {
      out.text += fmt::format("  point-cloud A* / octree-graph multi-resolution A*: time x{:.1f}\n",
                              c->mean_seconds / m->mean_seconds);
      out.json["ratios"]["multires_time"] = c->mean_seconds / m->mean_seconds;
    }
  }
  return out;
}

EvalOutcome evaluateRetrievalOnGraphs(const RetrievalEvalRequest& r) {
  if (r.graph.empty() == !r.gt_graph) throw InputError("give a graph file or --gt-graph (not both)");
  if (!r.gt_graph && isSceneOutputsFolder(r.graph)) return retrievalDataset(r);
  if (r.gt.empty()) throw InputError("eval retrieval needs --gt (the scan's ground truth)");
  const GroundTruthScene scene = loadBenchmarkScene(r.gt, r.scene, r.classes);
  const std::vector<BenchmarkQuery> queries = generateQueries(scene, r.generator);

  OctreeGraph graph;
  GraphEncoder encoder;
  if (r.gt_graph) {
    encoder.encoder = makeTextEncoder(r.encoder, r.data_dir);
    encoder.reason = "builds the ground-truth graph's features";
    graph = groundTruthGraph(scene, *encoder.encoder);
    if (!r.save_graph.empty()) saveOgx(graph, r.save_graph);
  } else {
    graph = loadOgx(r.graph);
    encoder = textEncoderForGraph(graph, r.encoder, r.data_dir);
  }
  const RetrievalEvaluation ev = evaluateRetrieval(Retriever(graph, *encoder.encoder, r.retrieval), scene, queries);

  EvalOutcome out{toJson(ev, queries), {}, {}};
  const std::string unobserved =
      scene.unobserved ? fmt::format("; {} more that the scan holds no point of, left out", scene.unobserved) : "";
  out.text = fmt::format("scene {} ({} objects{}) vs {} ({} nodes); encoder {} ({})\n{} queries generated (seed {})\n\n",
                         scene.name, scene.objects.size(), unobserved, r.gt_graph ? "its ground-truth graph" : r.graph,
                         graph.nodes.size(), encoder.encoder->name(), encoder.reason, queries.size(),
                         r.generator.seed) +
             formatRetrievalTable(ev) +
             fmt::format(
                 "\nbound: the accuracy of always answering with the node that overlaps the target most "
                 "(what the graph allows);\nanchored: the same, also missing where the engine cannot locate an "
                 "anchor (none of the candidates for its noun lies on it).\nparsed as generated: {}/{}. Paper "
                 "(Sr3D+, 526 queries, 8 ScanNet scenes): Acc@0.1 0.26, Acc@0.25 0.23.\n",
                 ev.overall.plan_matches, ev.overall.queries);
  if (r.list) out.text += queryList(ev, queries);
  out.json["kind"] = "retrieval";
  out.json["scene"] = scene.name;
  out.json["unobserved_objects"] = scene.unobserved;
  out.json["graph"] = r.gt_graph ? "ground truth" : r.graph;
  out.json["encoder"] = encoder.encoder->name();
  out.json["generator"] = toJson(r.generator);
  out.json["retrieval"] = toJson(r.retrieval);
  return out;
}

}  // namespace og
