#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "og/planning/occupancy_grid.hpp"
#include "planning_fixtures.hpp"

namespace og {
namespace {

using plantest::gridFromRows;

std::size_t blockedCount(const OccupancyGrid& g) { return g.cellCount() - g.freeCount(); }

TEST(OccupancyGrid, CellsAndCentres) {
  OccupancyGrid g = OccupancyGrid::make({1.0, 2.0, 0.5}, 0.25, {4, 3, 2}, false);
  EXPECT_EQ(g.cellCount(), 24u);
  EXPECT_EQ(g.index({3, 2, 1}), 23u);
  EXPECT_EQ(g.cell(23), Eigen::Vector3i(3, 2, 1));
  EXPECT_EQ(g.cellOf({1.0, 2.0, 0.5}), Eigen::Vector3i(0, 0, 0));
  EXPECT_EQ(g.cellOf({1.99, 2.74, 0.99}), Eigen::Vector3i(3, 2, 1));
  EXPECT_EQ(g.cellOf({0.99, 2.0, 0.5}), Eigen::Vector3i(-1, 0, 0));
  EXPECT_TRUE(g.centre({1, 1, 1}).isApprox(Eigen::Vector3d(1.375, 2.375, 0.875)));
  EXPECT_FALSE(g.free({4, 0, 0}));
  const OccupancyGrid p = OccupancyGrid::make({0, 0, 0}, 0.5, {2, 2, 7}, true, 1.25);
  EXPECT_EQ(p.size.z(), 1);
  EXPECT_EQ(p.cellOf({0.6, 0.1, 99.0}), Eigen::Vector3i(1, 0, 0));
  EXPECT_DOUBLE_EQ(p.centre({1, 0, 0}).z(), 1.25);
}

TEST(OccupancyGrid, InflationIsAEuclideanDisc) {
  OccupancyGrid g = gridFromRows(std::vector<std::string>(9, std::string(9, '.')));
  g.blocked[g.index({4, 4, 0})] = 1;
  // Radius 2 cells: offsets with dx² + dy² <= 4 → 13 cells; radius 1.5: <= 2.25 → 9 cells.
  const OccupancyGrid r2 = inflate(g, 2.0);
  EXPECT_EQ(blockedCount(r2), 13u);
  EXPECT_TRUE(r2.blocked[r2.index({4, 2, 0})]);
  EXPECT_FALSE(r2.blocked[r2.index({3, 2, 0})]);
  EXPECT_EQ(blockedCount(inflate(g, 1.5)), 9u);
  EXPECT_EQ(blockedCount(inflate(g, 0.0)), 1u);
  // Scales with the resolution: 0.1 m cells, radius 0.2 m = 2 cells.
  g.resolution = 0.1;
  EXPECT_EQ(blockedCount(inflate(g, 0.2)), 13u);

  OccupancyGrid v = OccupancyGrid::make(Eigen::Vector3d::Zero(), 1.0, {5, 5, 5}, false);
  v.blocked[v.index({2, 2, 2})] = 1;
  EXPECT_EQ(blockedCount(inflate(v, 1.0)), 7u);
  EXPECT_EQ(blockedCount(inflate(v, std::sqrt(2.0))), 19u);
  EXPECT_EQ(blockedCount(inflate(v, std::sqrt(3.0))), 27u);

  const std::vector<float> clear = clearanceMap(g);
  EXPECT_FLOAT_EQ(clear[g.index({4, 4, 0})], 0.0f);
  EXPECT_FLOAT_EQ(clear[g.index({7, 8, 0})], static_cast<float>(0.1 * 5.0));
}

TEST(OccupancyGrid, MoveRuleAndComponents) {
  const OccupancyGrid g = gridFromRows({".#.", "#..", "..."});
  EXPECT_FALSE(moveAllowed(g, {0, 0, 0}, {1, 1, 0}));
  EXPECT_TRUE(moveAllowed(g, {1, 1, 0}, {1, 1, 0}));
  EXPECT_FALSE(moveAllowed(g, {2, 1, 0}, {1, 0, 0}));  // off the grid
  const GridComponents c = freeComponents(g);
  EXPECT_EQ(c.count, 2);  // the corner cell (0,0) is cut off
  EXPECT_EQ(c.label[g.index({0, 1, 0})], -1);
  EXPECT_NE(c.label[g.index({0, 0, 0})], c.label[g.index({2, 2, 0})]);
  EXPECT_EQ(c.label[g.index({2, 0, 0})], c.label[g.index({0, 2, 0})]);

  OccupancyGrid v = OccupancyGrid::make(Eigen::Vector3d::Zero(), 1.0, {2, 2, 2}, false);
  for (auto& b : v.blocked) b = 1;
  v.blocked[v.index({0, 0, 0})] = 0;
  v.blocked[v.index({1, 1, 1})] = 0;
  EXPECT_FALSE(moveAllowed(v, {0, 0, 0}, {1, 1, 1}));
  EXPECT_EQ(freeComponents(v).count, 2);
}

TEST(OccupancyGrid, SegmentsCheckEveryCellTheyCross) {
  const OccupancyGrid g = gridFromRows({"....", ".#..", "....", "...."});
  EXPECT_TRUE(segmentFree(g, {0.5, 0.5, 0}, {3.5, 0.5, 0}));
  EXPECT_FALSE(segmentFree(g, {0.5, 1.5, 0}, {3.5, 1.5, 0}));
  EXPECT_FALSE(segmentFree(g, {0.5, 0.5, 0}, {2.5, 2.5, 0}));  // through the blocked cell
  // Exactly through the corner (1, 1) of the blocked cell: counts as touching it.
  EXPECT_FALSE(segmentFree(g, {0.5, 1.5, 0}, {1.5, 0.5, 0}));
  EXPECT_TRUE(segmentFree(g, {0.5, 1.4, 0}, {1.4, 0.5, 0}));
  EXPECT_FALSE(segmentFree(g, {0.5, 2.5, 0}, {2.5, 0.5, 0}));  // through its centre
  EXPECT_TRUE(segmentFree(g, {0.5, 2.5, 0}, {3.5, 2.0, 0}));
  // Corner-only contact: the diagonal (0,0)->(1,1) centre to centre touches (1,0) and (0,1).
  const OccupancyGrid c = gridFromRows({".#", ".."});
  EXPECT_FALSE(segmentFree(c, {0.5, 0.5, 0}, {1.5, 1.5, 0}));
  EXPECT_TRUE(segmentFree(c, {0.5, 0.5, 0}, {0.5, 1.5, 0}));
  EXPECT_FALSE(segmentFree(c, {0.5, 0.5, 0}, {2.5, 0.5, 0}));  // leaves the grid
  EXPECT_TRUE(pathFree(c, {{0.5, 0.5, 0}, {0.5, 1.5, 0}, {1.5, 1.5, 0}}));
  EXPECT_FALSE(pathFree(c, {{1.5, 0.5, 0}}));

  OccupancyGrid v = OccupancyGrid::make(Eigen::Vector3d::Zero(), 1.0, {3, 3, 3}, false);
  v.blocked[v.index({1, 1, 1})] = 1;
  EXPECT_FALSE(segmentFree(v, {0.5, 0.5, 0.5}, {2.5, 2.5, 2.5}));
  EXPECT_TRUE(segmentFree(v, {0.5, 0.5, 0.5}, {2.5, 0.5, 0.5}));
  EXPECT_TRUE(segmentFree(v, {0.5, 0.5, 2.5}, {2.5, 2.5, 2.5}));
  // Exactly through the edge at x = 1, y = 1 (z = 1.5) shared with the blocked cell.
  EXPECT_FALSE(segmentFree(v, {0.5, 0.5, 1.5}, {1.5, 1.5, 1.5}));
  EXPECT_TRUE(segmentFree(v, {0.5, 0.5, 0.5}, {1.5, 1.5, 0.5}));
}


// The failure message of `eval planning` names where a path first enters an obstacle: the same
// walk as segmentFree, so a point exists exactly when pathFree says no.
TEST(OccupancyGrid, FirstBlockedPointIsWhereTheWalkEntersAnObstacle) {
  const OccupancyGrid g = gridFromRows({"....", ".#..", "....", "...."});
  EXPECT_FALSE(firstBlockedPoint(g, {{0.5, 0.5, 0}, {3.5, 0.5, 0}}));
  const auto at = firstBlockedPoint(g, {{0.5, 0.5, 0}, {0.5, 1.5, 0}, {3.5, 1.5, 0}});
  ASSERT_TRUE(at);
  EXPECT_NEAR(at->x(), 1.0, 1e-9);  // the blocked cell (1, 1) begins at x = 1
  EXPECT_NEAR(at->y(), 1.5, 1e-9);
  const auto corner = firstBlockedPoint(g, {{0.5, 1.5, 0}, {1.5, 0.5, 0}});  // touches its corner only
  ASSERT_TRUE(corner);
  EXPECT_NEAR(corner->x(), 1.0, 1e-9);
  EXPECT_NEAR(corner->y(), 1.0, 1e-9);
  EXPECT_EQ(*firstBlockedPoint(g, {{1.5, 1.5, 0}, {3.5, 3.5, 0}}), Eigen::Vector3d(1.5, 1.5, 0));  // starts inside
  EXPECT_EQ(*firstBlockedPoint(g, {{1.2, 1.7, 0}}), Eigen::Vector3d(1.2, 1.7, 0));
  const auto out = firstBlockedPoint(g, {{2.5, 2.5, 0}, {5.5, 2.5, 0}});  // leaves the grid at x = 4
  ASSERT_TRUE(out);
  EXPECT_NEAR(out->x(), 4.0, 1e-9);

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 4.5);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Eigen::Vector3d> path(1 + trial % 3);
    for (auto& p : path) p = {u(rng), u(rng), 0};
    const auto blocked = firstBlockedPoint(g, path);
    ASSERT_EQ(!blocked, pathFree(g, path)) << trial;
    if (!blocked) continue;
    // The point lies on the path, in or on the border of a cell that is not free.
    const Eigen::Vector3i c = g.cellOf(*blocked);
    bool near_obstacle = false;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        near_obstacle |= !g.free(c + Eigen::Vector3i(dx, dy, 0)) &&
                         (g.free(c) ? std::abs((*blocked - g.centre(c + Eigen::Vector3i(dx, dy, 0))).head<2>().lpNorm<Eigen::Infinity>() - 0.5) < 1e-6
                                    : true);
    EXPECT_TRUE(near_obstacle) << trial << ": " << blocked->transpose();
  }
}

}  // namespace
}  // namespace og
