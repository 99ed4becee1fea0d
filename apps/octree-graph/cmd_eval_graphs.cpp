// octree-graph eval retrieval: Sr3D-style queries generated from ground truth, Acc@0.1 / 0.25.
// octree-graph eval planning SCENE.ogx --gt SCAN_DIR: the path-planning success-rate protocol
// (docs/algorithm.md §7) on the Octree-Graph and on the dense point-cloud grid of the same scan.
#include "command.hpp"
#include "og/pipeline/evaluate_graphs.hpp"

namespace og::cli {
namespace {

struct EvalRetrievalArgs {
  RetrievalEvalRequest request;
  ReportFiles report;
};

std::function<int()> setupEvalRetrieval(CLI::App& app, GlobalOptions&) {
  auto a = std::make_shared<EvalRetrievalArgs>();
  RetrievalEvalRequest& r = a->request;
  app.add_option("graph", r.graph,
                 "The .ogx Octree-Graph of the scene, or a folder of build outputs (`batch --out`): "
                 "every scene's scene.ogx against its scan's ground truth, pooled");
  app.add_option("--gt", r.gt,
                 "Ground truth: a scan folder with gt/objects.json (octree-graph synth / render-cloud), an "
                 "objects.json, or a folder of ScanNet <scene>_*_label_all.npy arrays; with a folder of build "
                 "outputs: a folder of scans, a batch manifest, or nothing (each scene's own scan)");
  app.add_option("--scene", r.scene, "Scene of a ScanNet array folder with several");
  app.add_option("--classes", r.classes,
                 "Class table (id, name TSV) of ScanNet arrays (default "
                 "../scannet-meta/nyu40_classes.tsv beside the folder)");
  addConfigOption(app, r.generator, "JSON file with query generator settings", "--generator");
  app.add_option("--queries", r.generator.max_queries, "At most this many queries (relations take turns; 0 = all)");
  app.add_option("--per-relation", r.generator.max_per_relation, "At most this many per relation (0 = all)");
  app.add_option("--seed", r.generator.seed, "Seed of the query selection and templates");
  app.add_flag("--gt-graph", r.gt_graph,
               "Evaluate on a graph of the ground-truth boxes with label features (upper bound)");
  app.add_option("--save-graph", r.save_graph, "With --gt-graph: also write that graph (.ogx)");
  addTextEncoderOptions(app, r.encoder, r.data_dir, "Text encoder: auto, clip, hash");
  addConfigOption(app, r.retrieval, "JSON file with retrieval settings");
  app.add_flag("--list", r.list, "Print every query with its outcome");
  addReportOptions(app, a->report);
  app.footer(
      "Generates Sr3D-style queries from the ground truth (a target with same-class distractors,\n"
      "a unique anchor, a template utterance), parses and executes each on the graph, and counts\n"
      "a hit when the best node's box has IoU >= 0.1 / 0.25 with the target's (Acc@0.1, "
      "Acc@0.25),\nper relation, with the parser's coverage. See docs/retrieval.md.");
  return [a] {
    checkOptions(a->request.generator);
    return reportOutcome(evaluateRetrievalOnGraphs(a->request), a->report);
  };
}

Registrar retrievalKind{{"retrieval", "Text retrieval: Acc@0.1 / Acc@0.25 on generated Sr3D-style queries", 30,
                          setupEvalRetrieval},
                         evalRegistry()};

struct EvalPlanningArgs {
  PlanningEvalRequest request;
  ReportFiles report;
};

std::function<int()> setupEvalPlanning(CLI::App& app, GlobalOptions&) {
  auto a = std::make_shared<EvalPlanningArgs>();
  PlanningProtocolConfig& cfg = a->request.config;
  app.add_option("scene", a->request.scene,
                 "Octree-Graph file (.ogx) of the scan, or a folder of build outputs (`batch --out`): "
                 "every scene's scene.ogx, pooled")->required();
  app.add_option("--gt", a->request.gt,
                 "Scan folder with gt/free_space.json (from `octree-graph synth` or `render-cloud`); with a folder "
                 "of build outputs: a folder of scans, a batch manifest or nothing (each scene's own scan)");
  addConfigOption(app, cfg, "JSON file with og::PlanningProtocolConfig fields (pairs, seed, planner, ...)");
  app.add_option("--pairs", cfg.pairs, "Random start/goal pairs");
  app.add_option("--seed", cfg.seed, "Seed of the pairs");
  app.add_option("--cloud", a->request.cloud,
                 "Scene point cloud (PLY) for the dense baseline (default: the scan's *_vh_clean_2.ply)");
  app.add_flag("--no-cloud", a->request.no_cloud, "Score the Octree-Graph only");
  app.add_option("--resolution", cfg.planner.resolution, "Octree-Graph grid cell size in metres");
  app.add_option("--dense-voxel", cfg.dense_voxel, "Point-cloud grid cell size in metres");
  app.add_option("--radius", cfg.planner.agent_radius, "Agent radius in metres");
  app.add_option("--agent", cfg.planner.agent,
                 "ground (pairs on the free floor) or drone (pairs in the free volume, 3D paths)")
      ->check(CLI::IsMember({"ground", "drone"}));
  addReportOptions(app, a->report);
  app.footer(
      "Pairs are drawn in ground-truth free floor (a drone: free volume, gt/free_volume.json) with the agent's "
      "clearance; a plan succeeds at s when the path ends within s = 1.0 / 0.5 / 0.25 m of the goal and crosses "
      "no ground-truth obstacle cell. Reports SR per threshold, mean time per plan and nodes expanded for A* and "
      "JPS, and storage. See docs/planning.md.");
  return [a] { return reportOutcome(evaluatePlanningOnGraphs(a->request), a->report); };
}

Registrar planningKind{{"planning",
                         "Path planning: success rate at 1.0 / 0.5 / 0.25 m, time and storage (HOV-SG protocol)",
                         40, setupEvalPlanning},
                        evalRegistry()};

}  // namespace
}  // namespace og::cli
