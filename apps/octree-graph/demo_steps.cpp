#include "demo_steps.hpp"

#include <fmt/format.h>

#include <chrono>
#include <iostream>

#include "og/perception/default_text_encoder.hpp"
#include "og/planning/path_file.hpp"
#include "og/planning/planner.hpp"
#include "og/query/ask.hpp"
#include "og/query/graph_encoder.hpp"
#include "og/query/query_plan.hpp"
#include "og/query/retrieval.hpp"

namespace og::cli {

void demoQueriesAndPath(const OctreeGraph& graph, const std::filesystem::path& ogx,
                        const std::filesystem::path& data_dir, const Eigen::Vector3d& start) {
  const GraphEncoder encoder = textEncoderForGraph(graph, TextEncoderKind::Auto, data_dir);
  const Retriever retriever(graph, *encoder.encoder);
  const LlmPlanner llm(resolveLlmConfig(), retriever.vocabulary());  // as `query`: OG_LLM_* when set
  std::cout << fmt::format("\n4. Text queries (octree-graph query {} \"…\"), text encoder {} ({}):\n",
                           ogx.string(), encoder.encoder->name(), encoder.reason);
  for (const char* text : {"the tv", "the lamp on the end table", "the bowl on the coffee table",
                           "the chair closest to the tv", "the picture above the couch",
                           "the second largest chair"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const AskResult asked = ask(retriever, text, &llm);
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
  const AskResult goal = ask(retriever, goal_text, &llm);
  if (!goal.understood || goal.answer.empty()) {
    std::cout << fmt::format("\n5. Path planning skipped: \"{}\" has no answer\n", goal_text);
    return;
  }
  const std::uint32_t node = goal.answer.best().index;
  const PlannerConfig config;
  GridPlanner planner = GridPlanner::fromGraph(graph, config);
  std::cout << fmt::format(
      "\n5. Path to \"{}\" (octree-graph plan {} --from {:.2f},{:.2f},{:.2f} --to-query \"{}\"),\n"
      "   ground robot of radius {} m on a {} m grid:\n",
      goal_text, ogx.string(), start.x(), start.y(), start.z(), goal_text, config.agent_radius,
      config.resolution);
  for (const SearchAlgorithm algo : {SearchAlgorithm::AStar, SearchAlgorithm::Jps}) {
    const PlanResult r = planToNode(planner, graph, start, node, algo);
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
