#include "og/mapping/dbscan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace og {
namespace {

// Textbook DBSCAN written independently of the implementation: core points are those with ≥
// min_points neighbours (itself included); clusters are the connected components of core
// points, numbered by their smallest core index; a border point joins the adjacent cluster with
// the smallest number; the rest is noise.
std::vector<int> bruteForce(const std::vector<Eigen::Vector3f>& pts, double eps,
                            std::size_t min_points, bool inclusive) {
  const std::size_t n = pts.size();
  const double eps2 = eps * eps;
  auto near = [&](std::size_t i, std::size_t j) {
    double d = 0;
    for (int k = 0; k < 3; ++k) {
      const double diff = static_cast<double>(pts[i][k]) - static_cast<double>(pts[j][k]);
      d += diff * diff;
    }
    return inclusive ? d <= eps2 : d < eps2;
  };
  std::vector<std::vector<std::size_t>> nb(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (near(i, j)) nb[i].push_back(j);
  std::vector<bool> core(n);
  for (std::size_t i = 0; i < n; ++i) core[i] = nb[i].size() >= min_points;
  std::vector<int> comp(n, -1);
  int next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!core[i] || comp[i] >= 0) continue;
    std::vector<std::size_t> stack{i};
    comp[i] = next;
    while (!stack.empty()) {
      const std::size_t p = stack.back();
      stack.pop_back();
      for (std::size_t q : nb[p])
        if (core[q] && comp[q] < 0) {
          comp[q] = next;
          stack.push_back(q);
        }
    }
    ++next;
  }
  std::vector<int> labels(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (core[i]) {
      labels[i] = comp[i];
      continue;
    }
    int best = -1;
    for (std::size_t q : nb[i])
      if (core[q] && (best < 0 || comp[q] < best)) best = comp[q];
    labels[i] = best;
  }
  return labels;
}

std::vector<Eigen::Vector3f> randomCloud(std::mt19937& rng, std::size_t n) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, 0.04f);
  std::vector<Eigen::Vector3f> centres;
  for (int c = 0; c < 5; ++c) centres.emplace_back(u(rng), u(rng), u(rng) * 0.3f);
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 5 == 0) {
      pts.emplace_back(u(rng), u(rng), u(rng) * 0.3f);  // uniform noise
    } else {
      const auto& c = centres[rng() % centres.size()];
      pts.emplace_back(c.x() + g(rng), c.y() + g(rng), c.z() + g(rng));
    }
  }
  return pts;
}

TEST(Dbscan, MatchesBruteForceOnRandomClouds) {
  std::mt19937 rng(11);
  for (std::size_t n : {40u, 300u, 1200u}) {
    const auto pts = randomCloud(rng, n);
    for (std::size_t min_points : {1u, 4u, 10u}) {
      for (bool inclusive : {false, true}) {
        const DbscanParams params{0.07, min_points, inclusive};
        EXPECT_EQ(dbscan(pts, params), bruteForce(pts, 0.07, min_points, inclusive))
            << "n=" << n << " min_points=" << min_points << " inclusive=" << inclusive;
      }
    }
  }
}

TEST(Dbscan, MinPointsCountsThePointItself) {
  const std::vector<Eigen::Vector3f> one{{0, 0, 0}};
  EXPECT_EQ(dbscan(one, {0.1, 1, false}), std::vector<int>{0});
  EXPECT_EQ(dbscan(one, {0.1, 2, false}), std::vector<int>{kDbscanNoise});
  const std::vector<Eigen::Vector3f> two{{0, 0, 0}, {0.05f, 0, 0}};
  EXPECT_EQ(dbscan(two, {0.1, 2, false}), (std::vector<int>{0, 0}));
  EXPECT_EQ(dbscan(two, {0.1, 3, false}), (std::vector<int>{-1, -1}));
}

// Points at exactly eps (0.5 = 2^-1, squares exact): Open3D's search is strict.
TEST(Dbscan, RadiusIsStrictUnlessInclusive) {
  const std::vector<Eigen::Vector3f> pts{{0, 0, 0}, {0.5f, 0, 0}};
  EXPECT_EQ(dbscan(pts, {0.5, 2, false}), (std::vector<int>{-1, -1}));
  EXPECT_EQ(dbscan(pts, {0.5, 2, true}), (std::vector<int>{0, 0}));
}

// A border point reachable from two clusters joins the one whose first core point comes first.
TEST(Dbscan, BorderPointJoinsFirstCluster) {
  std::vector<Eigen::Vector3f> a, b;
  for (int i = 0; i < 4; ++i) a.emplace_back(0.03f * i, 0, 0);         // core group 0 … 0.09
  for (int i = 0; i < 4; ++i) b.emplace_back(0.25f + 0.03f * i, 0, 0);  // core group 0.25 … 0.34
  const Eigen::Vector3f border(0.17f, 0, 0);  // neighbours: itself, a[3], b[0] → not core
  std::vector<Eigen::Vector3f> pts{border};
  pts.insert(pts.end(), a.begin(), a.end());
  pts.insert(pts.end(), b.begin(), b.end());
  const auto l1 = dbscan(pts, {0.1, 4, false});
  EXPECT_EQ(l1, (std::vector<int>{0, 0, 0, 0, 0, 1, 1, 1, 1}));
  // b listed before a: the border point goes to b's cluster, now cluster 0.
  std::vector<Eigen::Vector3f> pts2{border};
  pts2.insert(pts2.end(), b.begin(), b.end());
  pts2.insert(pts2.end(), a.begin(), a.end());
  const auto l2 = dbscan(pts2, {0.1, 4, false});
  EXPECT_EQ(l2, (std::vector<int>{0, 0, 0, 0, 0, 1, 1, 1, 1}));
  EXPECT_EQ(l1, bruteForce(pts, 0.1, 4, false));
  EXPECT_EQ(l2, bruteForce(pts2, 0.1, 4, false));
  // With min_points 5 only a[3] and b[0] are core: the others are their border points.
  EXPECT_EQ(dbscan(pts, {0.1, 5, false}), bruteForce(pts, 0.1, 5, false));
}

TEST(Dbscan, EmptyInput) {
  EXPECT_TRUE(dbscan({}, {0.1, 10, false}).empty());
  EXPECT_EQ(largestCluster(std::vector<int>{}), -1);
  EXPECT_THROW(dbscan({}, {0.0, 10, false}), std::invalid_argument);
}

TEST(Dbscan, LargestClusterBreaksTiesByFirstOccurrence) {
  EXPECT_EQ(largestCluster(std::vector<int>{-1, -1}), -1);
  EXPECT_EQ(largestCluster(std::vector<int>{1, 0, 0, 1}), 1);  // 1 occurs first
  EXPECT_EQ(largestCluster(std::vector<int>{0, 1, 1, -1, 0, 1}), 1);
  EXPECT_EQ(largestCluster(std::vector<int>{-1, 2, 0, 0, 2}), 2);
}

TEST(Dbscan, FromNeighboursMatchesPointVersion) {
  std::mt19937 rng(3);
  const auto pts = randomCloud(rng, 200);
  std::vector<std::vector<std::uint32_t>> nb(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = 0; j < pts.size(); ++j)
      if ((pts[i].cast<double>() - pts[j].cast<double>()).squaredNorm() < 0.07 * 0.07)
        nb[i].push_back(static_cast<std::uint32_t>(j));
  EXPECT_EQ(dbscanFromNeighbours(nb, 5), dbscan(pts, {0.07, 5, false}));
}

// Subsets of one scene: the precomputed graph and per-subset grids agree with dbscan().
TEST(SceneClusterer, SubsetsMatchDbscanOnTheirPoints) {
  std::mt19937 rng(5);
  const auto scene = randomCloud(rng, 3000);
  const SceneClusterer graph(scene, 0.07, std::size_t{1} << 30);
  const SceneClusterer trees(scene, 0.07, 0);
  ASSERT_TRUE(graph.precomputed());
  ASSERT_FALSE(trees.precomputed());
  // A cloud denser than the limit gets no graph, whatever the memory allows.
  EXPECT_FALSE(SceneClusterer(scene, 0.07, std::size_t{1} << 30, 1.0).precomputed());
  EXPECT_GT(graph.graphBytes(), 0u);
  SceneClusterer::Workspace ws;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<VertexId> ids;
    for (VertexId v = 0; v < scene.size(); ++v)
      if (rng() % 3 == 0) ids.push_back(v);
    const auto subset = VertexSet::fromSorted(ids);
    std::vector<Eigen::Vector3f> pts;
    for (VertexId v : subset) pts.push_back(scene[v]);
    for (bool inclusive : {false, true}) {
      const std::size_t mp = 1 + static_cast<std::size_t>(trial % 8);
      const auto expected = dbscan(pts, {0.07, mp, inclusive});
      EXPECT_EQ(graph.cluster(subset, mp, inclusive, ws), expected);
      EXPECT_EQ(trees.cluster(subset, mp, inclusive, ws), expected);
    }
  }
}

// A grid where many pairs sit exactly at eps: strict and inclusive differ, both stay exact.
TEST(SceneClusterer, ExactBoundaryPairs) {
  std::vector<Eigen::Vector3f> scene;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 6; ++y) scene.emplace_back(0.25f * x, 0.25f * y, 0);
  const SceneClusterer graph(scene, 0.5, std::size_t{1} << 20);
  SceneClusterer::Workspace ws;
  std::vector<VertexId> all(scene.size());
  for (VertexId v = 0; v < all.size(); ++v) all[v] = v;
  const auto subset = VertexSet::fromSorted(all);
  for (bool inclusive : {false, true})
    for (std::size_t mp : {3u, 6u, 9u, 12u})
      EXPECT_EQ(graph.cluster(subset, mp, inclusive, ws), dbscan(scene, {0.5, mp, inclusive}))
          << inclusive << " " << mp;
  // Strict: an interior point has 9 neighbours (itself, 4 at 0.25, 4 diagonals at 0.354);
  // inclusive adds the 4 at exactly 0.5, giving 13.
  EXPECT_EQ(dbscan(scene, {0.5, 10, false}), std::vector<int>(scene.size(), -1));
  EXPECT_NE(dbscan(scene, {0.5, 10, true}), std::vector<int>(scene.size(), -1));
}

TEST(Dbscan, CosineVersionUsesInclusiveCosineDistance) {
  // Three nearly parallel vectors and one orthogonal one.
  std::vector<std::vector<float>> f{{1, 0}, {0.999f, 0.0447f}, {1, 0.001f}, {0, 1}};
  const auto labels = dbscanCosine(f, 0.01, 3);
  EXPECT_EQ(labels, (std::vector<int>{0, 0, 0, -1}));
  EXPECT_EQ(dbscanCosine(f, 0.01, 4), (std::vector<int>{-1, -1, -1, -1}));
  // Exactly at the boundary: cos = 0.5 → distance 0.5 ≤ 0.5 is a neighbour.
  std::vector<std::vector<float>> g{{1, 0}, {0.5f, std::sqrt(3.0f) / 2}};
  EXPECT_EQ(dbscanCosine(g, 0.5 + 1e-7, 2), (std::vector<int>{0, 0}));
  EXPECT_EQ(dbscanCosine(g, 0.49, 2), (std::vector<int>{-1, -1}));
}

}  // namespace
}  // namespace og

namespace og {
namespace {

// Dense jittered surfaces (a floor, two walls, a box) as a full-resolution mesh gives them.
std::vector<Eigen::Vector3f> denseSurfaces(std::mt19937& rng, float spacing) {
  std::normal_distribution<float> jitter(0.0f, spacing * 0.2f);
  std::vector<Eigen::Vector3f> pts;
  for (float x = 0; x < 1.2f; x += spacing)
    for (float y = 0; y < 1.0f; y += spacing) {
      pts.emplace_back(x + jitter(rng), y + jitter(rng), jitter(rng));                  // floor
      if (y < 0.8f) pts.emplace_back(x + jitter(rng), jitter(rng), y + jitter(rng));    // wall
    }
  for (float a = 0; a < 0.3f; a += spacing)
    for (float b = 0; b < 0.3f; b += spacing)
      pts.emplace_back(0.6f + a + jitter(rng), 0.5f + b + jitter(rng), 0.45f + jitter(rng));
  for (int k = 0; k < 200; ++k)  // sparse outliers
    pts.emplace_back(std::uniform_real_distribution<float>(0, 1.2f)(rng),
                     std::uniform_real_distribution<float>(0, 1)(rng),
                     std::uniform_real_distribution<float>(0, 1)(rng));
  std::shuffle(pts.begin(), pts.end(), rng);
  return pts;
}

TEST(Dbscan, GridEqualsNeighbourListsOnDenseSurfaces) {
  std::mt19937 rng(5);
  for (float spacing : {0.02f, 0.035f}) {
    const auto pts = denseSurfaces(rng, spacing);
    for (std::size_t min_points : {5u, 10u, 40u, 81u})
      for (bool inclusive : {false, true}) {
        const DbscanParams params{0.1, min_points, inclusive};
        EXPECT_EQ(dbscan(pts, params), dbscanNeighbourLists(pts, params))
            << "spacing " << spacing << " min_points " << min_points << " inclusive " << inclusive;
      }
  }
}

// Lattice points on exact multiples of eps and eps/2 lie on cell walls and at exactly eps from
// each other: the grid must still give the brute-force labels in both radius rules.
TEST(Dbscan, LatticeOnCellWallsAndExactRadius) {
  for (float step : {0.5f, 0.25f, 0.125f}) {
    std::vector<Eigen::Vector3f> pts;
    for (int x = 0; x < 9; ++x)
      for (int y = 0; y < 7; ++y)
        for (int z = 0; z < 3; ++z)
          if ((x * 7 + y * 3 + z) % 4 != 0) pts.emplace_back(step * x, step * y, step * z);
    for (std::size_t min_points : {2u, 5u, 7u})
      for (bool inclusive : {false, true})
        EXPECT_EQ(dbscan(pts, {0.5, min_points, inclusive}), bruteForce(pts, 0.5, min_points, inclusive))
            << step << " " << min_points << " " << inclusive;
  }
}

}  // namespace
}  // namespace og
