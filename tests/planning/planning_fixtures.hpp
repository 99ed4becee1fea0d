#pragma once
// Small grids and scenes for the planning tests.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <queue>
#include <string>
#include <vector>

#include "og/core/point_cloud.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/planning/grid_search.hpp"
#include "og/planning/occupancy_grid.hpp"
#include "og/planning/planner_config.hpp"

namespace og::plantest {

/// Planner settings for gridFromRows grids: 1 m cells, a point agent, snapping within 1.5 m.
inline PlannerConfig unitConfig(const std::string& algo = "astar") {
  PlannerConfig c;
  c.resolution = 1.0;
  c.agent_radius = 0;
  c.snap_limit = 1.5;
  c.algorithm = algo;
  return c;
}

/// A planar grid from rows ('#' = blocked), row k = y k, unit cells at the origin.
inline OccupancyGrid gridFromRows(const std::vector<std::string>& rows, double resolution = 1.0) {
  const int ny = static_cast<int>(rows.size()), nx = static_cast<int>(rows[0].size());
  OccupancyGrid g = OccupancyGrid::make(Eigen::Vector3d::Zero(), resolution, {nx, ny, 1}, true, 0.0);
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) g.blocked[g.index({x, y, 0})] = rows[static_cast<std::size_t>(y)][static_cast<std::size_t>(x)] == '#';
  return g;
}

/// Deterministic pseudo-random numbers for the tests (splitmix64).
struct TestRng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  int below(int n) { return static_cast<int>(uniform() * n); }
};

/// Independent shortest-path cost (Dijkstra, cell units) under moveAllowed; −1 when unreachable.
inline double dijkstraCost(const OccupancyGrid& g, const Eigen::Vector3i& s, const Eigen::Vector3i& t) {
  if (!g.free(s) || !g.free(t)) return -1;
  std::vector<double> dist(g.cellCount(), 1e300);
  using E = std::pair<double, std::size_t>;
  std::priority_queue<E, std::vector<E>, std::greater<E>> q;
  dist[g.index(s)] = 0;
  q.push({0.0, g.index(s)});
  const int zr = g.planar ? 0 : 1;
  while (!q.empty()) {
    const auto [d, i] = q.top();
    q.pop();
    if (d > dist[i]) continue;
    const Eigen::Vector3i c = g.cell(i);
    if (c == t) return d;
    for (int dz = -zr; dz <= zr; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i o(dx, dy, dz);
          if (o.isZero() || !moveAllowed(g, c, o)) continue;
          const double nd = d + std::sqrt(double(o.squaredNorm()));
          const std::size_t j = g.index(c + o);
          if (nd < dist[j]) {
            dist[j] = nd;
            q.push({nd, j});
          }
        }
  }
  return -1;
}

/// Asserts a grid path's invariants: endpoints, allowed steps, cost.
inline void expectValidPath(const OccupancyGrid& g, const GridPath& p, const Eigen::Vector3i& s,
                            const Eigen::Vector3i& t) {
  ASSERT_FALSE(p.cells.empty());
  EXPECT_EQ(p.cells.front(), s);
  EXPECT_EQ(p.cells.back(), t);
  for (std::size_t i = 1; i < p.cells.size(); ++i) {
    const Eigen::Vector3i d = p.cells[i] - p.cells[i - 1];
    ASSERT_LE(d.cwiseAbs().maxCoeff(), 1);
    ASSERT_FALSE(d.isZero());
    ASSERT_TRUE(moveAllowed(g, p.cells[i - 1], d)) << "step " << i;
  }
  EXPECT_NEAR(gridPathCost(p.cells), p.cost, 1e-9);
}

/// Points on the six faces of [lo, hi] at about `spacing` (corners included).
inline std::vector<Eigen::Vector3f> boxSurface(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
                                               float spacing = 0.02f) {
  return boxSurfacePoints(Box3f(lo, hi), spacing);
}

inline NodeInput boxNode(const std::string& label, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
                         float spacing = 0.02f) {
  NodeInput in;
  in.label = label;
  in.confidence = 1;
  in.points = boxSurface(lo, hi, spacing);
  return in;
}

/// A 4 × 3 m room (floor at z = 0, walls 0.1 m thick up to 2.5 m) with a 1 × 1 × 0.8 m box at
/// [1.5, 2.5] × [1, 2]; extra nodes can be appended.
inline std::vector<NodeInput> roomInputs() {
  std::vector<NodeInput> in;
  in.push_back(boxNode("floor", {0, 0, 0}, {4, 3, 0}, 0.03f));
  in.push_back(boxNode("wall", {-0.1f, -0.1f, 0}, {4.1f, 0, 2.5f}, 0.05f));
  in.push_back(boxNode("wall", {-0.1f, 3, 0}, {4.1f, 3.1f, 2.5f}, 0.05f));
  in.push_back(boxNode("wall", {-0.1f, 0, 0}, {0, 3, 2.5f}, 0.05f));
  in.push_back(boxNode("wall", {4, 0, 0}, {4.1f, 3, 2.5f}, 0.05f));
  in.push_back(boxNode("box", {1.5f, 1, 0}, {2.5f, 2, 0.8f}));
  return in;
}

}  // namespace og::plantest
