#include "og/mapping/ifa.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "mapping_fixtures.hpp"

namespace og {
namespace {

std::size_t countSet(const MaskImage& m) {
  std::size_t c = 0;
  for (auto p : m.pixels()) c += p != 0;
  return c;
}

TEST(Ifa, ConvexHull) {
  std::vector<Eigen::Vector2i> pts{{0, 0}, {4, 0}, {4, 4}, {0, 4}, {2, 2}, {1, 3}, {2, 0}, {4, 4}};
  const auto hull = convexHull(pts);
  ASSERT_EQ(hull.size(), 4u);  // collinear (2, 0) and interior points dropped
  EXPECT_EQ(hull[0], Eigen::Vector2i(0, 0));
  EXPECT_EQ(hull[1], Eigen::Vector2i(4, 0));
  EXPECT_EQ(hull[2], Eigen::Vector2i(4, 4));
  EXPECT_EQ(hull[3], Eigen::Vector2i(0, 4));
  EXPECT_EQ(convexHull({{1, 1}, {3, 3}, {2, 2}}).size(), 2u);
  EXPECT_EQ(convexHull({{5, 5}, {5, 5}}).size(), 1u);
  EXPECT_TRUE(convexHull({}).empty());
}

TEST(Ifa, FilledHullIncludesItsBoundary) {
  // Right triangle with legs 4: pixels with x + y ≤ 4 → 15.
  const std::vector<Eigen::Vector2i> tri{{0, 0}, {4, 0}, {0, 4}};
  const MaskImage m = fillConvexPolygon(tri, 10, 10);
  EXPECT_EQ(countSet(m), 15u);
  EXPECT_EQ(m(4, 0), 1);
  EXPECT_EQ(m(2, 2), 1);
  EXPECT_EQ(m(3, 2), 0);
  const std::vector<Eigen::Vector2i> sq{{2, 2}, {5, 2}, {5, 6}, {2, 6}};
  EXPECT_EQ(countSet(fillConvexPolygon(sq, 10, 10)), 4u * 5u);
  // Degenerate hulls: a segment is its line, a point one pixel; clipped at the image.
  EXPECT_EQ(countSet(fillConvexPolygon(std::vector<Eigen::Vector2i>{{0, 0}, {2, 6}}, 10, 10)), 7u);
  EXPECT_EQ(countSet(fillConvexPolygon(std::vector<Eigen::Vector2i>{{7, 7}}, 10, 10)), 1u);
  EXPECT_EQ(countSet(fillConvexPolygon(std::vector<Eigen::Vector2i>{{8, 8}, {12, 8}, {12, 12}, {8, 12}},
                                       10, 10)),
            4u);
}

TEST(Ifa, SelectViewsKeepsTheBestNinetyPercent) {
  std::vector<InstanceView> views;
  const std::uint32_t counts[] = {5, 9, 9, 3, 7};
  for (std::uint32_t f = 0; f < 5; ++f) views.push_back({f, counts[f], {}});
  const auto kept = selectViews(views, 0.9);  // ⌊4.5⌋ = 4
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_EQ(kept[0].frame, 2u);  // tie at 9: the later frame first
  EXPECT_EQ(kept[1].frame, 1u);
  EXPECT_EQ(kept[2].frame, 4u);
  EXPECT_EQ(kept[3].frame, 0u);
  EXPECT_EQ(selectViews(views, 0.1).size(), 1u);  // at least one
  EXPECT_EQ(selectViews(views, 1.0).size(), 5u);  // Replica: all
  EXPECT_TRUE(selectViews({}, 0.9).empty());
}

std::vector<float> unit(std::vector<float> v) {
  double s = 0;
  for (float x : v) s += x * x;
  for (float& x : v) x = static_cast<float>(x / std::sqrt(s));
  return v;
}

using testing::rowsOf;

// Direct computation of the official weighting for instance i.
std::vector<double> expectedOfficial(const std::vector<FeatureMatrix>& views, std::size_t i,
                                     std::size_t k, double t) {
  const std::size_t n = views.size(), d = views[0].dim();
  std::vector<std::vector<double>> mean(n, std::vector<double>(d, 0));
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t r = 0; r < views[a].rows(); ++r)
      for (std::size_t c = 0; c < d; ++c) mean[a][c] += views[a].row(r)[c];
    for (auto& x : mean[a]) x /= static_cast<double>(views[a].rows());
  }
  std::vector<std::pair<double, std::size_t>> sims;
  for (std::size_t j = 0; j < n; ++j) {
    if (j == i) continue;
    double s = 0;
    for (std::size_t c = 0; c < d; ++c) s += mean[i][c] * mean[j][c];
    sims.push_back({-s, j});
  }
  std::sort(sims.begin(), sims.end());
  std::vector<double> score;
  for (std::size_t r = 0; r < views[i].rows(); ++r) {
    const auto f = views[i].row(r);
    double own = 0, other = 0;
    for (std::size_t c = 0; c < d; ++c) own += f[c] * mean[i][c];  // centre = mean (no cluster)
    for (std::size_t q = 0; q < k; ++q)
      for (std::size_t c = 0; c < d; ++c) other += f[c] * mean[sims[q].second][c] / k;
    score.push_back(own - other);
  }
  double z = 0;
  for (double s : score) z += std::exp(t * s);
  std::vector<double> out(d, 0);
  for (std::size_t r = 0; r < views[i].rows(); ++r)
    for (std::size_t c = 0; c < d; ++c) out[c] += std::exp(t * score[r]) / z * views[i].row(r)[c];
  return out;
}

std::vector<FeatureMatrix> randomViews(std::mt19937& rng, std::size_t instances) {
  std::normal_distribution<float> g(0, 1);
  std::vector<FeatureMatrix> views;
  for (std::size_t i = 0; i < instances; ++i) {
    std::vector<std::vector<float>> rows;
    for (std::size_t r = 0; r < 2 + i % 4; ++r) rows.push_back(unit({g(rng), g(rng), g(rng), g(rng)}));
    views.push_back(rowsOf(rows));
  }
  return views;
}

TEST(Ifa, OfficialWeightingMatchesDirectComputation) {
  std::mt19937 rng(2);
  const auto views = randomViews(rng, 7);  // ⌊0.3·7⌋ = 2 neighbours
  const IfaConfig c;
  const auto got = aggregateViewFeatures(views, c);
  for (std::size_t i = 0; i < views.size(); ++i) {
    const auto want = expectedOfficial(views, i, 2, 25.0);
    for (std::size_t d = 0; d < want.size(); ++d) EXPECT_NEAR(got[i][d], want[d], 1e-5) << i;
  }
  IfaConfig c10 = c;
  c10.temperature = 10;
  const auto got10 = aggregateViewFeatures(views, c10);
  const auto want10 = expectedOfficial(views, 3, 2, 10.0);
  for (std::size_t d = 0; d < want10.size(); ++d) EXPECT_NEAR(got10[3][d], want10[d], 1e-5);
}

// Both temperatures from one pass equal two separate passes, bit for bit.
TEST(Ifa, SeveralTemperaturesFromOnePass) {
  std::mt19937 rng(3);
  const auto views = randomViews(rng, 9);
  const double temperatures[] = {25.0, 10.0};
  const auto both = aggregateViewFeatures(views, IfaConfig{}, temperatures);
  ASSERT_EQ(both.size(), 2u);
  IfaConfig c10;
  c10.temperature = 10;
  EXPECT_EQ(both[0], aggregateViewFeatures(views, IfaConfig{}));
  EXPECT_EQ(both[1], aggregateViewFeatures(views, c10));
  EXPECT_NE(both[0], both[1]);
}

// With K < 4 instances there is no neighbour: the plain mean.
TEST(Ifa, FewInstancesGiveTheMean) {
  std::mt19937 rng(4);
  const auto views = randomViews(rng, 3);
  const auto got = aggregateViewFeatures(views, IfaConfig{});
  const auto mean = meanViewFeatures(views);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t d = 0; d < 4; ++d) EXPECT_FLOAT_EQ(got[i][d], mean[i][d]);
  const auto four = aggregateViewFeatures(randomViews(rng, 4), IfaConfig{});
  EXPECT_TRUE(std::isfinite(four[0][0]));
}

// 60 near-identical views and 10 outliers: the centre is the mean of the 60 (cosine DBSCAN,
// eps 0.01, min 50), not of all 70.
TEST(Ifa, CentreIsTheLargestCosineCluster) {
  std::mt19937 rng(8);
  std::normal_distribution<float> g(0, 0.01f);
  std::vector<std::vector<float>> rows;
  for (int r = 0; r < 60; ++r) rows.push_back(unit({1 + g(rng), g(rng), g(rng)}));
  for (int r = 0; r < 10; ++r) rows.push_back(unit({0, 1, static_cast<float>(r)}));
  const FeatureMatrix views = rowsOf(rows);
  const auto c = viewCentre(views, 0.01, 50);
  std::vector<double> m(3, 0);
  for (int r = 0; r < 60; ++r)
    for (int d = 0; d < 3; ++d) m[d] += rows[r][d] / 60.0;
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(c[d], m[d], 1e-9);
  // Fewer than 50 similar views: no cluster, the plain mean.
  const FeatureMatrix few = rowsOf({rows.begin(), rows.begin() + 40});
  const auto cf = viewCentre(few, 0.01, 50);
  std::vector<double> mf(3, 0);
  for (int r = 0; r < 40; ++r)
    for (int d = 0; d < 3; ++d) mf[d] += rows[r][d] / 40.0;
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(cf[d], mf[d], 1e-9);
}

// Paper variant: neighbours with cos ≥ 0.7, their similarities summed, softmax without T.
TEST(Ifa, PaperVariant) {
  const std::vector<FeatureMatrix> views{
      rowsOf({unit({1, 0, 0}), unit({1, 0.3f, 0})}),
      rowsOf({unit({1, 0.2f, 0})}),
      rowsOf({unit({0, 0, 1})}),
  };
  IfaConfig c;
  c.variant = "paper";
  const auto got = aggregateViewFeatures(views, c);
  // Instance 0: neighbour 1 (cos ≈ 0.99), not 2. Centre = mean (two views, no cluster).
  const auto f0 = views[0].row(0), f1 = views[0].row(1);
  std::vector<double> mean0(3), mean1(views[1].row(0).begin(), views[1].row(0).end());
  for (int d = 0; d < 3; ++d) mean0[d] = (f0[d] + f1[d]) / 2.0;
  auto dot = [](std::span<const float> a, const std::vector<double>& b) {
    double s = 0;
    for (int d = 0; d < 3; ++d) s += a[d] * b[d];
    return s;
  };
  const double s0 = dot(f0, mean0) - dot(f0, mean1), s1 = dot(f1, mean0) - dot(f1, mean1);
  const double w0 = std::exp(s0) / (std::exp(s0) + std::exp(s1));
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(got[0][d], w0 * f0[d] + (1 - w0) * f1[d], 1e-6);
  // Instance 2 has no neighbour: its single view.
  EXPECT_NEAR(got[2][2], 1.0, 1e-6);
}

TEST(Ifa, RejectsInstancesWithoutViews) {
  const std::vector<FeatureMatrix> views{FeatureMatrix{}};
  EXPECT_THROW(aggregateViewFeatures(views, IfaConfig{}), std::invalid_argument);
  EXPECT_TRUE(aggregateViewFeatures({}, IfaConfig{}).empty());
}

}  // namespace
}  // namespace og
