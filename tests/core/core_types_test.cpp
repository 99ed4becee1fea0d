#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <limits>

#include "og/core/camera.hpp"
#include "og/core/feature_matrix.hpp"
#include "og/core/image.hpp"
#include "og/core/point_cloud.hpp"
#include "og/core/pose.hpp"
#include "og/core/resources.hpp"

namespace og {
namespace {

TEST(Intrinsics, ScalesMultiplicatively) {
  const Intrinsics k{1170.0, 1170.0, 647.75, 483.75, 1296, 968};
  const Intrinsics s = k.scaledTo(640, 480);
  EXPECT_DOUBLE_EQ(s.fx, 1170.0 * 640 / 1296);
  EXPECT_DOUBLE_EQ(s.fy, 1170.0 * 480 / 968);
  EXPECT_DOUBLE_EQ(s.cx, 647.75 * 640 / 1296);
  EXPECT_DOUBLE_EQ(s.cy, 483.75 * 480 / 968);
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 480);
}

TEST(Intrinsics, ProjectInvertsUnproject) {
  const Intrinsics k = primeSenseIntrinsics();
  const Eigen::Vector3d p = k.unproject(100.0, 200.0, 2.5);
  const Eigen::Vector2d uv = k.project(p);
  EXPECT_NEAR(uv.x(), 100.0, 1e-12);
  EXPECT_NEAR(uv.y(), 200.0, 1e-12);
  EXPECT_NEAR(p.z(), 2.5, 1e-12);
  EXPECT_TRUE(k.valid());
  EXPECT_FALSE(Intrinsics{}.valid());
}

TEST(Pose, InverseAndFiniteness) {
  const Pose p = Pose::fromQuaternion(std::cos(0.3), 0, 0, std::sin(0.3), {1, 2, 3});
  const Eigen::Vector3d x(0.5, -1, 2);
  EXPECT_TRUE((p.inverse().toWorld(p.toWorld(x)) - x).norm() < 1e-12);
  EXPECT_TRUE(p.isFinite());
  Pose bad = p;
  bad.matrix(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bad.isFinite());
  Pose not_rigid = p;
  not_rigid.matrix(3, 0) = 1;
  EXPECT_FALSE(not_rigid.isFinite());
}

TEST(Image, ResizeNearestPicksSourcePixels) {
  Image<std::uint16_t> src(4, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) src(x, y) = static_cast<std::uint16_t>(10 * y + x);
  const auto half = resizeNearest(src, 2, 1);
  EXPECT_EQ(half(0, 0), 0);
  EXPECT_EQ(half(1, 0), 2);
  const auto dbl = resizeNearest(src, 8, 4);
  EXPECT_EQ(dbl(7, 3), 13);
}

TEST(Image, ResizeBilinearKeepsConstantsAndAverages) {
  ColorImage src(2, 1);
  src(0, 0) = {0, 0, 0};
  src(1, 0) = {200, 100, 50};
  const auto one = resizeBilinear(src, 1, 1);
  EXPECT_EQ(one(0, 0), (Rgb8{100, 50, 25}));
  ColorImage flat(5, 3, Rgb8{7, 8, 9});
  const auto big = resizeBilinear(flat, 11, 7);
  for (auto p : big.pixels()) EXPECT_EQ(p, (Rgb8{7, 8, 9}));
}

TEST(FeatureMatrix, NormaliseAndCosine) {
  FeatureMatrix f;
  f.appendRow(std::vector<float>{3, 4});
  f.appendRow(std::vector<float>{0, 0});
  f.appendRow(std::vector<float>{-4, 3});
  EXPECT_THROW(f.appendRow(std::vector<float>{1, 2, 3}), std::invalid_argument);
  f.normalizeRows();
  EXPECT_FLOAT_EQ(f.row(0)[0], 0.6f);
  EXPECT_FLOAT_EQ(f.row(1)[0], 0.0f);  // zero rows stay zero
  EXPECT_FLOAT_EQ(cosine(f.row(0), f.row(2)), 0.0f);
  const auto m = f.dotMatrix(f);
  ASSERT_EQ(m.size(), 9u);
  EXPECT_NEAR(m[0], 1.0f, 1e-6);
  EXPECT_NEAR(m[2], 0.0f, 1e-6);
}

TEST(PointCloud, BoundsAndConsistency) {
  PointCloud c;
  EXPECT_TRUE(c.bounds().isEmpty());
  c.positions = {{0, 0, 0}, {1, -2, 3}};
  EXPECT_TRUE(c.bounds().min().isApprox(Eigen::Vector3f(0, -2, 0)));
  EXPECT_TRUE(c.isConsistent());
  c.colors.resize(1);
  EXPECT_FALSE(c.isConsistent());
  c.colors.resize(2);
  c.positions[1].x() = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(c.isConsistent());
}

}  // namespace
}  // namespace og

namespace og {
namespace {

TEST(BoxSurfacePoints, GridOnEveryFace) {
  const Box3f box(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 1, 2));
  const auto pts = boxSurfacePoints(box, 0.5f);
  // Steps per axis: 2, 2, 4. Faces ⟂x and ⟂y: 3 × 5 points each; faces ⟂z: 3 × 3.
  EXPECT_EQ(pts.size(), 2u * 15 + 2u * 15 + 2u * 9);
  for (const auto& p : pts) {
    EXPECT_TRUE(box.contains(p));
    const bool on_face = p.x() == 0 || p.x() == 1 || p.y() == 0 || p.y() == 1 || p.z() == 0 ||
                         p.z() == 2;
    EXPECT_TRUE(on_face) << p.transpose();
  }
  // A flat box still gives its two faces.
  EXPECT_FALSE(boxSurfacePoints(Box3f(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 1, 0)), 0.5f).empty());
}


// The test program itself: data and plugins are looked up beside the running executable.
TEST(RunningProgram, IsThisExecutable) {
  const std::filesystem::path exe = runningProgram();
  ASSERT_FALSE(exe.empty());
  EXPECT_TRUE(exe.is_absolute());
  EXPECT_TRUE(std::filesystem::is_regular_file(exe));
  EXPECT_EQ(exe.filename(), "test_core");
}

}  // namespace
}  // namespace og
