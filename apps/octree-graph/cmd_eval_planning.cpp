// octree-graph eval planning SCENE.ogx --gt SCAN_DIR: the path-planning success-rate protocol
// (docs/algorithm.md §7) on the Octree-Graph and on the dense point-cloud grid of the same scan.
#include <optional>

#include "command.hpp"
#include "og/pipeline/evaluate_graphs.hpp"

namespace og::cli {
namespace {

struct EvalPlanningArgs {
  PlanningEvalRequest request;
  std::string config_file, json, csv, agent;
  std::optional<int> pairs;
  std::optional<std::uint64_t> seed;
  std::optional<double> resolution, radius, dense_voxel;
};

int runEvalPlanning(const EvalPlanningArgs& a) {
  PlanningEvalRequest r = a.request;
  PlanningProtocolConfig& cfg = r.config = configFromFile<PlanningProtocolConfig>(a.config_file);
  if (a.pairs) cfg.pairs = *a.pairs;
  if (a.seed) cfg.seed = *a.seed;
  if (a.resolution) cfg.planner.resolution = *a.resolution;
  if (a.radius) cfg.planner.agent_radius = *a.radius;
  if (a.dense_voxel) cfg.dense_voxel = *a.dense_voxel;
  if (!a.agent.empty()) cfg.planner.agent = a.agent;
  return reportOutcome(evaluatePlanningOnGraphs(r), a.json, a.csv);
}

std::function<int()> setupEvalPlanning(CLI::App& app) {
  auto a = std::make_shared<EvalPlanningArgs>();
  app.add_option("scene", a->request.scene,
                 "Octree-Graph file (.ogx) of the scan, or a folder of build outputs (`batch --out`): "
                 "every scene's scene.ogx, pooled")
      ->required();
  app.add_option("--gt", a->request.gt,
                 "Scan folder with gt/free_space.json (from `octree-graph synth` or `render-cloud`); with "
                 "a folder of build outputs: a folder of scans, a batch manifest or nothing (each "
                 "scene's own scan)");
  app.add_option("--pairs", a->pairs, "Random start/goal pairs (default 100)");
  app.add_option("--seed", a->seed, "Seed of the pairs (default 1)");
  app.add_option("--cloud", a->request.cloud,
                 "Scene point cloud (PLY) for the dense baseline (default: the scan's *_vh_clean_2.ply)");
  app.add_flag("--no-cloud", a->request.no_cloud, "Score the Octree-Graph only");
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
