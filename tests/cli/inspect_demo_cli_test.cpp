#include <gtest/gtest.h>

#include "testing.hpp"

namespace og {
namespace {

using testing::runCli;

TEST(InspectCli, MissingFileIsExitTwoNamingIt) {
  testing::TempDir dir;
  const auto r = runCli({"inspect", (dir / "none.ogx").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.ogx"), std::string::npos) << r.err;
}

TEST(InspectCli, NotAnOgxFileIsExitTwo) {
  testing::TempDir dir;
  testing::writeFileBytes(dir / "bad.ogx", "this is not an octree graph file at all............"
                                           "..........................................");
  const auto r = runCli({"inspect", (dir / "bad.ogx").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.ogx"), std::string::npos) << r.err;
}

// The demo runs synth → build → eval → query → plan; inspect reads the graph it built.
TEST(DemoCli, RunsThePipelineAndWritesAGraphThatInspectReads) {
  testing::TempDir dir;
  const auto demo = runCli({"demo", "--data", testing::dataDir().string(), "--out",
                            dir.path().string(), "--frames", "60"});
  ASSERT_EQ(demo.exit_code, 0) << demo.err;
  for (const char* step : {"1. Synthetic scan", "2. Build", "3. Evaluation", "AP50", "mIoU",
                           "4. Text queries", "→ node", "5. Path to", "Done in"})
    EXPECT_NE(demo.out.find(step), std::string::npos) << step << "\n" << demo.out;
  const auto ogx = dir / "build/scene.ogx";
  const auto text = runCli({"inspect", ogx.string(), "--edges"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find(" nodes, "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("storage  total"), std::string::npos);
  for (const char* f : {"build/instances.npz", "build/report.json", "build/pred/synth_small_s1.txt"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
}

}  // namespace
}  // namespace og
