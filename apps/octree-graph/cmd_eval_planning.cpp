// octree-graph eval planning SCENE.ogx --gt SCAN_DIR: the path-planning success-rate protocol
// (docs/algorithm.md §7) on the Octree-Graph and on the dense point-cloud grid of the same scan.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "command.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/eval/dataset_table.hpp"
#include "og/io/atomic_output.hpp"
#include "og/pipeline/batch.hpp"
#include "og/io/ply.hpp"
#include "og/planning/protocol.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

struct EvalPlanningArgs {
  std::string scene, gt, cloud, config_file, json, csv, agent;
  std::optional<int> pairs;
  std::optional<std::uint64_t> seed;
  std::optional<double> resolution, radius, dense_voxel;
  bool no_cloud = false;
};

/// The scan's scene cloud: <scene>_vh_clean_2.ply in the folder (first by name), if any.
fs::path findSceneCloud(const fs::path& dir) {
  std::vector<fs::path> found;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && name.size() > 15 && name.ends_with("_vh_clean_2.ply")) found.push_back(e.path());
    }
  std::sort(found.begin(), found.end());
  return found.empty() ? fs::path{} : found.front();
}

const PlanningScore* findScore(const PlanningEvaluation& ev, const std::string& rep, const std::string& algo) {
  for (const auto& s : ev.scores)
    if (s.representation == rep && s.algorithm == algo) return &s;
  return nullptr;
}

PlanningProtocolConfig protocolConfig(const EvalPlanningArgs& a) {
  PlanningProtocolConfig cfg = a.config_file.empty()
                                   ? PlanningProtocolConfig{}
                                   : loadConfig<PlanningProtocolConfig>(loadJsonFile(a.config_file), a.config_file);
  if (a.pairs) cfg.pairs = *a.pairs;
  if (a.seed) cfg.seed = *a.seed;
  if (a.resolution) cfg.planner.resolution = *a.resolution;
  if (a.radius) cfg.planner.agent_radius = *a.radius;
  if (a.dense_voxel) cfg.dense_voxel = *a.dense_voxel;
  if (!a.agent.empty()) cfg.planner.agent = a.agent;
  try {
    cfg.validate();
  } catch (const ConfigError& e) {
    throw InputError(e.what());
  }
  return cfg;
}

std::string shortName(const PlanningScore& s) {
  return fmt::format("{}-{}", s.representation == "octree-graph" ? "OG" : "PC",
                     s.algorithm == "astar" ? "A*" : "JPS");
}

/// Every scene of a folder of build outputs: success rates and times pooled over all pairs,
/// and per-scene rows.
int runPlanningDataset(const EvalPlanningArgs& a) {
  const PlanningProtocolConfig cfg = protocolConfig(a);
  DatasetTable table;
  table.aggregation = "pooled over every scene's pairs";
  std::vector<std::string> keys;  // representation/algorithm of each column group
  std::map<std::string, std::pair<std::vector<double>, double>> sums;  // key → (SR·plans, s·plans)
  std::map<std::string, double> plans;
  nlohmann::json scenes = nlohmann::json::array();
  for (const SceneOutput& s : sceneOutputs(a.scene)) {
    const fs::path gt_dir = sceneGroundTruth(s, a.gt).path;
    const OctreeGraph graph = OctreeGraph::load(s.output / "scene.ogx");
    const GroundTruthSpace gt = loadGroundTruthSpace(gt_dir);
    PointCloud cloud;
    if (!a.no_cloud)
      if (const fs::path c = findSceneCloud(gt_dir); !c.empty()) cloud = readPly(c).cloud;
    const PlanningEvaluation ev = evaluatePlanning(graph, gt, cloud.positions, cfg);
    DatasetTable::Row row{s.name, {}};
    for (const PlanningScore& sc : ev.scores) {
      const std::string key = shortName(sc);
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
        keys.push_back(key);
        for (double t : cfg.thresholds) table.columns.push_back(fmt::format("{} SR@{:g}", key, t));
        table.columns.push_back(key + " ms");
        sums[key].first.assign(cfg.thresholds.size(), 0.0);
      }
    }
    row.values.assign(table.columns.size(), NAN);
    for (const PlanningScore& sc : ev.scores) {
      const std::string key = shortName(sc);
      const std::size_t first =
          static_cast<std::size_t>(std::find(keys.begin(), keys.end(), key) - keys.begin()) * (cfg.thresholds.size() + 1);
      for (std::size_t t = 0; t < sc.success_rate.size(); ++t) {
        row.values[first + t] = sc.success_rate[t];
        sums[key].first[t] += sc.success_rate[t] * double(sc.plans);
      }
      row.values[first + cfg.thresholds.size()] = 1e3 * sc.mean_seconds;
      sums[key].second += sc.mean_seconds * double(sc.plans);
      plans[key] += double(sc.plans);
    }
    table.scenes.push_back(std::move(row));
    nlohmann::json j = ev.toJson();
    j["scene"] = s.name;
    scenes.push_back(std::move(j));
  }
  table.dataset = {"dataset", std::vector<double>(table.columns.size(), NAN)};
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const double n = plans[keys[k]];
    if (n <= 0) continue;
    const std::size_t first = k * (cfg.thresholds.size() + 1);
    for (std::size_t t = 0; t < cfg.thresholds.size(); ++t) table.dataset.values[first + t] = sums[keys[k]].first[t] / n;
    table.dataset.values[first + cfg.thresholds.size()] = 1e3 * sums[keys[k]].second / n;
  }
  for (auto& r : table.scenes) r.values.resize(table.columns.size(), NAN);
  std::cout << table.text();
  if (!a.json.empty()) {
    const nlohmann::json j{{"kind", "planning"}, {"dataset", table.json()}, {"scenes", scenes},
                           {"config", toJson(cfg)}};
    writeFileAtomic(a.json, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
  if (!a.csv.empty()) writeFileAtomic(a.csv, [&](std::ostream& out) { out << table.csv(); });
  return 0;
}

int runEvalPlanning(const EvalPlanningArgs& a) {
  if (isSceneOutputsFolder(a.scene)) return runPlanningDataset(a);
  if (a.gt.empty()) throw InputError("eval planning needs --gt (the scan's ground truth)");
  const PlanningProtocolConfig cfg = protocolConfig(a);
  const OctreeGraph graph = OctreeGraph::load(a.scene);
  const GroundTruthSpace gt = loadGroundTruthSpace(a.gt);
  fs::path cloud_file;
  if (!a.no_cloud) cloud_file = a.cloud.empty() ? findSceneCloud(a.gt) : fs::path(a.cloud);
  PointCloud cloud;
  if (!cloud_file.empty()) cloud = readPly(cloud_file).cloud;

  const PlanningEvaluation ev = evaluatePlanning(graph, gt, cloud.positions, cfg);
  const std::uintmax_t ogx_bytes = fs::file_size(a.scene);
  std::cout << ev.text();
  std::cout << fmt::format("  .ogx file      {:>12} B (whole graph: octrees, features, captions, edges)\n", ogx_bytes);
  if (cloud_file.empty()) std::cout << "  no scene cloud: the point-cloud baseline was not run\n";

  nlohmann::json j = ev.toJson();
  j["scene"] = a.scene;
  j["gt"] = a.gt;
  j["ogx_bytes"] = ogx_bytes;
  j["cloud"] = cloud_file.string();
  const PlanningScore* g = findScore(ev, "octree-graph", "astar");
  const PlanningScore* c = findScore(ev, "point-cloud", "astar");
  if (g && c && ev.representations.size() == 2 && g->mean_seconds > 0) {
    const double time_ratio = c->mean_seconds / g->mean_seconds;
    const double storage_ratio =
        double(ev.representations[1].storage_bytes) / double(std::max<std::size_t>(ev.representations[0].storage_bytes, 1));
    std::cout << fmt::format(
        "  point cloud / octree-graph: A* time x{:.1f} (paper 2.154 / 0.032 s = x67.3), storage x{:.1f} "
        "(paper 71 MB / 268 KB = x265)\n",
        time_ratio, storage_ratio);
    j["ratios"] = {{"astar_time", time_ratio}, {"storage", storage_ratio}};
  }
  if (!a.json.empty())
    writeFileAtomic(a.json, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  return 0;
}

std::function<int()> setupEvalPlanning(CLI::App& app) {
  auto a = std::make_shared<EvalPlanningArgs>();
  app.add_option("scene", a->scene,
                 "Octree-Graph file (.ogx) of the scan, or a folder of build outputs (`batch --out`): "
                 "every scene's scene.ogx, pooled")
      ->required();
  app.add_option("--gt", a->gt,
                 "Scan folder with gt/free_space.json (from `octree-graph synth` or `render-cloud`); with "
                 "a folder of build outputs: a folder of scans, a batch manifest or nothing (each "
                 "scene's own scan)");
  app.add_option("--pairs", a->pairs, "Random start/goal pairs (default 100)");
  app.add_option("--seed", a->seed, "Seed of the pairs (default 1)");
  app.add_option("--cloud", a->cloud, "Scene point cloud (PLY) for the dense baseline (default: the scan's *_vh_clean_2.ply)");
  app.add_flag("--no-cloud", a->no_cloud, "Score the Octree-Graph only");
  app.add_option("--resolution", a->resolution, "Octree-Graph grid cell size in metres (default 0.05)");
  app.add_option("--dense-voxel", a->dense_voxel, "Point-cloud grid cell size in metres (default 0.02)");
  app.add_option("--radius", a->radius, "Agent radius in metres (default 0.25)");
  app.add_option("--agent", a->agent,
                 "ground (pairs on the free floor, default) or drone (pairs in the free volume, 3D paths)")
      ->check(CLI::IsMember({"ground", "drone"}));
  app.add_option("--config", a->config_file, "JSON file with og::PlanningProtocolConfig fields (pairs, seed, planner, ...)");
  app.add_option("--json", a->json, "Write the results as JSON to this file");
  app.add_option("--csv", a->csv, "With a folder of build outputs: the per-scene rows and the dataset row as CSV");
  app.footer(
      "Pairs are drawn in ground-truth free floor (a drone: free volume, gt/free_volume.json) with the agent's "
      "clearance; a plan succeeds at s when the path ends within s = 1.0 / 0.5 / 0.25 m of the goal and crosses "
      "no ground-truth obstacle cell. Reports SR per threshold, mean time per plan and nodes expanded for A* and JPS, and storage. See docs/planning.md.");
  return [a] { return runEvalPlanning(*a); };
}

EvalRegistrar planningKind{{"planning",
                            "Path planning: success rate at 1.0 / 0.5 / 0.25 m, time and storage (HOV-SG protocol)",
                            40, [](CLI::App& app, const GlobalOptions&) { return setupEvalPlanning(app); }}};

}  // namespace
}  // namespace og::cli
