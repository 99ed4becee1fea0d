#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "og/graph/export.hpp"
#include "og/graph/ogx.hpp"
#include "testing.hpp"

namespace og {
namespace {

namespace fs = std::filesystem;
using testing::runCli;

// Two box-surface objects (a lamp on a table), saved as .ogx.
OctreeGraph smallGraph() {
  auto surface = [](const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i <= 10; ++i)
      for (int j = 0; j <= 10; ++j) {
        const float u = float(i) / 10, v = float(j) / 10;
        const Eigen::Vector3f e = hi - lo;
        for (int side = 0; side < 2; ++side) {
          pts.emplace_back(lo.x() + u * e.x(), lo.y() + v * e.y(), side ? hi.z() : lo.z());
          pts.emplace_back(lo.x() + u * e.x(), side ? hi.y() : lo.y(), lo.z() + v * e.z());
          pts.emplace_back(side ? hi.x() : lo.x(), lo.y() + u * e.y(), lo.z() + v * e.z());
        }
      }
    return pts;
  };
  NodeInput table, lamp;
  table.label = "table";
  table.points = surface({0, 0, 0}, {1.2f, 0.8f, 0.75f});
  lamp.label = "lamp";
  lamp.points = surface({0.5f, 0.3f, 0.75f}, {0.7f, 0.5f, 1.2f});
  GraphConfig config;
  config.octree.max_depth = 3;
  return buildOctreeGraph({table, lamp}, config);
}

TEST(ExportCli, WritesTheSameFilesAsTheLibrary) {
  testing::TempDir dir;
  const OctreeGraph g = smallGraph();
  saveOgx(g, dir / "scene.ogx");
  const auto r = runCli({"export", (dir / "scene.ogx").string(), "--glb",
                         (dir / "scene.glb").string(), "--ply", (dir / "scene.ply").string(),
                         "--json", (dir / "scene.json").string(), "--leaves"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t leaves = g.nodes[0].octree.leafCount() + g.nodes[1].octree.leafCount();
  EXPECT_NE(r.out.find(std::to_string(leaves) + " leaf boxes of 2 nodes"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("scene.glb"), std::string::npos);
  // The .ogx round trip is exact, so the CLI's files equal the library's for the graph.
  const auto glb = leafBoxesGlb(g);
  EXPECT_EQ(testing::readFileBytes(dir / "scene.glb"), std::string(glb.begin(), glb.end()));
  writeLeafBoxesPly(g, dir / "lib.ply");
  EXPECT_EQ(testing::readFileBytes(dir / "scene.ply"), testing::readFileBytes(dir / "lib.ply"));
  writeGraphJson(g, dir / "lib.json", {.leaves = true});
  EXPECT_EQ(testing::readFileBytes(dir / "scene.json"), testing::readFileBytes(dir / "lib.json"));
  EXPECT_NE(testing::readFileBytes(dir / "scene.json").find("\"leaves\""), std::string::npos);
}

TEST(ExportCli, QuietPrintsNothing) {
  testing::TempDir dir;
  saveOgx(smallGraph(), dir / "scene.ogx");
  const auto r = runCli({"export", "-q", (dir / "scene.ogx").string(), "--glb",
                         (dir / "a.glb").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_TRUE(fs::exists(dir / "a.glb"));
}

TEST(ExportCli, NoOutputIsExitTwo) {
  testing::TempDir dir;
  saveOgx(smallGraph(), dir / "scene.ogx");
  const auto r = runCli({"export", (dir / "scene.ogx").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--glb"), std::string::npos) << r.err;
}

TEST(ExportCli, BadInputLeavesNoFiles) {
  testing::TempDir dir;
  // Not an .ogx file.
  testing::writeFileBytes(dir / "bad.ogx", std::string(200, 'x'));
  auto r = runCli({"export", (dir / "bad.ogx").string(), "--glb", (dir / "out.glb").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.ogx"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.glb"));
  // A missing output folder for one output: none is written.
  saveOgx(smallGraph(), dir / "scene.ogx");
  r = runCli({"export", (dir / "scene.ogx").string(), "--glb", (dir / "out.glb").string(),
              "--json", (dir / "none" / "out.json").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("output folder does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.glb"));
  // The same path twice.
  r = runCli({"export", (dir / "scene.ogx").string(), "--glb", (dir / "x").string(), "--ply",
              (dir / "x").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir / "x"));
  // Missing input.
  r = runCli({"export", (dir / "none.ogx").string(), "--ply", (dir / "out.ply").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.ogx"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.ply"));
}

TEST(ExportCli, HelpNamesTheFormats) {
  const auto r = runCli({"export", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--glb", "--ply", "--json", "--leaves", "glTF 2.0"})
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
}

}  // namespace
}  // namespace og
