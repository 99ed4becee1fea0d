#include "og/planning/plan_json.hpp"

#include <fmt/format.h>

namespace og {
namespace {

nlohmann::json point(const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

}  // namespace

std::string planMessage(const PlanResult& r) {
  if (!r.success) return r.reason;
  std::string message = fmt::format("{:.2f} m, {} waypoints", r.length, r.waypoints.size());
  if (r.start_snapped) message += "; start snapped to free space";
  if (r.goal_snapped) message += "; goal snapped to free space";
  return message;
}

nlohmann::json planJson(const PlanResult& r, const GridPlanner& planner, const OctreeGraph& graph,
                        std::optional<std::uint32_t> goal_node_index) {
  nlohmann::json path = nlohmann::json::array();
  for (const Eigen::Vector3d& w : r.waypoints) path.push_back(point(w));
  const GraphNode* node =
      goal_node_index && *goal_node_index < graph.nodes.size() ? &graph.nodes[*goal_node_index] : nullptr;
  const OccupancyGrid& grid = planner.grid();
  return {{"found", r.success},
          {"message", planMessage(r)},
          {"reason", r.reason},
          {"algorithm", r.algorithm.empty() ? planner.config().algorithm : r.algorithm},
          {"agent", planner.config().agent},
          {"length_m", r.success ? r.length : 0.0},
          {"grid_cost_m", r.success ? r.grid_cost : 0.0},
          {"time_ms", r.seconds * 1000.0},
          {"nodes_expanded", r.nodes_expanded},
          {"start", point(r.start)},
          {"goal", point(r.goal)},
          {"start_snapped", r.start_snapped},
          {"goal_snapped", r.goal_snapped},
          {"path", std::move(path)},
          {"goal_node", node ? nlohmann::json(node->id) : nlohmann::json()},
          {"goal_label", node ? nlohmann::json(node->label) : nlohmann::json()},
          {"grid", {{"resolution", grid.resolution},
                    {"size", {grid.size.x(), grid.size.y(), grid.size.z()}},
                    {"free_cells", grid.freeCount()},
                    {"floor_z", grid.plane_z},
                    {"build_seconds", planner.buildSeconds()}}}};
}

std::string planText(const PlanResult& r, const GridPlanner& planner, const OctreeGraph& graph,
                     std::optional<std::uint32_t> goal_node_index) {
  const OccupancyGrid& grid = planner.grid();
  std::string out = fmt::format("grid: {} x {} x {} cells at {} m ({} free), built in {:.3f} s\n", grid.size.x(),
                                grid.size.y(), grid.size.z(), grid.resolution, grid.freeCount(), planner.buildSeconds());
  if (goal_node_index && *goal_node_index < graph.nodes.size())
    out += fmt::format("goal: next to node {} ({})\n", graph.nodes[*goal_node_index].id,
                       graph.nodes[*goal_node_index].label);
  if (!r.success) return out + "no path: " + r.reason + "\n";
  out += fmt::format("path: {:.3f} m, {} waypoints, {} expanded {} nodes in {:.6f} s{}{}\n", r.length,
                     r.waypoints.size(), r.algorithm == "jps" ? "JPS" : r.algorithm == "multires" ? "multi-resolution A*" : "A*", r.nodes_expanded, r.seconds,
                     r.start_snapped ? ", start snapped to free space" : "",
                     r.goal_snapped ? ", goal snapped to free space" : "");
  for (const auto& w : r.waypoints) out += fmt::format("  {:.3f} {:.3f} {:.3f}\n", w.x(), w.y(), w.z());
  return out;
}

}  // namespace og
