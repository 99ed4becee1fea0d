#include "demo_steps.hpp"

#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "og/planning/path_file.hpp"
#include "og/session/scene_session.hpp"

namespace og::cli {

void demoQueriesAndPath(const OctreeGraph& graph, const std::filesystem::path& ogx,
                        const std::filesystem::path& data_dir, const Eigen::Vector3d& start) {
  // As `query` and `plan`: OG_LLM_* when set.
  SceneSession session(graph, {.data_dir = data_dir, .llm = resolveLlmConfig()});
  session.retriever();  // InputError when the graph cannot be queried
  std::cout << fmt::format("\n4. Text queries (octree-graph query {} \"…\"), text encoder {} ({}):\n",
                           ogx.string(), session.encoderName(), session.encoderReason());
  for (const char* text : {"the tv", "the lamp on the end table", "the bowl on the coffee table",
                           "the chair closest to the tv", "the picture above the couch",
                           "the second largest chair"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const AskResult asked = session.ask(text);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!asked.understood) {
      std::cout << fmt::format("   \"{}\"\n     {}\n", text, asked.reason);
      continue;
    }
    const Answer& a = asked.answer;
    if (a.empty()) {
      std::cout << fmt::format("   \"{}\"\n     no answer\n", text);
      continue;
    }
    const RankedNode& best = a.best();
    const GraphNode& node = graph.nodes[best.index];
    const Eigen::Vector3f c = node.centre;
    std::cout << fmt::format("   \"{}\"\n     → node {} ({}), score {:.3f}, at ({:.2f}, {:.2f}, {:.2f}) "
                             "[{:.2f} ms]\n",
                             text, node.id, node.label, best.score, c.x(), c.y(), c.z(), ms);
  }

  // 5. A path to a queried object.
  const char* goal_text = "the tv";
  const ResolvedGoal goal = session.resolveGoal({.text = goal_text});
  if (!goal.ok()) {
    std::cout << fmt::format("\n5. Path planning skipped: \"{}\": {}\n", goal_text, goal.message);
    return;
  }
  const PlannerConfig& config = session.options().planner;
  std::cout << fmt::format(
      "\n5. Path to \"{}\" (octree-graph plan {} --from {:.2f},{:.2f},{:.2f} --to-query \"{}\"),\n"
      "   ground robot of radius {} m on a {} m grid:\n",
      goal_text, ogx.string(), start.x(), start.y(), start.z(), goal_text, config.agent_radius,
      config.resolution);
  for (const SearchAlgorithm algo : {SearchAlgorithm::AStar, SearchAlgorithm::Jps}) {
    const PlanResult r = session.plan(start, goal, algo);
    if (!r.success) {
      std::cout << fmt::format("   {}: no path: {}\n", r.algorithm, r.reason);
      continue;
    }
    std::cout << fmt::format("   {}: {:.2f} m in {} waypoints, {} nodes expanded, {:.2f} ms\n",
                             r.algorithm, r.length, r.waypoints.size(), r.nodes_expanded,
                             1000 * r.seconds);
    if (algo == SearchAlgorithm::AStar) {
      const std::filesystem::path ply = ogx.parent_path() / "path_to_tv.ply";
      writePathPly(ply, r.waypoints);
      std::cout << "   path written to " << ply.string() << "\n";
    }
  }
}

}  // namespace og::cli
