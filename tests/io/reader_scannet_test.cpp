// ScanNet SensReader exports: frames, poses/ variant, scene mesh and ground truth.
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

TEST(ScanNetReader, FramesDepthMetresKAndPoses) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 3, /*jpeg=*/true);
  writeText(dir / "pose" / "2.txt", matrixText(poseMatrix(0.5, Eigen::Vector3d(1, 2, 3))));
  writeText(dir / "intrinsic" / "intrinsic_depth.txt",
            "4.5 0 3.25 0\n0 4.25 2.75 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_EQ(detectDatasetFormat(dir.path()), "scannet");
  auto ds = openDataset(dir.path());
  EXPECT_EQ(ds->format(), "scannet");
  EXPECT_EQ(ds->path(), dir.path());
  ASSERT_EQ(ds->frameCount(), 3u);
  EXPECT_EQ(ds->depthScale(), 1000.0);
  const Intrinsics k = ds->intrinsics();
  EXPECT_EQ(k.fx, 4.5);
  EXPECT_EQ(k.fy, 4.25);
  EXPECT_EQ(k.cx, 3.25);
  EXPECT_EQ(k.cy, 2.75);
  EXPECT_EQ(k.width, kW);
  EXPECT_EQ(k.height, kH);

  const Frame f = ds->frame(2);
  EXPECT_EQ(f.id, "2");
  EXPECT_FLOAT_EQ(f.depth(5, 4), 1.2f);
  EXPECT_TRUE(f.pose.matrix.isApprox(poseMatrix(0.5, Eigen::Vector3d(1, 2, 3)), 1e-15));
  EXPECT_TRUE(ds->pose(2).matrix.isApprox(f.pose.matrix, 0));
  // JPEG keeps a smooth ramp within a few levels.
  EXPECT_NEAR(f.color(3, 2).r, 30, 4);
  EXPECT_NEAR(f.color(3, 2).g, 20, 4);
  EXPECT_FALSE(ds->hasSceneCloud());
  EXPECT_FALSE(ds->groundTruth().has_value());
}

TEST(ScanNetReader, FramesSortNumerically) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 12);
  auto ds = openDataset(dir.path());
  ASSERT_EQ(ds->frameCount(), 12u);
  EXPECT_EQ(ds->frame(2).id, "2");
  EXPECT_EQ(ds->frame(10).id, "10");
  EXPECT_NEAR(ds->pose(10).translation().x(), 1.0, 1e-12);
}

TEST(ScanNetReader, PosesFolderVariant) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 2);
  fs::create_directories(dir / "poses");
  for (int i = 0; i < 2; ++i)
    fs::rename(dir / "pose" / (std::to_string(i) + ".txt"),
               dir / "poses" / fmt::format("{:04d}-pose.txt", i));
  fs::remove(dir / "pose");
  auto ds = openDataset(dir.path());
  EXPECT_EQ(ds->format(), "scannet");
  ASSERT_EQ(ds->frameCount(), 2u);
  EXPECT_NEAR(ds->pose(1).translation().x(), 0.1, 1e-15);
}

TEST(ScanNetReader, InfinitePoseFilesAreKeptAndReported) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 2);
  writeText(dir / "pose" / "1.txt",
            "-inf -inf -inf -inf\n-inf -inf -inf -inf\n"
            "-inf -inf -inf -inf\n-inf -inf -inf -inf\n");
  auto ds = openDataset(dir.path());
  ASSERT_EQ(ds->frameCount(), 2u);
  EXPECT_TRUE(ds->pose(0).isFinite());
  EXPECT_FALSE(ds->pose(1).isFinite());
  EXPECT_FALSE(ds->frame(1).pose.isFinite());
}

TEST(ScanNetReader, BadFilesAreNamed) {
  testing::TempDir dir;
  writeScanNet(dir.path(), 2);
  writeText(dir / "pose" / "1.txt", "1 0 0\n0 1 0\n");
  try {
    openDataset(dir.path());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("1.txt"));
    EXPECT_THAT(e.what(), HasSubstr("16 numbers"));
  }
  writeScanNet(dir.path(), 2);
  writeText(dir / "pose" / "1.txt", "1 0 0 x\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_THROW(openDataset(dir.path()), InputError);
  writeScanNet(dir.path(), 2);
  fs::remove(dir / "intrinsic" / "intrinsic_depth.txt");
  try {
    openDataset(dir.path());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("intrinsic_depth.txt"));
  }
  writeScanNet(dir.path(), 2);
  fs::remove(dir / "pose" / "1.txt");
  try {
    openDataset(dir.path());
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("2 colour images"));
    EXPECT_THAT(e.what(), HasSubstr("1 pose files"));
  }
}

/// Mesh of 6 vertices; segments: vertices {0,1} → 10, {2,3} → 11, {4} → 12, {5} → 13.
void writeSceneWithGroundTruth(const fs::path& scan, const std::string& scene, bool tsv) {
  writeScanNet(scan, 2);
  PlyMesh mesh;
  for (int i = 0; i < 6; ++i) mesh.cloud.positions.emplace_back(static_cast<float>(i), 0.f, 0.f);
  mesh.cloud.colors.assign(6, Rgb8{1, 2, 3});
  writePly(scan / (scene + "_vh_clean_2.ply"), mesh);
  writeText(scan / (scene + "_vh_clean_2.0.010000.segs.json"),
            R"({"sceneId": ")" + scene + R"(", "segIndices": [10, 10, 11, 11, 12, 13]})");
  writeText(scan / (scene + ".aggregation.json"), R"({"sceneId": ")" + scene + R"(", "segGroups": [
              {"id": 0, "objectId": 0, "segments": [10], "label": "office chair"},
              {"id": 1, "objectId": 1, "segments": [11, 99], "label": "books"},
              {"id": 2, "objectId": 2, "segments": [13], "label": "office chair"}]})");
  if (tsv)
    writeText(scan.parent_path() / "scannetv2-labels.combined.tsv",
              "id\traw_category\tcategory\tcount\tnyu40id\tnyu40class\n"
              "2\tchair\tchair\t10\t5\tchair\n"
              "22\tbooks\tbook\t5\t23\tbooks\n"
              "22\tbook\tbook\t5\t23\tbooks\n"
              "40\toffice chair\toffice chair\t3\t5\tchair\n");
}

TEST(ScanNetReader, GroundTruthWithLabelsTable) {
  testing::TempDir dir;
  const fs::path scan = dir / "scene0001_00";
  writeSceneWithGroundTruth(scan, "scene0001_00", true);
  auto ds = openDataset(scan);
  EXPECT_TRUE(ds->hasSceneCloud());
  EXPECT_EQ(ds->sceneCloudFile(), scan / "scene0001_00_vh_clean_2.ply");
  EXPECT_EQ(ds->sceneCloud().size(), 6u);
  const auto gt = ds->groundTruth();
  ASSERT_TRUE(gt.has_value());
  EXPECT_EQ(gt->instance, (std::vector<std::uint32_t>{1, 1, 2, 2, 0, 3}));
  EXPECT_EQ(gt->semantic, (std::vector<std::uint32_t>{40, 40, 22, 22, 0, 40}));
  ASSERT_EQ(gt->classes.size(), 2u);
  EXPECT_EQ(gt->classes[0].id, 22u);
  EXPECT_EQ(gt->classes[0].name, "book");  // the `category` column
  EXPECT_EQ(gt->classes[1].id, 40u);
  EXPECT_EQ(gt->classes[1].name, "office chair");
}

TEST(ScanNetReader, GroundTruthWithoutTableNumbersSortedLabels) {
  testing::TempDir dir;
  const fs::path scan = dir / "myscan";
  writeSceneWithGroundTruth(scan, "scene0002_00", false);  // mesh not named after the folder
  auto ds = openDataset(scan);
  EXPECT_EQ(ds->sceneCloudFile(), scan / "scene0002_00_vh_clean_2.ply");
  const auto gt = ds->groundTruth();
  ASSERT_TRUE(gt.has_value());
  EXPECT_EQ(gt->semantic, (std::vector<std::uint32_t>{2, 2, 1, 1, 0, 2}));
  ASSERT_EQ(gt->classes.size(), 2u);
  EXPECT_EQ(gt->classes[0].name, "books");
  EXPECT_EQ(gt->classes[1].name, "office chair");
  EXPECT_EQ(gt->classes[1].id, 2u);
}

TEST(ScanNetReader, SegmentsOfAnotherMeshAreAnError) {
  testing::TempDir dir;
  const fs::path scan = dir / "scene0003_00";
  writeSceneWithGroundTruth(scan, "scene0003_00", false);
  writeText(scan / "scene0003_00_vh_clean_2.0.010000.segs.json", R"({"segIndices": [1, 2, 3]})");
  auto ds = openDataset(scan);
  try {
    ds->groundTruth();
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("segs.json"));
    EXPECT_THAT(e.what(), HasSubstr("3 segment indices"));
    EXPECT_THAT(e.what(), HasSubstr("6 vertices"));
  }
}


// The reader and eval planning's dense baseline pick the same mesh.
TEST(ScanNetReader, SceneMeshIsNamedAfterTheFolderElseTheOnlyOne) {
  testing::TempDir dir;
  const std::filesystem::path scan = dir / "scene0005_00";
  std::filesystem::create_directories(scan);
  EXPECT_EQ(scanNetSceneMesh(scan), std::filesystem::path{});
  testing::writeFileBytes(scan / "other_vh_clean_2.ply", "x");
  EXPECT_EQ(scanNetSceneMesh(scan), scan / "other_vh_clean_2.ply");
  testing::writeFileBytes(scan / "third_vh_clean_2.ply", "x");
  EXPECT_EQ(testing::inputErrorOf([&] { scanNetSceneMesh(scan); }),
            scan.string() + ": 2 *_vh_clean_2.ply meshes and none is named after the folder "
                            "(scene0005_00_vh_clean_2.ply)");
  testing::writeFileBytes(scan / "scene0005_00_vh_clean_2.ply", "x");
  EXPECT_EQ(scanNetSceneMesh(scan / ""), scan / "" / "scene0005_00_vh_clean_2.ply");  // a trailing slash too
}

}  // namespace
}  // namespace og
