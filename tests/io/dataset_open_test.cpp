// openDataset: detection, options (stride, size, depth scale, scene cloud), frame errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dataset_fixtures.hpp"
#include "og/core/error.hpp"
#include "og/io/dataset.hpp"
#include "og/io/ply.hpp"
#include "testing.hpp"

namespace og {
namespace {

using ::testing::HasSubstr;
using namespace fixtures;

TEST(DatasetOpen, MissingFolderIsAnInputError) {
  testing::TempDir dir;
  const auto missing = dir / "nope";
  const std::string msg = testing::inputErrorOf([&] { openDataset(missing); });
  EXPECT_THAT(msg, HasSubstr(missing.string()));
  EXPECT_THAT(msg, HasSubstr("no such folder"));
}

TEST(DatasetOpen, UnknownLayoutNamesFolderAndWhatWasLookedFor) {
  testing::TempDir dir;
  writeText(dir / "readme.txt", "nothing here");
  EXPECT_EQ(detectDatasetFormat(dir.path()), "");
  const std::string msg = testing::inputErrorOf([&] { openDataset(dir.path()); });
  EXPECT_THAT(msg, HasSubstr(dir.path().string()));
  EXPECT_THAT(msg, HasSubstr("no supported dataset layout"));
  for (const auto& name : datasetFormats()) EXPECT_THAT(msg, HasSubstr(name));
  EXPECT_THAT(msg, HasSubstr("trajectory.log"));
}

TEST(DatasetOpen, FormatsInDetectionOrder) {
  EXPECT_EQ(datasetFormats(),
            (std::vector<std::string>{"manifest", "scannet", "replica", "tum", "redwood", "hm3d"}));
}

TEST(DatasetOpen, ForcedFormatMustBeKnown) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 2);
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path(), {.format = "kinect"}); }),
              HasSubstr("unknown dataset format 'kinect'"));
  EXPECT_EQ(openDataset(dir.path(), {.format = "scannet"})->format(), "scannet");
}

TEST(DatasetOpen, BadOptionsAreInputErrors) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 2);
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path(), {.stride = 0}); }), HasSubstr("stride"));
  DatasetOptions o;
  o.depth_scale = -1.0;
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path(), o); }), HasSubstr("depth scale"));
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path(), {.width = -4}); }), HasSubstr("width"));
}

TEST(DatasetOpen, StrideKeepsEveryNthFrame) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 5);
  auto ds = openDataset(dir.path(), {.stride = 2});
  ASSERT_EQ(ds->frameCount(), 3u);
  EXPECT_EQ(ds->frame(0).id, "0");
  EXPECT_EQ(ds->frame(1).id, "2");
  const Frame f = ds->frame(2);
  EXPECT_EQ(f.id, "4");
  EXPECT_EQ(f.index, 2u);
  EXPECT_DOUBLE_EQ(f.pose.translation().x(), 0.4);
  EXPECT_FLOAT_EQ(f.depth(3, 3), 1.4f);
  EXPECT_THROW(ds->frame(3), std::out_of_range);
  EXPECT_THROW(ds->pose(3), std::out_of_range);
}

TEST(DatasetOpen, TargetSizeScalesKAndResizesImages) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 1);
  // Depth with a distinct value per pixel, to check nearest-neighbour resizing.
  writeDepthPng(dir / "depth" / "0.png", [](int x, int y) { return 1000 + 10 * y + x; });
  auto ds = openDataset(dir.path(), {.width = 4, .height = 3});
  const Intrinsics k = ds->intrinsics();
  EXPECT_EQ(k.width, 4);
  EXPECT_EQ(k.height, 3);
  EXPECT_DOUBLE_EQ(k.fx, 2.0);
  EXPECT_DOUBLE_EQ(k.fy, 2.0);
  EXPECT_DOUBLE_EQ(k.cx, 1.75);
  EXPECT_DOUBLE_EQ(k.cy, 1.25);
  const Frame f = ds->frame(0);
  EXPECT_EQ(f.K.fx, k.fx);
  ASSERT_EQ(f.depth.width(), 4);
  ASSERT_EQ(f.depth.height(), 3);
  ASSERT_EQ(f.color.width(), 4);
  ASSERT_EQ(f.color.height(), 3);
  // Nearest: target (x, y) takes source (2x, 2y).
  EXPECT_FLOAT_EQ(f.depth(1, 2), (1000 + 10 * 4 + 2) / 1000.0f);
  // Bilinear 2× down of a linear ramp: the mean of the 2×2 block, red = 10·(2x + 0.5).
  EXPECT_EQ(f.color(1, 0).r, 25);

  // Only a width: the height follows the aspect ratio.
  auto half = openDataset(dir.path(), {.width = 16});
  EXPECT_EQ(half->intrinsics().height, 12);
  EXPECT_DOUBLE_EQ(half->intrinsics().fx, 8.0);
}

TEST(DatasetOpen, ColourIsResizedToTheDepthSize) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 1);
  writeColorPng(dir / "color" / "0.png", 7, 16, 12);  // colour twice the depth size
  auto ds = openDataset(dir.path());
  EXPECT_EQ(ds->intrinsics().width, kW);
  const Frame f = ds->frame(0);
  EXPECT_EQ(f.color.width(), kW);
  EXPECT_EQ(f.color.height(), kH);
  EXPECT_EQ(f.color(0, 0).b, 7);
  EXPECT_DOUBLE_EQ(f.K.fx, 4.0);
}

TEST(DatasetOpen, DepthScaleOverride) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 1);
  DatasetOptions o;
  o.depth_scale = 500.0;
  auto ds = openDataset(dir.path(), o);
  EXPECT_EQ(ds->depthScale(), 500.0);
  EXPECT_FLOAT_EQ(ds->frame(0).depth(0, 0), 2.0f);
}

TEST(DatasetOpen, MismatchedCountsNameTheFolderAndBothCounts) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 3);
  fs::remove(dir / "depth" / "2.png");
  const std::string msg = testing::inputErrorOf([&] { openDataset(dir.path()); });
  EXPECT_THAT(msg, HasSubstr(dir.path().string()));
  EXPECT_THAT(msg, HasSubstr("3 colour images"));
  EXPECT_THAT(msg, HasSubstr("2 depth images"));
}

TEST(DatasetOpen, MissingOrTruncatedImageInAFrameNamesTheFile) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 3);
  auto ds = openDataset(dir.path());
  const fs::path depth = dir / "depth" / "1.png";
  const std::string bytes = testing::readFileBytes(depth);
  testing::writeFileBytes(depth, bytes.substr(0, bytes.size() / 2));
  EXPECT_NO_THROW(ds->frame(0));
  EXPECT_THAT(testing::inputErrorOf([&] { ds->frame(1); }), HasSubstr(depth.string()));
  fs::remove(dir / "color" / "2.png");
  EXPECT_THAT(testing::inputErrorOf([&] { ds->frame(2); }), HasSubstr((dir / "color" / "2.png").string()));
}

TEST(DatasetOpen, DepthOfAnotherSizeIsAnError) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 2);
  writeFlatDepth(dir / "depth" / "1.png", 1000, 4, 3);
  auto ds = openDataset(dir.path());
  const std::string msg = testing::inputErrorOf([&] { ds->frame(1); });
  EXPECT_THAT(msg, HasSubstr("1.png"));
  EXPECT_THAT(msg, HasSubstr("4×3"));
}

TEST(DatasetOpen, SceneCloudOverrideIsUsed) {
  testing::TempDir dir;
  writeScanNet(dir / "scan", 2);
  PlyMesh mesh;
  mesh.cloud.positions = {{0, 0, 0}, {1, 2, 3}, {4, 5, 6}};
  writePly(dir / "cloud.ply", mesh);
  auto fused = openDataset(dir / "scan");
  EXPECT_FALSE(fused->hasSceneCloud());
  EXPECT_TRUE(fused->sceneCloudFile().empty());
  auto ds = openDataset(dir / "scan", {.scene_cloud = dir / "cloud.ply"});
  EXPECT_TRUE(ds->hasSceneCloud());
  EXPECT_EQ(ds->sceneCloudFile(), dir / "cloud.ply");
  ASSERT_EQ(ds->sceneCloud().size(), 3u);
  EXPECT_EQ(ds->sceneCloud().positions[1], Eigen::Vector3f(1, 2, 3));
  EXPECT_FALSE(ds->groundTruth().has_value());
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir / "scan", {.scene_cloud = dir / "missing.ply"}); }),
              HasSubstr("missing.ply"));
}

}  // namespace
}  // namespace og
