#pragma once
// A plan as JSON and as text: the one schema `octree-graph plan --json` prints and `POST /api/plan` returns
// (docs/planning.md#json).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>

#include "og/graph/octree_graph.hpp"
#include "og/planning/planner.hpp"

namespace og {

/// {"found", "message", "reason", "algorithm", "agent", "length_m", "grid_cost_m", "time_ms",
/// "nodes_expanded", "start", "goal", "start_snapped", "goal_snapped", "path", "goal_node",
/// "goal_label", "grid"}. `goal_node` / `goal_label` are the goal node's id and label when the
/// path ends next to a node (`goal_node_index`), else null. `message` is a line for people: the
/// length and waypoints (and any snapping) or the reason. Lengths are 0 when nothing was found.
nlohmann::json planJson(const PlanResult& result, const GridPlanner& planner,
                        const OctreeGraph& graph, std::optional<std::uint32_t> goal_node_index);

/// What `octree-graph plan` prints: the grid, the goal node, the path's length, search and
/// waypoints (or the reason there is none).
std::string planText(const PlanResult& result, const GridPlanner& planner, const OctreeGraph& graph,
                     std::optional<std::uint32_t> goal_node_index);

/// The message planJson gives `result`.
std::string planMessage(const PlanResult& result);

}  // namespace og
