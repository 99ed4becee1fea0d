// octree-graph info: good folder, missing folder, unknown layout, truncated PNG.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../io/dataset_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

using ::testing::HasSubstr;
using namespace fixtures;

TEST(InfoCli, DescribesAScanNetFolder) {
  testing::TempDir dir;
  writeScanNet(dir / "scan", 4);
  const auto r = testing::runCli({"info", (dir / "scan").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("scannet"));
  EXPECT_THAT(r.out, HasSubstr("frames       4"));
  EXPECT_THAT(r.out, HasSubstr("8 × 6"));
  EXPECT_THAT(r.out, HasSubstr("0.300 m"));  // camera steps of 0.1 m
  EXPECT_THAT(r.out, HasSubstr("consecutive frames 10.0 cm and 0.0° apart (median): `build --stride auto` picks stride 1"));
  EXPECT_THAT(r.out, HasSubstr("fused from depth"));
  EXPECT_THAT(r.out, HasSubstr("ground truth none"));
}

TEST(InfoCli, JsonWithStride) {
  testing::TempDir dir;
  writeScanNet(dir / "scan", 5);
  const auto r = testing::runCli({"info", (dir / "scan").string(), "--stride", "2", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "scannet");
  EXPECT_EQ(j["frames"], 3);
  EXPECT_EQ(j["width"], 8);
  EXPECT_EQ(j["height"], 6);
  EXPECT_EQ(j["intrinsics"]["fx"], 4.0);
  EXPECT_EQ(j["depth_scale"], 1000.0);
  EXPECT_NEAR(j["trajectory"]["length"].get<double>(), 0.4, 1e-9);
  EXPECT_NEAR(j["trajectory"]["max"][0].get<double>(), 0.4, 1e-9);
  EXPECT_NEAR(j["trajectory"]["spacing"]["translation_m"].get<double>(), 0.2, 1e-9);  // of the strided frames
  EXPECT_EQ(j["trajectory"]["spacing"]["pairs"], 2);
  EXPECT_EQ(j["auto_stride"], 1);
  EXPECT_EQ(j["scene_cloud"]["source"], "fused");
  EXPECT_GT(j["scene_cloud"]["points"].get<int>(), 0);
  EXPECT_TRUE(j["ground_truth"].is_null());

  const auto nofuse = testing::runCli({"info", (dir / "scan").string(), "--json", "--no-fuse"});
  ASSERT_EQ(nofuse.exit_code, 0) << nofuse.err;
  EXPECT_EQ(nlohmann::json::parse(nofuse.out)["scene_cloud"]["source"], "none");
}

TEST(InfoCli, MissingFolderExitsTwo) {
  testing::TempDir dir;
  const auto r = testing::runCli({"info", (dir / "absent").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr((dir / "absent").string()));
  EXPECT_THAT(r.err, HasSubstr("no such folder"));
  EXPECT_TRUE(r.out.empty());
}

TEST(InfoCli, UnknownLayoutExitsTwo) {
  testing::TempDir dir;
  writeText(dir / "notes.txt", "hello");
  const auto r = testing::runCli({"info", dir.path().string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("no supported dataset layout"));
  EXPECT_THAT(r.err, HasSubstr("manifest.json"));
}

TEST(InfoCli, TruncatedDepthPngExitsTwoNamingTheFile) {
  testing::TempDir dir;
  writeScanNet(dir / "scan", 3);
  const fs::path depth = dir / "scan" / "depth" / "1.png";
  const std::string bytes = testing::readFileBytes(depth);
  testing::writeFileBytes(depth, bytes.substr(0, bytes.size() - 20));
  const auto r = testing::runCli({"info", (dir / "scan").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr(depth.string()));
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
}  // namespace og
