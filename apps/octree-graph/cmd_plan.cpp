// octree-graph plan SCENE.ogx --from X,Y,Z (--to X,Y,Z | --to-node ID | --to-query TEXT): a path on
// the Octree-Graph (A* or Jump Point Search on its occupancy grid).
#include "command.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/io/image_io.hpp"
#include "og/planning/path_file.hpp"
#include "og/planning/plan_json.hpp"
#include "og/planning/planner.hpp"
#include "og/session/scene_session.hpp"

namespace og::cli {
namespace {

struct PlanArgs {
  std::string scene, from, to, to_query, ply, grid_png, llm_config;
  std::filesystem::path data = defaultDataDir();
  std::optional<std::uint32_t> to_node;
  PlannerConfig planner;
  bool json = false;
};

/// The goal of the options, resolved on the session; InputError when it names nothing.
ResolvedGoal resolveGoal(const PlanArgs& a, std::optional<Eigen::Vector3d> to, const SceneSession& session) {
  PlanGoal goal;
  goal.point = to;
  if (a.to_node) goal.node_id = *a.to_node;
  if (!a.to_query.empty()) {
    goal.text = a.to_query;
    session.retriever();  // InputError when the graph cannot be queried
    if (!a.json)
      std::cout << fmt::format("--to-query: text encoder {} ({})\n", session.encoderName(), session.encoderReason());
  }
  if (!goal.point && !goal.node_id && !goal.text)
    throw InputError("plan needs a goal: --to X,Y,Z, --to-node ID or --to-query TEXT");
  const ResolvedGoal r = session.resolveGoal(goal);
  if (r.failure == ResolvedGoal::Failure::UnknownNode)
    throw InputError(a.scene, fmt::format("{} (the graph has {} nodes)", r.message, session.graph().nodes.size()));
  if (!r.ok()) throw InputError("--to-query: " + r.message);
  if (!a.json && r.asked && r.asked->source == PlanSource::Llm) std::cout << "--to-query: planned by the LLM planner\n";
  return r;
}

int runPlan(const PlanArgs& a) {
  checkOptions(a.planner);
  const Eigen::Vector3d from = parsePoint(a.from, "--from");
  std::optional<Eigen::Vector3d> to;  // a malformed point fails before the graph is read
  if (!a.to.empty()) to = parsePoint(a.to, "--to");
  SessionOptions options;  // assigned, not designated: gcc 12 -O3 warns on the temporary's strings
  options.enable_query = !a.to_query.empty();
  options.data_dir = a.data;
  options.planner = a.planner;
  options.llm = resolveLlmConfig(a.llm_config);
  SceneSession session(OctreeGraph::load(a.scene), std::move(options));
  const ResolvedGoal goal = resolveGoal(a, to, session);
  GridPlanner& planner = session.planner();
  const PlanResult r = session.plan(from, goal);
  std::cout << (a.json ? session.planJson(r, goal).dump(2) + "\n"
                       : planText(r, planner, session.graph(), goal.node_index));
  if (!a.grid_png.empty())
    writePng(a.grid_png, planarGridImage(planner.grid(), r.success ? r.waypoints : std::vector<Eigen::Vector3d>{}));
  if (!a.ply.empty() && r.success) writePathPly(a.ply, r.waypoints);
  if (!a.ply.empty() && !r.success) std::cerr << "no path, so " << a.ply << " was not written\n";
  return r.success ? 0 : 3;
}

std::function<int()> setupPlan(CLI::App& app, GlobalOptions&) {
  auto a = std::make_shared<PlanArgs>();
  app.add_option("scene", a->scene, "Octree-Graph file (.ogx)")->required();
  app.add_option("--from", a->from, "Start X,Y,Z in metres (world frame)")->required();
  auto* to = app.add_option("--to", a->to, "Goal X,Y,Z in metres");
  auto* node = app.add_option("--to-node", a->to_node, "Goal: the free cell nearest to the node with this id");
  auto* query = app.add_option("--to-query", a->to_query,
                                "Goal: the free cell nearest to the best answer of a text query, "
                                "e.g. \"the chair closest to the door\"");
  to->excludes(node)->excludes(query);
  node->excludes(query);
  app.add_option("--data", a->data, "Shared data folder (the CLIP table for --to-query)");
  addLlmOption(app, a->llm_config);
  PlannerConfig& p = a->planner;
  addConfigOption(app, p, "JSON file with planner settings (og::PlannerConfig fields; the options below override it)");
  app.add_option("--agent", p.agent, "ground (floor plane) or drone (3D)")->check(CLI::IsMember({"ground", "drone"}));
  app.add_option("--algo", p.algorithm, "astar, jps (Jump Point Search) or multires (A* over quadtree / octree free blocks)")
      ->check(CLI::IsMember({"astar", "jps", "multires"}));
  app.add_option("--resolution", p.resolution, "Grid cell size in metres");
  app.add_option("--radius", p.agent_radius, "Agent radius in metres: obstacles are inflated by it");
  app.add_option("--snap", p.snap_limit, "Start/goal in an obstacle move to a free cell this near, metres");
  app.add_flag_callback("--no-shorten", [&p] { p.shorten = false; },
                        "Keep the grid path (no line-of-sight shortening)");
  app.add_flag("--json", a->json, "Print the result as JSON");
  app.add_option("--ply", a->ply, "Write the path as a PLY polyline (vertices + edges)");
  app.add_option("--grid-png", a->grid_png, "Write a top-down picture of the ground grid planned on "
                 "(free white, blocked grey, the path red; 4 px per cell)");
  app.footer(
      "The ground agent plans on the floor plane. On a graph that build made, floor and obstacles come from "
      "its floor layer (what the scan saw at floor level; unknown cells are walkable when enclosed by known "
      "ones); on other graphs, obstacles are nodes reaching into 0.05-1.9 m above the floor and the path must "
      "lie over a floor node. The drone plans in 3D on the nodes' octrees. Exit status: 0 path found, 3 no "
      "path (the reason is printed), 2 bad input. See docs/planning.md.");
  return [a] { return runPlan(*a); };
}

Registrar plan_command{{"plan", "Plan a collision-free path on an Octree-Graph (A* or Jump Point Search)",
                        64, setupPlan}};

}  // namespace
}  // namespace og::cli
