#include "og/mapping/lifting.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>

namespace og {
namespace {

// A plane z = 1 of vertices, one per pixel of a W×H camera at the origin: vertex j·W + i lands
// on pixel (i, j) (fx = fy = 20, principal point (20, 15), spacing 0.05 m).
constexpr int kCamW = 40, kCamH = 30;

Intrinsics pixelCamera() {
  Intrinsics K;
  K.fx = K.fy = 20;
  K.cx = 20;
  K.cy = 15;
  K.width = kCamW;
  K.height = kCamH;
  return K;
}

std::vector<Eigen::Vector3f> pixelPlane() {
  std::vector<Eigen::Vector3f> pts;
  for (int j = 0; j < kCamH; ++j)
    for (int i = 0; i < kCamW; ++i) pts.emplace_back((i - 20) / 20.0f, (j - 15) / 20.0f, 1.0f);
  return pts;
}

VertexId vid(int i, int j) { return static_cast<VertexId>(j * kCamW + i); }

MaskImage rectMask(int x0, int y0, int x1, int y1, int w = kCamW, int h = kCamH) {
  MaskImage m(w, h, 0);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) m(x, y) = 1;
  return m;
}

TEST(Lifting, ProjectsEveryPlaneVertexToItsPixel) {
  const auto pts = pixelPlane();
  const DepthImage depth(kCamW, kCamH, 1.0f);
  const auto vis = projectVisible(pts, Pose::identity(), pixelCamera(), depth, 0.1);
  ASSERT_EQ(vis.size(), pts.size());
  for (std::size_t k = 0; k < vis.size(); ++k) {
    EXPECT_EQ(vis.vertices[k], k);
    EXPECT_EQ(vis.pixels[k], k);
  }
}

TEST(Lifting, VisibilityTests) {
  auto pts = pixelPlane();
  const VertexId behind = static_cast<VertexId>(pts.size());
  pts.emplace_back(0.0f, 0.0f, -1.0f);  // projects to (20, 15) but z < 0
  const VertexId near_ok = behind + 1;
  pts.emplace_back(0.0f, 0.0f, 1.05f);  // |z − depth| = 0.05 < 0.1
  const VertexId too_far = behind + 2;
  pts.emplace_back(0.0f, 0.0f, 1.15f);  // 0.15 ≥ 0.1
  const VertexId outside = behind + 3;
  pts.emplace_back(5.0f, 0.0f, 1.0f);  // u = 120
  DepthImage depth(kCamW, kCamH, 1.0f);
  depth(3, 4) = 0.0f;  // no measurement: vertex (3, 4) invisible
  const auto vis = projectVisible(pts, Pose::identity(), pixelCamera(), depth, 0.1);
  const auto has = [&](VertexId v) {
    return std::binary_search(vis.vertices.begin(), vis.vertices.end(), v);
  };
  EXPECT_FALSE(has(behind));
  EXPECT_TRUE(has(near_ok));
  EXPECT_FALSE(has(too_far));
  EXPECT_FALSE(has(outside));
  EXPECT_FALSE(has(vid(3, 4)));
  EXPECT_TRUE(has(vid(4, 4)));
  EXPECT_EQ(vis.size(), static_cast<std::size_t>(kCamW * kCamH));  // −1 hole, +1 near_ok
}

// The pose is camera-to-world: a camera moved +0.25 m in x sees world x = 0.25 at the centre.
TEST(Lifting, UsesThePoseInverse) {
  const auto pts = pixelPlane();
  Pose pose;
  pose.matrix(0, 3) = 0.25;
  const DepthImage depth(kCamW, kCamH, 1.0f);
  const auto vis = projectVisible(pts, pose, pixelCamera(), depth, 0.1);
  // World x = (i − 20)/20 lands on u = 20(x − 0.25) + 20 = i − 5: columns 0..4 leave the image.
  EXPECT_EQ(vis.size(), static_cast<std::size_t>((kCamW - 5) * kCamH));
  const auto it = std::find(vis.vertices.begin(), vis.vertices.end(), vid(25, 15));
  ASSERT_NE(it, vis.vertices.end());
  EXPECT_EQ(vis.pixels[static_cast<std::size_t>(it - vis.vertices.begin())],
            static_cast<std::uint32_t>(15 * kCamW + 20));
}

// Half-way pixels round half to even, as numpy.round.
TEST(Lifting, RoundsHalfToEven) {
  Intrinsics K = pixelCamera();
  K.cx = 20.5;  // u = i + 0.5
  const auto pts = pixelPlane();
  const DepthImage depth(kCamW, kCamH, 1.0f);
  const auto vis = projectVisible(pts, Pose::identity(), K, depth, 0.1);
  const auto pixelOf = [&](VertexId v) {
    const auto it = std::find(vis.vertices.begin(), vis.vertices.end(), v);
    return it == vis.vertices.end() ? -1 : static_cast<int>(vis.pixels[it - vis.vertices.begin()]);
  };
  // Columns 10 and 15 have exact x (−0.5, −0.25): u = 10.5 → 10 and 15.5 → 16.
  EXPECT_EQ(pixelOf(vid(10, 0)), 10);
  EXPECT_EQ(pixelOf(vid(15, 0)), 16);
}

TEST(Lifting, ErosionKeepsVerticesWhoseFourNeighboursAreInside) {
  const auto pts = pixelPlane();
  const DepthImage depth(kCamW, kCamH, 1.0f);
  const auto vis = projectVisible(pts, Pose::identity(), pixelCamera(), depth, 0.1);
  const MaskImage rect = rectMask(10, 5, 20, 15);  // 10×10 pixels
  const MaskImage* masks[] = {&rect};
  const auto members = maskMembers(masks, vis);
  ASSERT_EQ(members.size(), 1u);
  EXPECT_EQ(members[0].size(), 64u);  // the 8×8 interior
  for (VertexId v : members[0]) {
    const int i = static_cast<int>(v) % kCamW, j = static_cast<int>(v) / kCamW;
    EXPECT_TRUE(i >= 11 && i < 19 && j >= 6 && j < 14) << i << "," << j;
  }
  // A diagonal neighbour outside does not matter: a plus shape keeps its centre.
  MaskImage plus(kCamW, kCamH, 0);
  plus(5, 5) = plus(4, 5) = plus(6, 5) = plus(5, 4) = plus(5, 6) = 1;
  const MaskImage* pm[] = {&plus};
  EXPECT_EQ(maskMembers(pm, vis)[0], std::vector<VertexId>{vid(5, 5)});
}

// At the image edge the neighbour index is clamped, so edge pixels can belong to a mask.
TEST(Lifting, ErosionClampsAtTheImageEdge) {
  const auto pts = pixelPlane();
  const DepthImage depth(kCamW, kCamH, 1.0f);
  const auto vis = projectVisible(pts, Pose::identity(), pixelCamera(), depth, 0.1);
  const MaskImage left = rectMask(0, 0, 5, kCamH);  // columns 0..4, every row
  const MaskImage* masks[] = {&left};
  const auto members = maskMembers(masks, vis);
  EXPECT_EQ(members[0].size(), static_cast<std::size_t>(4 * kCamH));  // columns 0..3
  EXPECT_EQ(members[0].front(), vid(0, 0));
  EXPECT_EQ(members[0].back(), vid(3, kCamH - 1));
}

TEST(Lifting, ManyOverlappingMasks) {
  const auto pts = pixelPlane();
  const DepthImage depth(kCamW, kCamH, 1.0f);
  const auto vis = projectVisible(pts, Pose::identity(), pixelCamera(), depth, 0.1);
  std::vector<MaskImage> store;
  for (int k = 0; k < 40; ++k) store.push_back(rectMask(k % 30, 0, k % 30 + 8, 10 + k % 15));
  std::vector<const MaskImage*> masks;
  for (const auto& m : store) masks.push_back(&m);
  const auto members = maskMembers(masks, vis);
  for (std::size_t k = 0; k < store.size(); ++k) {
    const MaskImage* one[] = {&store[k]};
    EXPECT_EQ(members[k], maskMembers(one, vis)[0]) << k;
  }
}

FrameDetections detectionsOf(std::vector<MaskImage> masks, std::vector<float> scores) {
  FrameDetections d;
  d.masks = std::move(masks);
  d.scores = std::move(scores);
  return d;
}

TEST(Lifting, ScoreThresholdIsInclusive) {
  LiftConfig c;
  c.border_filter = false;
  const auto d = detectionsOf({rectMask(10, 5, 20, 15), rectMask(10, 5, 20, 15)}, {0.5f, 0.49f});
  LiftStats stats;
  const auto sel = selectMasks(d, c, &stats);
  EXPECT_EQ(sel.masks, std::vector<std::uint32_t>{0});
  EXPECT_EQ(stats.low_score, 1u);
}

// 100×80 image, 20-px band: a 20×20 square whose share of pixels in the band is 70, 75 or 80 %.
TEST(Lifting, BorderFilterDropsAtSeventyFivePercent) {
  const int w = 100, h = 80;
  const auto d = detectionsOf(
      {rectMask(6, 30, 26, 50, w, h), rectMask(5, 30, 25, 50, w, h), rectMask(4, 30, 24, 50, w, h)},
      {1, 1, 1});
  EXPECT_EQ(maskStats(d.masks[1], 20, 10).in_border, 300u);
  LiftConfig c;  // ScanNet: border filter on
  LiftStats stats;
  const auto sel = selectMasks(d, c, &stats);
  EXPECT_EQ(sel.masks, std::vector<std::uint32_t>{0});
  EXPECT_EQ(stats.border, 2u);
  c.border_filter = false;  // Replica
  EXPECT_EQ(selectMasks(d, c).masks.size(), 3u);
}

TEST(Lifting, CentredMeansNoPixelInTheTenPixelBand) {
  const int w = 100, h = 80;
  const auto d = detectionsOf({rectMask(10, 10, 30, 30, w, h), rectMask(9, 10, 30, 30, w, h),
                               rectMask(40, 40, 90, 70, w, h), rectMask(40, 40, 91, 70, w, h)},
                              {1, 1, 1, 1});
  LiftConfig c;
  c.border_filter = false;
  const auto sel = selectMasks(d, c);
  EXPECT_EQ(sel.centred, (std::vector<std::uint8_t>{1, 0, 1, 0}));
  const auto s = maskStats(d.masks[1], 20, 10);
  EXPECT_EQ(s.pixels, 21u * 20u);
  EXPECT_EQ(s.in_centre, 20u);
}

TEST(Lifting, KeepsSegmentsWithAtLeastMinVertices) {
  const auto pts = pixelPlane();
  const DepthImage depth(kCamW, kCamH, 1.0f);
  const auto vis = projectVisible(pts, Pose::identity(), pixelCamera(), depth, 0.1);
  // Interiors of 5×5 = 25 (kept) and 4×6 = 24 (dropped).
  const auto d = detectionsOf({rectMask(10, 5, 17, 12), rectMask(22, 5, 28, 13)}, {1, 1});
  LiftConfig c;
  c.border_filter = false;
  c.denoise = false;
  LiftStats stats;
  const auto sel = selectMasks(d, c, &stats);
  const auto segs = liftSelected(d, sel, vis, c, nullptr, &stats);
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_EQ(segs[0].mask, 0u);
  EXPECT_EQ(segs[0].vertices.size(), 25u);
  EXPECT_EQ(stats.small, 1u);
  EXPECT_EQ(stats.segments, 1u);
}

// DBSCAN denoise (eps 0.12 on the 0.05 m grid): the largest cluster replaces the segment when it
// has ≥ 25 vertices, otherwise the segment stays whole.
TEST(Lifting, DenoiseKeepsTheLargestClusterWhenBigEnough) {
  const auto pts = pixelPlane();
  const DepthImage depth(kCamW, kCamH, 1.0f);
  const auto vis = projectVisible(pts, Pose::identity(), pixelCamera(), depth, 0.1);
  LiftConfig c;
  c.border_filter = false;
  c.denoise_eps = 0.12;
  const SceneClusterer clusterer(pts, 0.12, std::size_t{1} << 24);
  // Mask A: 10×10 square (64 interior) + a far 5×5 square (9 interior, all noise).
  MaskImage a = rectMask(2, 2, 12, 12);
  for (int y = 20; y < 25; ++y)
    for (int x = 30; x < 35; ++x) a(x, y) = 1;
  // Mask B: two squares of 20 and 16 interior vertices, both clusters < 25.
  MaskImage b = rectMask(2, 16, 8, 22);  // 4×4 = 16 interior
  for (int y = 16; y < 23; ++y)
    for (int x = 20; x < 26; ++x) b(x, y) = 1;  // 4×5 = 20 interior
  const auto d = detectionsOf({a, b}, {1, 1});
  LiftStats stats;
  const auto segs = liftSelected(d, selectMasks(d, c), vis, c, &clusterer, &stats);
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_EQ(segs[0].vertices.size(), 64u);
  EXPECT_EQ(segs[0].vertices.ids().back(), vid(10, 10));
  EXPECT_EQ(segs[1].vertices.size(), 36u);
  EXPECT_EQ(stats.denoised, 1u);
}

}  // namespace
}  // namespace og

namespace og {
namespace {

// Skipping runs whose box is outside the view changes nothing: random clouds (in vertex order
// partly coherent, partly shuffled) seen from random poses, some looking away.
TEST(Lifting, CulledRunsGiveTheSameVisibility) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Eigen::Vector3f> pts;
    for (int k = 0; k < 3000; ++k) {  // coherent runs: small patches
      const Eigen::Vector3f c(u(rng), u(rng), u(rng));
      for (int j = 0; j < 8; ++j) pts.push_back(c + Eigen::Vector3f(u(rng), u(rng), u(rng)) * 0.02f);
    }
    if (trial % 2) std::shuffle(pts.begin() + 12000, pts.end(), rng);
    const VertexRuns runs(pts);
    EXPECT_EQ(runs.size(), (pts.size() + VertexRuns::kRun - 1) / VertexRuns::kRun);
    Intrinsics K;
    K.fx = K.fy = 60;
    K.cx = 39.5;
    K.cy = 29.5;
    K.width = 80;
    K.height = 60;
    for (int view = 0; view < 8; ++view) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Random().normalized();
      Pose pose;
      pose.matrix.block<3, 3>(0, 0) = Eigen::AngleAxisd(1.7 * view, axis).toRotationMatrix();
      pose.matrix.block<3, 1>(0, 3) = Eigen::Vector3d::Random() * 2;
      // Depth: what the full projection sees at 1e9 tolerance, so many points are visible.
      DepthImage depth(80, 60, 0.0f);
      const auto all = projectVisible(pts, pose, K, DepthImage(80, 60, 3.0f), 1e9);
      for (std::size_t k = 0; k < all.size(); k += 2) {
        const Eigen::Vector3d p =
            pose.inverse().matrix.block<3, 3>(0, 0) * pts[all.vertices[k]].cast<double>() +
            pose.inverse().matrix.block<3, 1>(0, 3);
        depth.data()[all.pixels[k]] = static_cast<float>(p.z());
      }
      for (double tol : {0.05, 0.5}) {
        const auto want = projectVisible(pts, pose, K, depth, tol);
        const auto got = projectVisible(pts, runs, pose, K, depth, tol);
        EXPECT_EQ(got.vertices, want.vertices) << trial << " " << view;
        EXPECT_EQ(got.pixels, want.pixels);
      }
    }
  }
  EXPECT_THROW(projectVisible(std::vector<Eigen::Vector3f>(3), VertexRuns(std::vector<Eigen::Vector3f>(2)),
                              Pose::identity(), Intrinsics{}, DepthImage(4, 4, 1.0f), 0.1),
               std::invalid_argument);
}

}  // namespace
}  // namespace og
