#include "og/mapping/visibility_store.hpp"

#include <gtest/gtest.h>

#include <random>

namespace og {
namespace {

// Random points in front of a camera, with a depth image that hides about half of them.
struct Scene {
  std::vector<Eigen::Vector3f> points;
  DepthImage depth;
  Intrinsics K;
  Pose pose = Pose::identity();
};

Scene randomScene(unsigned seed, std::size_t n) {
  Scene s;
  s.K.fx = s.K.fy = 60;
  s.K.cx = 39.5;
  s.K.cy = 29.5;
  s.K.width = 80;
  s.K.height = 60;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xy(-1.2f, 1.2f), z(0.5f, 3.0f);
  for (std::size_t i = 0; i < n; ++i) s.points.emplace_back(xy(rng), xy(rng), z(rng));
  s.depth = DepthImage(80, 60, 0.0f);
  std::uniform_real_distribution<float> d(0.5f, 3.0f);
  for (auto& v : s.depth.pixels()) v = d(rng);
  // Make many points visible: depth at each point's pixel equals its z for even ids.
  const auto all = projectVisible(s.points, s.pose, s.K, DepthImage(80, 60, 1.0f), 1e9);
  for (std::size_t k = 0; k < all.size(); ++k)
    if (all.vertices[k] % 2 == 0) s.depth.data()[all.pixels[k]] = s.points[all.vertices[k]].z();
  return s;
}

TEST(VisibilityStore, RestrictEqualsProjectingTheSubset) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Scene s = randomScene(seed, 20000);
    const FrameVisibility full = projectVisible(s.points, s.pose, s.K, s.depth, 0.05);
    ASSERT_GT(full.size(), 100u);
    VisibilityStore store(1 << 20);
    ASSERT_TRUE(store.add(7, full));
    EXPECT_TRUE(store.has(7));
    EXPECT_FALSE(store.has(8));
    EXPECT_LT(store.bytes(), full.size() * 8);  // ids delta-coded
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<VertexId> ids;
      const std::size_t stride = 1 + rng() % 40;
      for (VertexId v = rng() % 10; v < s.points.size(); v += static_cast<VertexId>(stride))
        ids.push_back(v);
      const VertexSet subset = VertexSet::fromSorted(std::move(ids));
      const FrameVisibility want = projectVisible(s.points, subset, s.pose, s.K, s.depth, 0.05);
      const FrameVisibility got = store.restrict(7, subset);
      EXPECT_EQ(got.vertices, want.vertices);
      EXPECT_EQ(got.pixels, want.pixels);
      EXPECT_EQ(got.width, 80);
      EXPECT_EQ(got.height, 60);
    }
    EXPECT_TRUE(store.restrict(7, VertexSet{}).vertices.empty());
  }
}

TEST(VisibilityStore, LargeIdGapsRoundTrip) {
  FrameVisibility vis;
  vis.width = 10;
  vis.height = 10;
  vis.vertices = {0, 1, 127, 128, 16383, 16384, 2097151, 2097152, 4000000000u};
  for (std::size_t k = 0; k < vis.vertices.size(); ++k) vis.pixels.push_back(static_cast<std::uint32_t>(k));
  VisibilityStore store(1 << 10);
  ASSERT_TRUE(store.add(0, vis));
  const auto got = store.restrict(0, VertexSet::fromSorted(std::vector<VertexId>(vis.vertices)));
  EXPECT_EQ(got.vertices, vis.vertices);
  EXPECT_EQ(got.pixels, vis.pixels);
  const auto some = store.restrict(0, VertexSet::fromSorted({2, 128, 2097152, 4000000001u}));
  EXPECT_EQ(some.vertices, (std::vector<VertexId>{128, 2097152}));
  EXPECT_EQ(some.pixels, (std::vector<std::uint32_t>{3, 7}));
}

TEST(VisibilityStore, KeepsNothingBeyondItsBudget) {
  FrameVisibility vis;
  vis.width = vis.height = 100;
  for (VertexId v = 0; v < 1000; ++v) {
    vis.vertices.push_back(v);
    vis.pixels.push_back(v);
  }
  VisibilityStore none;
  EXPECT_FALSE(none.add(0, vis));
  EXPECT_EQ(none.frames(), 0u);
  VisibilityStore two(2 * (1000 + 4000 + 64));
  EXPECT_TRUE(two.add(0, vis));
  EXPECT_TRUE(two.add(1, vis));
  EXPECT_FALSE(two.add(2, vis));
  EXPECT_EQ(two.frames(), 2u);
  EXPECT_LE(two.bytes(), 2u * (1000 + 4000 + 64));
  EXPECT_THROW(two.add(1, vis), std::logic_error);
  EXPECT_THROW(two.restrict(2, VertexSet::fromSorted({1})), std::logic_error);
}

}  // namespace
}  // namespace og
