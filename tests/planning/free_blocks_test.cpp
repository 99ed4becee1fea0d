// The multi-resolution search: free blocks (quadtree / octree) and A* over them.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "og/core/config.hpp"
#include "og/planning/free_blocks.hpp"
#include "og/planning/planner.hpp"
#include "planning_fixtures.hpp"

namespace og {
namespace {

using plantest::gridFromRows;

std::vector<Eigen::Vector3d> waypointCentres(const OccupancyGrid& g, const GridPath& p) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& c : p.cells) out.push_back(g.centre(c));
  return out;
}

// Every free cell lies in exactly one block; blocks are aligned, all free and inside the grid;
// links join face-adjacent cells and come in pairs.
void expectValidBlocks(const OccupancyGrid& g, const FreeBlocks& b) {
  std::size_t cells = 0;
  for (std::uint32_t k = 0; k < b.size(); ++k) {
    const int s = b.side[k];
    ASSERT_GT(s, 0);
    EXPECT_EQ(s & (s - 1), 0) << "side " << s;
    const Eigen::Vector3i lo = b.lo[k];
    EXPECT_EQ(lo.x() % s, 0);
    EXPECT_EQ(lo.y() % s, 0);
    if (!g.planar) {
      EXPECT_EQ(lo.z() % s, 0);
    }
    const int sz = g.planar ? 1 : s;
    for (int z = 0; z < sz; ++z)
      for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x) {
          const Eigen::Vector3i c = lo + Eigen::Vector3i(x, y, z);
          ASSERT_TRUE(g.free(c));
          ASSERT_EQ(b.blockAt(c), k);
          ++cells;
        }
  }
  EXPECT_EQ(cells, g.freeCount());
  std::set<std::pair<std::uint32_t, std::uint32_t>> links;
  for (std::uint32_t k = 0; k < b.size(); ++k)
    for (std::uint32_t l = b.first[k]; l < b.first[k + 1]; ++l) {
      const FreeBlocks::Link& link = b.links[l];
      EXPECT_EQ(b.blockAt(link.exit), k);
      EXPECT_EQ(b.blockAt(link.entry), link.to);
      EXPECT_EQ((link.exit - link.entry).cwiseAbs().sum(), 1);
      links.insert({k, link.to});
    }
  for (const auto& [from, to] : links) EXPECT_TRUE(links.count({to, from})) << from << " -> " << to;
}

TEST(FreeBlocks, OpenFloorIsOneBlockAndAnObstacleSplitsOnlyItsQuarter) {
  const OccupancyGrid open = gridFromRows(std::vector<std::string>(8, std::string(8, '.')));
  const FreeBlocks one = buildFreeBlocks(open);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one.side[0], 8);
  EXPECT_TRUE(one.links.empty());
  EXPECT_EQ(one.middle(0), Eigen::Vector3i(4, 4, 0));

  std::vector<std::string> rows(8, std::string(8, '.'));
  rows[1][1] = '#';
  const OccupancyGrid g = gridFromRows(rows);
  const FreeBlocks b = buildFreeBlocks(g);
  // Three 4x4 quarters, three 2x2 blocks and three single cells.
  EXPECT_EQ(b.size(), 9u);
  std::multiset<int> sides(b.side.begin(), b.side.end());
  EXPECT_EQ(sides.count(4), 3u);
  EXPECT_EQ(sides.count(2), 3u);
  EXPECT_EQ(sides.count(1), 3u);
  expectValidBlocks(g, b);

  // A grid that is not a power of two: the parts reaching outside split until they fit.
  const OccupancyGrid odd = gridFromRows(std::vector<std::string>(5, std::string(6, '.')));
  const FreeBlocks ob = buildFreeBlocks(odd);
  expectValidBlocks(odd, ob);
  EXPECT_EQ(ob.blockAt({-1, 0, 0}), FreeBlocks::kNone);
  EXPECT_EQ(ob.blockAt({6, 0, 0}), FreeBlocks::kNone);
}

TEST(FreeBlocks, SearchRoundAWallThroughItsGap) {
  // A wall at x = 8 with a gap at y = 13: the path must pass the gap.
  std::vector<std::string> rows(16, std::string(16, '.'));
  for (int y = 0; y < 16; ++y)
    if (y != 13) rows[static_cast<std::size_t>(y)][8] = '#';
  const OccupancyGrid g = gridFromRows(rows);
  const FreeBlocks b = buildFreeBlocks(g);
  expectValidBlocks(g, b);
  FreeBlockWorkspace w;
  const auto p = searchFreeBlocks(b, {1, 1, 0}, {14, 1, 0}, w);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->cells.front(), Eigen::Vector3i(1, 1, 0));
  EXPECT_EQ(p->cells.back(), Eigen::Vector3i(14, 1, 0));
  EXPECT_TRUE(pathFree(g, waypointCentres(g, *p)));
  bool through_gap = false;
  for (const auto& c : p->cells) through_gap = through_gap || c == Eigen::Vector3i(8, 13, 0);
  EXPECT_TRUE(through_gap);
  EXPECT_LT(p->expanded, b.size());
  // Same block: the straight segment.
  const auto inside = searchFreeBlocks(b, {0, 0, 0}, {3, 3, 0}, w);
  ASSERT_TRUE(inside);
  EXPECT_EQ(inside->cells.size(), 2u);
  EXPECT_NEAR(inside->cost, 3 * std::sqrt(2.0), 1e-12);
  // Blocked or unreachable ends.
  EXPECT_FALSE(searchFreeBlocks(b, {8, 0, 0}, {14, 1, 0}, w));
  std::vector<std::string> closed = rows;
  closed[13][8] = '#';
  const OccupancyGrid walled = gridFromRows(closed);
  FreeBlockWorkspace w2;
  EXPECT_FALSE(searchFreeBlocks(buildFreeBlocks(walled), {1, 1, 0}, {14, 1, 0}, w2));
}

// On random planar and 3D grids: a path exactly when A* finds one, every waypoint segment free,
// and after line-of-sight shortening the length stays near A*'s (shortened too).
void blockTrials(bool planar, int trials, std::uint64_t seed) {
  plantest::TestRng rng{seed};
  SearchWorkspace wa;
  FreeBlockWorkspace wb;
  int solved = 0;
  double ratio_sum = 0;
  for (int t = 0; t < trials; ++t) {
    const int nx = 4 + rng.below(planar ? 40 : 12), ny = 4 + rng.below(planar ? 40 : 12);
    const int nz = planar ? 1 : 2 + rng.below(10);
    OccupancyGrid g = OccupancyGrid::make(Eigen::Vector3d::Zero(), 1.0, {nx, ny, nz}, planar);
    for (int k = 0, n = rng.below(6); k < n; ++k) {  // boxes
      const Eigen::Vector3i lo(rng.below(nx), rng.below(ny), rng.below(nz));
      const Eigen::Vector3i ext(1 + rng.below(8), 1 + rng.below(8), planar ? 1 : 1 + rng.below(4));
      for (int z = lo.z(); z < std::min(nz, lo.z() + ext.z()); ++z)
        for (int y = lo.y(); y < std::min(ny, lo.y() + ext.y()); ++y)
          for (int x = lo.x(); x < std::min(nx, lo.x() + ext.x()); ++x) g.blocked[g.index({x, y, z})] = 1;
    }
    for (auto& c : g.blocked) c = c || rng.uniform() < 0.05;
    const Eigen::Vector3i s(rng.below(nx), rng.below(ny), rng.below(nz)), e(rng.below(nx), rng.below(ny), rng.below(nz));
    g.blocked[g.index(s)] = 0;
    g.blocked[g.index(e)] = 0;
    const FreeBlocks b = buildFreeBlocks(g);
    ASSERT_NO_FATAL_FAILURE(expectValidBlocks(g, b));
    const auto a = searchAStar(g, s, e, wa);
    const auto m = searchFreeBlocks(b, s, e, wb);
    ASSERT_EQ(a.has_value(), m.has_value()) << "trial " << t;
    if (!a) continue;
    ++solved;
    const auto pts = waypointCentres(g, *m);
    ASSERT_TRUE(pathFree(g, pts)) << "trial " << t;
    EXPECT_EQ(m->cells.front(), s);
    EXPECT_EQ(m->cells.back(), e);
    std::vector<Eigen::Vector3d> grid_pts;
    for (const auto& c : a->cells) grid_pts.push_back(g.centre(c));
    const double fine = polylineLength(shortenPath(g, grid_pts));
    const double coarse = polylineLength(shortenPath(g, pts));
    if (fine > 0) ratio_sum += coarse / fine;
  }
  ASSERT_GT(solved, trials / 2);
  EXPECT_LT(ratio_sum / solved, 1.05);  // within 5 % of the fine grid's length on average
}

TEST(FreeBlocks, RandomPlanarGridsAgreeWithAStar) { blockTrials(true, 400, 3); }
TEST(FreeBlocks, RandomVolumetricGridsAgreeWithAStar) { blockTrials(false, 200, 5); }

TEST(FreeBlocks, PlannerRunsItByName) {
  PlannerConfig c = plantest::unitConfig("multires");
  EXPECT_EQ(c.searchAlgorithm(), SearchAlgorithm::MultiRes);
  EXPECT_EQ(algorithmName(SearchAlgorithm::MultiRes), "multires");
  std::vector<std::string> rows(16, std::string(24, '.'));
  for (int y = 3; y < 13; ++y) rows[static_cast<std::size_t>(y)][12] = '#';
  GridPlanner planner(gridFromRows(rows), c);
  const PlanResult r = planner.plan({1.5, 8.5, 0}, {22.5, 8.5, 0});
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_EQ(r.algorithm, "multires");
  EXPECT_TRUE(pathFree(planner.grid(), r.waypoints));
  const PlanResult fine = planner.plan({1.5, 8.5, 0}, {22.5, 8.5, 0}, SearchAlgorithm::AStar);
  ASSERT_TRUE(fine.success);
  EXPECT_LT(r.length, fine.length * 1.05);
  c.algorithm = "dijkstra";
  EXPECT_THROW(c.validate(), ConfigError);
}

}  // namespace
}  // namespace og
