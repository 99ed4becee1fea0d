// planJson: the one plan schema of `plan --json` and POST /api/plan.
#include "og/planning/plan_json.hpp"

#include <gtest/gtest.h>

#include "planning_fixtures.hpp"

namespace og {
namespace {

using plantest::gridFromRows;

PlannerConfig unitGrid() {
  PlannerConfig c = plantest::unitConfig();
  c.shorten = false;  // every cell centre a waypoint
  return c;
}

OctreeGraph oneNode() {
  OctreeGraph g;
  GraphNode n;
  n.id = 7;
  n.label = "chair";
  g.nodes.push_back(n);
  return g;
}

TEST(PlanJson, AFoundPathWithItsGoalNode) {
  GridPlanner planner(gridFromRows({"....", "....", "#..."}), unitGrid());
  const PlanResult r = planner.plan({0.5, 0.5, 0}, {3.5, 0.5, 0});
  ASSERT_TRUE(r.success);
  const nlohmann::json j = planJson(r, planner, oneNode(), 0u);
  EXPECT_EQ(j["found"], true);
  EXPECT_EQ(j["reason"], "");
  EXPECT_EQ(j["message"], "3.00 m, 4 waypoints");  // not shortened: every cell centre
  EXPECT_EQ(j["algorithm"], "astar");
  EXPECT_EQ(j["agent"], "ground");
  EXPECT_DOUBLE_EQ(j["length_m"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(j["grid_cost_m"].get<double>(), 3.0);
  EXPECT_EQ(j["path"], nlohmann::json::parse("[[0.5, 0.5, 0], [1.5, 0.5, 0], [2.5, 0.5, 0], [3.5, 0.5, 0]]"));
  EXPECT_EQ(j["start"], nlohmann::json::parse("[0.5, 0.5, 0.0]"));
  EXPECT_EQ(j["goal_node"], 7);
  EXPECT_EQ(j["goal_label"], "chair");
  EXPECT_EQ(j["grid"]["size"], nlohmann::json::parse("[4, 3, 1]"));
  EXPECT_EQ(j["grid"]["free_cells"], 11);
  EXPECT_EQ(j.size(), 17u);
}

TEST(PlanJson, AFailureSaysWhyAndHasNoLength) {
  GridPlanner planner(gridFromRows({"..#..", "..#.."}), unitGrid());
  PlanResult r = planner.plan({0.5, 0.5, 0}, {4.5, 0.5, 0});
  ASSERT_FALSE(r.success);
  r.length = 5;  // whatever the result holds, nothing was found
  const nlohmann::json j = planJson(r, planner, oneNode(), std::nullopt);
  EXPECT_EQ(j["found"], false);
  EXPECT_EQ(j["message"], r.reason);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_EQ(j["length_m"], 0.0);
  EXPECT_EQ(j["path"], nlohmann::json::array());
  EXPECT_EQ(j["goal_node"], nullptr);
  EXPECT_EQ(j["goal_label"], nullptr);
  r.success = true;
  r.reason.clear();
  r.start_snapped = r.goal_snapped = true;
  EXPECT_EQ(planMessage(r), "5.00 m, 0 waypoints; start snapped to free space; goal snapped to free space");
}

}  // namespace
}  // namespace og
