#include <gtest/gtest.h>

#include <cmath>

#include "og/planning/grid_search.hpp"
#include "planning_fixtures.hpp"

namespace og {
namespace {

using plantest::dijkstraCost;
using plantest::expectValidPath;
using plantest::gridFromRows;

const double kS2 = std::sqrt(2.0), kS3 = std::sqrt(3.0);

std::optional<GridPath> run(SearchAlgorithm a, const OccupancyGrid& g, Eigen::Vector3i s, Eigen::Vector3i t) {
  SearchWorkspace w;
  return searchGrid(a, g, s, t, w);
}

TEST(Octile, ExactOnEmptyGrids) {
  EXPECT_DOUBLE_EQ(octileDistance({0, 0, 0}, {9, 5, 0}), 4 + 5 * kS2);
  EXPECT_DOUBLE_EQ(octileDistance({0, 0, 0}, {3, 5, 7}), 3 * kS3 + 2 * kS2 + 2);
  EXPECT_DOUBLE_EQ(octileDistance({2, 2, 2}, {2, 2, 2}), 0);
}

TEST(Search, EmptyGridGivesTheOctileCost) {
  const OccupancyGrid g = gridFromRows(std::vector<std::string>(10, std::string(12, '.')));
  for (auto a : {SearchAlgorithm::AStar, SearchAlgorithm::Jps}) {
    const auto p = run(a, g, {0, 0, 0}, {11, 5, 0});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->cost, 6 + 5 * kS2, 1e-12);
    expectValidPath(g, *p, {0, 0, 0}, {11, 5, 0});
  }
  // JPS expands far fewer nodes than A* in open space.
  EXPECT_LT(run(SearchAlgorithm::Jps, g, {0, 0, 0}, {11, 5, 0})->expanded,
            run(SearchAlgorithm::AStar, g, {0, 0, 0}, {11, 5, 0})->expanded);
}

TEST(Search, NoCornerCutting) {
  // The diagonal (0,0)->(1,1) would cut the blocked corner (1,0).
  const OccupancyGrid g = gridFromRows({".#.", "...", "..."});
  for (auto a : {SearchAlgorithm::AStar, SearchAlgorithm::Jps}) {
    const auto p = run(a, g, {0, 0, 0}, {1, 1, 0});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->cost, 2.0, 1e-12);
    expectValidPath(g, *p, {0, 0, 0}, {1, 1, 0});
  }
  // Two diagonal blocks: no squeezing between them.
  const OccupancyGrid x = gridFromRows({".#", "#."});
  EXPECT_FALSE(run(SearchAlgorithm::AStar, x, {0, 0, 0}, {1, 1, 0}));
  EXPECT_FALSE(run(SearchAlgorithm::Jps, x, {0, 0, 0}, {1, 1, 0}));
}

TEST(Search, NarrowPassageThroughAWall) {
  // Wall at x = 5 with a one-cell gap at y = 8: (0,0) -> (4,8) -> (6,8) -> (10,0).
  std::vector<std::string> rows(11, std::string(11, '.'));
  for (int y = 0; y < 11; ++y)
    if (y != 8) rows[y][5] = '#';
  const OccupancyGrid g = gridFromRows(rows);
  for (auto a : {SearchAlgorithm::AStar, SearchAlgorithm::Jps}) {
    const auto p = run(a, g, {0, 0, 0}, {10, 0, 0});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->cost, 8 * kS2 + 10, 1e-9);
    expectValidPath(g, *p, {0, 0, 0}, {10, 0, 0});
    bool through = false;
    for (const auto& c : p->cells) through = through || c == Eigen::Vector3i(5, 8, 0);
    EXPECT_TRUE(through);
  }
}

TEST(Search, BlockedEndpointsAndWalledOffGoals) {
  const OccupancyGrid g = gridFromRows({"..#..", "..#..", "..#.."});
  for (auto a : {SearchAlgorithm::AStar, SearchAlgorithm::Jps}) {
    EXPECT_FALSE(run(a, g, {0, 0, 0}, {4, 2, 0}));  // unreachable
    EXPECT_FALSE(run(a, g, {2, 0, 0}, {0, 0, 0}));  // start blocked
    EXPECT_FALSE(run(a, g, {0, 0, 0}, {9, 0, 0}));  // goal outside
    const auto same = run(a, g, {1, 1, 0}, {1, 1, 0});
    ASSERT_TRUE(same);
    EXPECT_EQ(same->cells.size(), 1u);
    EXPECT_EQ(same->cost, 0.0);
  }
}

TEST(Search, ThreeDimensionalDiagonals) {
  OccupancyGrid g = OccupancyGrid::make(Eigen::Vector3d::Zero(), 1.0, {6, 6, 6}, false);
  for (auto a : {SearchAlgorithm::AStar, SearchAlgorithm::Jps}) {
    const auto p = run(a, g, {0, 0, 0}, {5, 3, 1});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->cost, kS3 + 2 * kS2 + 2, 1e-12);
    expectValidPath(g, *p, {0, 0, 0}, {5, 3, 1});
  }
  // A slab at z = 2 with one hole at (4, 4): from below to above must pass through it.
  for (int y = 0; y < 6; ++y)
    for (int x = 0; x < 6; ++x)
      if (x != 4 || y != 4) g.blocked[g.index({x, y, 2})] = 1;
  const double expect = dijkstraCost(g, {0, 0, 0}, {0, 0, 5});
  EXPECT_GT(expect, 5.0);
  for (auto a : {SearchAlgorithm::AStar, SearchAlgorithm::Jps}) {
    const auto p = run(a, g, {0, 0, 0}, {0, 0, 5});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->cost, expect, 1e-9);
    expectValidPath(g, *p, {0, 0, 0}, {0, 0, 5});
  }
}

// A* is optimal (against Dijkstra) and JPS returns paths of the same cost, on random grids.
void randomTrials(bool planar, int trials, std::uint64_t seed) {
  plantest::TestRng rng{seed};
  SearchWorkspace wa, wj;
  int solved = 0, unsolved = 0;
  for (int t = 0; t < trials; ++t) {
    const int nx = 3 + rng.below(planar ? 28 : 9), ny = 3 + rng.below(planar ? 28 : 9);
    const int nz = planar ? 1 : 2 + rng.below(8);
    OccupancyGrid g = OccupancyGrid::make(Eigen::Vector3d::Zero(), 1.0, {nx, ny, nz}, planar);
    const double density = (planar ? 0.45 : 0.8) * rng.uniform();
    // Mix scattered cells and wall segments.
    for (auto& b : g.blocked) b = rng.uniform() < density * 0.6;
    const int walls = rng.below(4);
    for (int w = 0; w < walls; ++w) {
      const int axis = rng.below(planar ? 2 : 3);
      Eigen::Vector3i c(rng.below(nx), rng.below(ny), rng.below(nz));
      const int len = 2 + rng.below(10);
      for (int k = 0; k < len; ++k, ++c[axis])
        if (g.inside(c)) g.blocked[g.index(c)] = 1;
    }
    const auto pick = [&] { return Eigen::Vector3i(rng.below(nx), rng.below(ny), rng.below(nz)); };
    Eigen::Vector3i s = pick(), e = pick();
    g.blocked[g.index(s)] = 0;
    g.blocked[g.index(e)] = 0;
    const double truth = dijkstraCost(g, s, e);
    const auto a = searchAStar(g, s, e, wa);
    const auto j = searchJps(g, s, e, wj);
    ASSERT_EQ(a.has_value(), truth >= 0) << "trial " << t;
    ASSERT_EQ(j.has_value(), truth >= 0) << "trial " << t;
    if (!a) {
      ++unsolved;
      continue;
    }
    ++solved;
    ASSERT_NEAR(a->cost, truth, 1e-9) << "trial " << t;
    ASSERT_NEAR(j->cost, truth, 1e-9) << "trial " << t << " size " << nx << "x" << ny << "x" << nz;
    expectValidPath(g, *a, s, e);
    expectValidPath(g, *j, s, e);
  }
  EXPECT_GT(solved, trials / 2);
  EXPECT_GT(unsolved, 0);
}

/// JPS with workspace `w` finds a path of A*'s cost (a fresh workspace); returns that cost.
double jpsCostAsAStar(const OccupancyGrid& g, const Eigen::Vector3i& s, const Eigen::Vector3i& e,
                      SearchWorkspace& w, double tolerance) {
  SearchWorkspace fresh;
  const auto j = searchJps(g, s, e, w);
  const auto a = searchAStar(g, s, e, fresh);
  EXPECT_TRUE(j && a) << e.transpose();
  if (!j || !a) return -1.0;
  EXPECT_NEAR(j->cost, a->cost, tolerance) << e.transpose();
  expectValidPath(g, *j, s, e);
  return j->cost;
}

// 3D JPS keeps its straight-scan tables in the workspace: a grid changed in place (same size,
// same storage) must not be searched with the old grid's tables, and goals on a scanned ray
// are found whatever the table says beyond them.
TEST(Search, JpsTablesFollowTheGrid) {
  OccupancyGrid g = OccupancyGrid::make(Eigen::Vector3d::Zero(), 1.0, {12, 12, 6}, false);
  SearchWorkspace w;
  const Eigen::Vector3i s(0, 5, 2), e(11, 5, 2);
  const auto open = searchJps(g, s, e, w);
  ASSERT_TRUE(open);
  EXPECT_NEAR(open->cost, 11.0, 1e-9);
  for (int y = 0; y < 12; ++y)  // a wall at x = 6 with one hole at (6, 1, 4)
    for (int z = 0; z < 6; ++z) g.blocked[g.index({6, y, z})] = !(y == 1 && z == 4);
  EXPECT_GT(jpsCostAsAStar(g, s, e, w, 1e-9), 11.5);
  for (const Eigen::Vector3i& goal : {Eigen::Vector3i(3, 5, 2), Eigen::Vector3i(0, 5, 5), Eigen::Vector3i(5, 11, 2)})
    jpsCostAsAStar(g, s, goal, w, 1e-9);
}

// A planner passes its grid's fingerprint, computed once: the tables of the grid it names are
// used, and another grid's key builds that grid's.
TEST(Search, JpsTablesFollowTheCallersKey) {
  const OccupancyGrid open = OccupancyGrid::make(Eigen::Vector3d::Zero(), 1.0, {12, 12, 6}, false);
  OccupancyGrid walled = open;
  for (int y = 0; y < 12; ++y)
    for (int z = 0; z < 6; ++z) walled.blocked[walled.index({6, y, z})] = !(y == 1 && z == 4);
  const std::uint64_t open_key = gridFingerprint(open), walled_key = gridFingerprint(walled);
  EXPECT_NE(open_key, 0u);
  EXPECT_NE(open_key, walled_key);
  EXPECT_EQ(open_key, gridFingerprint(OccupancyGrid(open)));
  SearchWorkspace w, reference;
  const Eigen::Vector3i s(0, 5, 2), e(11, 5, 2);
  for (int round = 0; round < 2; ++round) {
    const auto a = searchJps(open, s, e, w, open_key);
    ASSERT_TRUE(a);
    EXPECT_NEAR(a->cost, 11.0, 1e-9);
    const auto b = searchJps(walled, s, e, w, walled_key);
    const auto astar = searchAStar(walled, s, e, reference);
    ASSERT_TRUE(b && astar);
    EXPECT_NEAR(b->cost, astar->cost, 1e-9);
    EXPECT_GT(b->cost, 11.5);
  }
}

// Straight-scan table entries hold runs up to 32 767 cells and chain beyond: a 40 000-cell
// line, with an obstacle 35 000 cells on whose forced neighbours end a scan.
TEST(Search, JpsTablesChainLongRuns) {
  OccupancyGrid g = OccupancyGrid::make(Eigen::Vector3d::Zero(), 1.0, {40000, 3, 3}, false);
  SearchWorkspace w;
  const Eigen::Vector3i s(0, 1, 1), e(39999, 1, 1);
  const auto straight = searchJps(g, s, e, w);
  ASSERT_TRUE(straight);
  EXPECT_NEAR(straight->cost, 39999.0, 1e-6);
  g.blocked[g.index({35000, 1, 1})] = 1;
  jpsCostAsAStar(g, s, e, w, 1e-6);
}

TEST(Search, RandomPlanarGridsJpsCostEqualsAStar) { randomTrials(true, 1500, 7); }
TEST(Search, RandomVolumetricGridsJpsCostEqualsAStar) { randomTrials(false, 600, 11); }

}  // namespace
}  // namespace og
