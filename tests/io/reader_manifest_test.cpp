// The generic JSON manifest.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dataset_fixtures.hpp"
#include "og/core/error.hpp"
#include "og/io/dataset.hpp"
#include "og/io/npy.hpp"
#include "og/io/ply.hpp"
#include "testing.hpp"

namespace og {
namespace {

using ::testing::HasSubstr;
using namespace fixtures;

void writeFrames(const fs::path& folder) {
  writeColorPng(folder / "rgb" / "a.png", 1);
  writeFlatDepth(folder / "d" / "a.png", 250);
  writeColorPng(folder / "rgb" / "b.png", 2);
  std::vector<float> depth(kW * kH, 1.5f);
  writeNpy(folder / "d" / "b.npy",
           NpyArray::from<float>(depth, {static_cast<std::size_t>(kH), kW}));
}

const char* kFrames = R"("frames": [
    {"id": "a", "color": "rgb/a.png", "depth": "d/a.png",
     "pose": [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]},
    {"color": "rgb/b.png", "depth": "d/b.npy",
     "pose": [[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 1, 2], [0, 0, 0, 1]]},
    {"id": 7, "color": "rgb/b.png", "depth": "d/a.png", "pose": null}])";

TEST(ManifestReader, FramesIntrinsicsAndPoses) {
  testing::TempDir dir;
  writeFrames(dir.path());
  writeText(dir / "manifest.json", std::string(R"({"version": 1,
    "intrinsics": {"fx": 4, "fy": 5, "cx": 3.5, "cy": 2.5},
    "depth_scale": 500, )") + kFrames + "}");
  EXPECT_EQ(detectDatasetFormat(dir.path()), "manifest");
  auto ds = openDataset(dir.path());
  EXPECT_EQ(ds->format(), "manifest");
  ASSERT_EQ(ds->frameCount(), 3u);
  EXPECT_EQ(ds->depthScale(), 500.0);
  EXPECT_EQ(ds->intrinsics().fy, 5.0);
  EXPECT_EQ(ds->intrinsics().width, kW);

  const Frame a = ds->frame(0);
  EXPECT_EQ(a.id, "a");
  EXPECT_FLOAT_EQ(a.depth(1, 1), 0.5f);
  EXPECT_EQ(a.pose.translation(), Eigen::Vector3d(0.5, 0, 0));
  const Frame b = ds->frame(1);
  EXPECT_EQ(b.id, "1");
  EXPECT_FLOAT_EQ(b.depth(1, 1), 1.5f / 500);  // every depth file is divided by depth_scale
  EXPECT_EQ(b.pose.matrix(1, 0), 1.0);
  EXPECT_EQ(b.pose.matrix(2, 3), 2.0);
  EXPECT_EQ(ds->frame(2).id, "7");
  EXPECT_FALSE(ds->pose(2).isFinite());
  EXPECT_FALSE(ds->hasSceneCloud());

  // The manifest file itself may be given.
  auto direct = openDataset(dir / "manifest.json");
  EXPECT_EQ(direct->frameCount(), 3u);
  EXPECT_EQ(direct->path(), dir.path());
}

TEST(ManifestReader, SceneCloudAndGroundTruth) {
  testing::TempDir dir;
  writeFrames(dir.path());
  PlyMesh mesh;
  mesh.cloud.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  writePly(dir / "scene.ply", mesh);
  const std::vector<std::int32_t> ins{0, 1, 1, 2};
  const std::vector<std::uint16_t> sem{0, 5, 5, 9};
  writeNpy(dir / "ins.npy", NpyArray::from<std::int32_t>(ins, {4}));
  writeNpy(dir / "sem.npy", NpyArray::from<std::uint16_t>(sem, {4}));
  writeText(dir / "classes.tsv", "index\tid\tname\n0\t5\tchair\n1\t9\ttable\n");
  const std::string head = R"({"intrinsics": {"fx": 4, "fy": 4, "cx": 3.5, "cy": 2.5},
    "scene_cloud": "scene.ply", )";
  writeText(dir / "manifest.json", head + R"("ground_truth": {"instance": "ins.npy",
    "semantic": "sem.npy", "classes": "classes.tsv"}, )" +
                                       kFrames + "}");
  auto ds = openDataset(dir.path());
  EXPECT_TRUE(ds->hasSceneCloud());
  EXPECT_EQ(ds->sceneCloud().size(), 4u);
  auto gt = ds->groundTruth();
  ASSERT_TRUE(gt.has_value());
  EXPECT_EQ(gt->instance, (std::vector<std::uint32_t>{0, 1, 1, 2}));
  EXPECT_EQ(gt->semantic, (std::vector<std::uint32_t>{0, 5, 5, 9}));
  ASSERT_EQ(gt->classes.size(), 2u);
  EXPECT_EQ(gt->classes[1].id, 9u);
  EXPECT_EQ(gt->classes[1].name, "table");

  writeText(dir / "manifest.json", head + R"("ground_truth": {"semantic": "sem.npy",
    "classes": [{"id": 5, "name": "chair"}]}, )" +
                                       kFrames + "}");
  gt = openDataset(dir.path())->groundTruth();
  ASSERT_TRUE(gt.has_value());
  EXPECT_EQ(gt->instance, (std::vector<std::uint32_t>(4, 0)));
  EXPECT_EQ(gt->classes.front().name, "chair");

  writeNpy(dir / "sem.npy", NpyArray::from<std::uint16_t>(sem, {2, 2}));
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path())->groundTruth(); }), HasSubstr("sem.npy"));
}

TEST(ManifestReader, UnknownKeysAndBadFields) {
  testing::TempDir dir;
  writeFrames(dir.path());
  const std::string k = R"("intrinsics": {"fx": 4, "fy": 4, "cx": 3.5, "cy": 2.5}, )";
  writeText(dir / "manifest.json", "{" + k + R"("depth_sclae": 1000, )" + kFrames + "}");
  std::string msg = testing::inputErrorOf([&] { openDataset(dir.path()); });
  EXPECT_THAT(msg, HasSubstr("manifest.json"));
  EXPECT_THAT(msg, HasSubstr("unknown key 'depth_sclae'"));

  writeText(dir / "manifest.json",
            "{" + k + R"("frames": [{"color": "rgb/a.png", "depth": "d/a.png", "pose": [1, 2]}]})");
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path()); }), HasSubstr("frames[0].pose"));

  writeText(dir / "manifest.json",
            "{" + k + R"("frames": [{"color": "rgb/a.png", "depth": "d/a.png",
              "pose": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "colour": "x"}]})");
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path()); }), HasSubstr("unknown key 'colour'"));

  writeText(dir / "manifest.json", "{" + k + R"("frames": []})");
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path()); }), HasSubstr("frames"));

  writeText(dir / "manifest.json", R"({"frames": [], )");
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path()); }), HasSubstr("invalid JSON"));

  writeText(dir / "manifest.json", std::string("{") + kFrames + "}");
  EXPECT_THAT(testing::inputErrorOf([&] { openDataset(dir.path()); }), HasSubstr("intrinsics"));

  // A name the file system refuses (over 255 bytes) is bad input naming it, not an escaped
  // std::filesystem_error (found by fuzz_dataset).
  const std::string long_name(300, 'a');
  writeText(dir / "manifest.json", "{" + k + R"("frames": [{"color": "rgb/a.png", "depth": "d/a.png",
              "pose": null}], "scene_cloud": ")" + long_name + R"("})");
  msg = testing::inputErrorOf([&] { openDataset(dir.path()); });
  EXPECT_THAT(msg, HasSubstr(long_name));
  EXPECT_THAT(msg, HasSubstr("File name too long"));
}

}  // namespace
}  // namespace og
