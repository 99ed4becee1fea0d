// chooseFrameStride and frameSpacing: analytic camera paths and the real 30 fps sequence.
#include "og/io/frame_stride.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "og/core/config.hpp"
#include "og/io/array_dataset.hpp"
#include "testing.hpp"

namespace og {
namespace {

/// n frames of 4×4 depth; frame i at (step·i, 0, 0), turned turn_deg·i about the vertical axis.
std::unique_ptr<Dataset> path(int n, double step, double turn_deg, int stride = 1) {
  ArrayScan s;
  s.K = Intrinsics{.fx = 2, .fy = 2, .cx = 1.5, .cy = 1.5, .width = 4, .height = 4};
  for (int i = 0; i < n; ++i) {
    s.depth.emplace_back(4, 4, 1.0f);
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(turn_deg * i * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    m(0, 3) = step * i;
    s.poses.push_back(Pose::fromMatrix(m));
  }
  return makeArrayDataset(std::move(s), {.stride = stride});
}

TEST(FrameStride, TheLargestStrideWithinBothLimits) {
  // 2 cm a frame: five frames are 10 cm apart, within 15 cm: the official 5.
  StrideChoice c = chooseFrameStride(*path(30, 0.02, 0.0));
  EXPECT_EQ(c.stride, 5);
  EXPECT_NEAR(c.per_frame.translation, 0.02, 1e-9);
  EXPECT_NEAR(c.spacing.translation, 0.10, 1e-9);
  EXPECT_EQ(c.per_frame.pairs, 29u);
  EXPECT_EQ(c.spacing.pairs, 25u);
  // 4 cm: 3 frames are 12 cm, 4 are 16 cm.
  EXPECT_EQ(chooseFrameStride(*path(30, 0.04, 0.0)).stride, 3);
  // 3° a frame standing still: 3 frames turn 9°, 4 turn 12° (the 10° limit).
  c = chooseFrameStride(*path(30, 0.0, 3.0));
  EXPECT_EQ(c.stride, 3);
  EXPECT_NEAR(c.spacing.rotation_deg, 9.0, 1e-6);
  // The tighter of the two decides: 1 cm and 4° a frame → 2 (8°, 2 cm).
  EXPECT_EQ(chooseFrameStride(*path(30, 0.01, 4.0)).stride, 2);
  // Frames already further apart than the limits are all kept.
  c = chooseFrameStride(*path(30, 0.20, 0.0));
  EXPECT_EQ(c.stride, 1);
  EXPECT_NEAR(c.spacing.translation, 0.20, 1e-9);
  // Limits of one's own.
  EXPECT_EQ(chooseFrameStride(*path(30, 0.04, 0.0), {.max_stride = 8, .max_translation = 0.3}).stride, 7);
  EXPECT_EQ(chooseFrameStride(*path(30, 0.02, 0.0), {.max_stride = 2}).stride, 2);
}

TEST(FrameStride, NonFinitePosesAreSkippedAndNothingToMeasureGivesTheOfficialValue) {
  ArrayScan s;
  s.K = Intrinsics{.fx = 2, .fy = 2, .cx = 1.5, .cy = 1.5, .width = 4, .height = 4};
  for (int i = 0; i < 12; ++i) {
    s.depth.emplace_back(4, 4, 1.0f);
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m(0, 3) = i % 3 == 1 ? std::numeric_limits<double>::quiet_NaN() : 0.3 * i;  // 30 cm a frame
    s.poses.push_back(Pose::fromMatrix(m));
  }
  const auto ds = makeArrayDataset(std::move(s));
  const FrameSpacing f = frameSpacing(*ds, 1);
  EXPECT_EQ(f.pairs, 3u);  // (2,3), (5,6), (8,9)
  EXPECT_NEAR(f.translation, 0.3, 1e-9);
  EXPECT_EQ(chooseFrameStride(*ds).stride, 1);
  EXPECT_EQ(chooseFrameStride(*path(1, 0.0, 0.0)).stride, 5);
  EXPECT_EQ(chooseFrameStride(*path(1, 0.0, 0.0)).per_frame.pairs, 0u);
  EXPECT_THROW(frameSpacing(*ds, 0), ConfigError);
  EXPECT_THROW(chooseFrameStride(*ds, {.max_stride = 0}), ConfigError);
  EXPECT_THROW(chooseFrameStride(*ds, {.max_rotation_deg = 0.0}), ConfigError);
}

TEST(FrameStride, HandHeldThirtyFpsVideoKeepsTheOfficialStride) {
  OG_REQUIRE_DATA("livingroom1-micro");
  const auto ds = openDataset(testing::dataDir() / "livingroom1-micro");
  const StrideChoice c = chooseFrameStride(*ds);
  EXPECT_EQ(c.stride, 5);
  EXPECT_NEAR(c.per_frame.translation, 0.0177, 0.0005);  // 1.8 cm and 0.66° a frame
  EXPECT_NEAR(c.per_frame.rotation_deg, 0.661, 0.005);
  EXPECT_NEAR(c.spacing.translation, 0.0869, 0.0005);
  EXPECT_EQ(c.per_frame.pairs, 210u);
}

}  // namespace
}  // namespace og
