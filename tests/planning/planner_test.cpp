#include <gtest/gtest.h>

#include <cmath>

#include "og/planning/planner.hpp"
#include "planning_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

using plantest::gridFromRows;

using plantest::unitConfig;

using testing::contains;

TEST(PlannerConfig, ValidatesAndRoundTrips) {
  PlannerConfig c;
  EXPECT_NO_THROW(c.validate());
  c.agent = "boat";
  EXPECT_THROW(c.validate(), ConfigError);
  c = PlannerConfig{};
  c.max_height = 0.01;
  EXPECT_THROW(c.validate(), ConfigError);
  const auto j = toJson(PlannerConfig{});
  EXPECT_EQ(j["agent_radius"], 0.25);
  EXPECT_TRUE(j["floor_z"].is_null());
  const auto back = loadConfig<PlannerConfig>(nlohmann::json{{"algorithm", "jps"}, {"floor_z", 0.3}}, "cfg");
  EXPECT_EQ(back.searchAlgorithm(), SearchAlgorithm::Jps);
  EXPECT_DOUBLE_EQ(*back.floor_z, 0.3);
  EXPECT_THROW(loadConfig<PlannerConfig>(nlohmann::json{{"radius", 1}}, "cfg"), InputError);
}

TEST(GridPlanner, PlansBetweenWorldPointsAndShortens) {
  std::vector<std::string> rows(11, std::string(11, '.'));
  for (int y = 0; y < 11; ++y)
    if (y != 8) rows[y][5] = '#';
  for (const char* algo : {"astar", "jps"}) {
    PlannerConfig cfg = unitConfig(algo);
    cfg.shorten = false;
    GridPlanner raw(gridFromRows(rows), cfg);
    const PlanResult r = raw.plan({0.5, 0.5, 3.0}, {10.5, 0.5, 0});
    ASSERT_TRUE(r.success) << r.reason;
    EXPECT_EQ(r.algorithm, algo);
    EXPECT_NEAR(r.grid_cost, 8 * std::sqrt(2.0) + 10, 1e-9);
    EXPECT_NEAR(r.length, r.grid_cost, 1e-9);  // endpoints are cell centres
    EXPECT_DOUBLE_EQ(r.waypoints.front().z(), 0.0);  // planar: on the floor plane
    EXPECT_TRUE(pathFree(raw.grid(), r.waypoints));
    EXPECT_GT(r.nodes_expanded, 0u);
    EXPECT_GE(r.seconds, 0.0);

    cfg.shorten = true;
    GridPlanner shortened(gridFromRows(rows), cfg);
    const PlanResult s = shortened.plan({0.5, 0.5, 0}, {10.5, 0.5, 0});
    ASSERT_TRUE(s.success);
    EXPECT_TRUE(pathFree(shortened.grid(), s.waypoints));
    // No shorter than straight to the gap's corner (5, 8), across it, and straight out.
    EXPECT_LT(s.length, r.length - 0.5);
    EXPECT_GT(s.length, 2 * std::hypot(4.5, 7.5) + 1.0);
    EXPECT_LE(s.waypoints.size(), 5u);
  }
}

TEST(GridPlanner, OffCentreEndpointsStayFree) {
  GridPlanner p(gridFromRows({"....", "..#.", "...."}), unitConfig());
  const PlanResult r = p.plan({0.1, 0.9, 0}, {3.9, 1.2, 0});
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_TRUE(r.waypoints.front().isApprox(Eigen::Vector3d(0.1, 0.9, 0)));
  EXPECT_TRUE(r.waypoints.back().isApprox(Eigen::Vector3d(3.9, 1.2, 0)));
  EXPECT_FALSE(r.start_snapped);
  EXPECT_TRUE(pathFree(p.grid(), r.waypoints));
}

TEST(GridPlanner, SnapsOutOfObstaclesWithinTheLimit) {
  const std::vector<std::string> rows = {".......", ".###...", ".###...", ".###...", "......."};
  GridPlanner p(gridFromRows(rows), unitConfig());
  // (2.5, 2.5) is the centre of the 3 x 3 block: the nearest free cell centres are 2 m away, beyond
  // the limit of 1.5 m; a point near the block's edge snaps to the cell beside it.
  const PlanResult fail = p.plan({2.5, 2.5, 0}, {6.5, 4.5, 0});
  EXPECT_FALSE(fail.success);
  EXPECT_TRUE(contains(fail.reason, "start")) << fail.reason;
  EXPECT_TRUE(contains(fail.reason, "snap_limit = 1.5 m")) << fail.reason;
  EXPECT_EQ(fail.nodes_expanded, 0u);

  const PlanResult ok = p.plan({3.4, 2.5, 0}, {6.5, 4.5, 0});
  ASSERT_TRUE(ok.success) << ok.reason;
  EXPECT_TRUE(ok.start_snapped);
  EXPECT_FALSE(ok.goal_snapped);
  EXPECT_TRUE(ok.waypoints.front().isApprox(Eigen::Vector3d(4.5, 2.5, 0)));
  EXPECT_TRUE(pathFree(p.grid(), ok.waypoints));

  const PlanResult goal_in = p.plan({6.5, 4.5, 0}, {1.5, 1.6, 0});
  ASSERT_TRUE(goal_in.success) << goal_in.reason;
  EXPECT_TRUE(goal_in.goal_snapped);
  EXPECT_LE((goal_in.waypoints.back() - Eigen::Vector3d(1.5, 1.6, 0)).norm(), 1.5);

  const PlanResult outside = p.plan({50, 50, 0}, {0.5, 0.5, 0});
  EXPECT_FALSE(outside.success);
  EXPECT_TRUE(contains(outside.reason, "outside the map")) << outside.reason;
}

TEST(GridPlanner, UnreachableGoalsFailFastWithTheReason) {
  const std::vector<std::string> rows = {"...#...", "...#...", "...#..."};
  for (const char* algo : {"astar", "jps"}) {
    GridPlanner p(gridFromRows(rows), unitConfig(algo));
    const PlanResult r = p.plan({0.5, 0.5, 0}, {6.5, 2.5, 0});
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(contains(r.reason, "not reachable")) << r.reason;
    EXPECT_EQ(r.nodes_expanded, 0u);  // the component check answers before any search
    EXPECT_TRUE(r.waypoints.empty());
    EXPECT_FALSE(p.plan({0.5, 0.5, 0}, {NAN, 0, 0}).success);
  }
}

TEST(GridPlanner, InflationClosesGapsNarrowerThanTheAgent) {
  // A 1 m wide door (10 cells of 0.1 m) in a wall: agents up to radius 0.5 pass, wider ones not.
  OccupancyGrid g = OccupancyGrid::make(Eigen::Vector3d::Zero(), 0.1, {60, 40, 1}, true);
  for (int y = 0; y < 40; ++y)
    if (y < 15 || y >= 25) g.blocked[g.index({30, y, 0})] = 1;
  for (double radius : {0.2, 0.45, 0.55}) {
    PlannerConfig cfg;
    cfg.resolution = 0.1;
    cfg.agent_radius = radius;
    cfg.snap_limit = 0;
    GridPlanner p(inflate(g, radius), cfg);
    const PlanResult r = p.plan({0.55, 2.05, 0}, {5.55, 2.05, 0});
    EXPECT_EQ(r.success, radius < 0.5) << radius << ": " << r.reason;
    if (!r.success) continue;
    EXPECT_TRUE(pathFree(p.grid(), r.waypoints));
    // Clearance: every waypoint segment keeps `radius` from the wall cells' centres.
    for (const auto& w : r.waypoints)
      for (int y = 0; y < 40; ++y)
        if (g.blocked[g.index({30, y, 0})]) {
          EXPECT_GT((w - g.centre({30, y, 0})).norm(), radius - 0.1);
        }
  }
}

TEST(GridPlanner, RandomPlansAreFreeSegmentBySegment) {
  plantest::TestRng rng{5};
  for (int t = 0; t < 60; ++t) {
    const bool planar = t % 3 != 0;
    const Eigen::Vector3i size(8 + rng.below(20), 8 + rng.below(20), planar ? 1 : 4 + rng.below(6));
    OccupancyGrid g = OccupancyGrid::make({-1.0, 2.0, 0.5}, 0.2, size, planar, 0.5);
    for (auto& b : g.blocked) b = rng.uniform() < 0.25;
    PlannerConfig cfg;
    cfg.agent = planar ? "ground" : "drone";
    cfg.resolution = 0.2;
    cfg.snap_limit = 0.6;
    cfg.algorithm = t % 2 ? "jps" : "astar";
    GridPlanner p(g, cfg);
    const auto point = [&] {
      return Eigen::Vector3d(-1.0 + 0.2 * size.x() * rng.uniform(), 2.0 + 0.2 * size.y() * rng.uniform(),
                             0.5 + 0.2 * size.z() * rng.uniform());
    };
    const PlanResult r = p.plan(point(), point());
    if (!r.success) continue;
    ASSERT_TRUE(pathFree(p.grid(), r.waypoints)) << "trial " << t;
    EXPECT_LE(r.length, r.grid_cost + 2 * 0.2 * std::sqrt(3.0) + 1e-9);
  }
}

}  // namespace
}  // namespace og
