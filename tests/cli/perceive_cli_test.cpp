// octree-graph perceive, and build with a live segmenter (error paths without a CLIP model).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "og/core/config.hpp"
#include "og/io/dataset.hpp"
#include "og/io/image_io.hpp"
#include "og/perception/perception_directory.hpp"
#include "testing.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

using ::testing::HasSubstr;
using testing::runCli;

fs::path livingRoom() { return testing::dataDir() / "livingroom1-micro"; }

TEST(PerceiveCli, WritesPerceptionFilesThePipelineReads) {
  OG_REQUIRE_DATA("livingroom1-micro");
  testing::TempDir dir;
  const auto out = dir / "perception";
  const auto r = runCli({"perceive", livingRoom().string(), "--stride", "100", "--threads", "2",
                         "--out", out.string(), "--overlays", (dir / "overlays").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("3 frames (stride 100)"));
  EXPECT_THAT(r.out, HasSubstr("no features"));

  DatasetOptions options;
  options.stride = 100;
  const auto dataset = openDataset(livingRoom(), options);
  PerceptionDirectory perception(out);
  std::size_t total = 0;
  for (std::size_t i = 0; i < dataset->frameCount(); ++i) {
    const Frame f = dataset->frame(i);
    ASSERT_TRUE(fs::is_regular_file(out / (f.id + ".npz"))) << f.id;
    const FrameDetections d = perception.detect(f);  // checks sizes against the frame
    EXPECT_GE(d.size(), 5u) << f.id;
    EXPECT_EQ(d.scores.size(), d.size());
    EXPECT_TRUE(d.features.empty());
    total += d.size();
    const ColorImage overlay = readColorImage(dir / "overlays" / (f.id + ".png"));
    EXPECT_EQ(overlay.width(), f.color.width());
    EXPECT_EQ(overlay.height(), f.color.height());
  }
  const nlohmann::json info = loadJsonFile(out / "perception.json");
  EXPECT_EQ(info["frames"], 3);
  EXPECT_EQ(info["detections"], total);
  EXPECT_EQ(info["metadata"]["segmenter_config"]["downsample"], 2);

  // The format checker agrees.
  const auto check = runCli({"perception-info", out.string(), "--width", "640", "--height", "480"});
  EXPECT_EQ(check.exit_code, 0) << check.err;
  EXPECT_THAT(check.out, HasSubstr("3 file(s) valid"));
}

TEST(PerceiveCli, SegmenterConfigFileIsApplied) {
  OG_REQUIRE_DATA("livingroom1-micro");
  testing::TempDir dir;
  testing::writeFileBytes(dir / "seg.json", R"({"min_mask_area": 200000})");
  const auto r = runCli({"perceive", livingRoom().string(), "--stride", "200", "--segmenter-config",
                         (dir / "seg.json").string(), "--out", (dir / "p").string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // No region of these frames reaches 200 000 of 307 200 pixels within max_mask_fraction.
  const nlohmann::json info = loadJsonFile(dir / "p" / "perception.json");
  EXPECT_EQ(info["detections"], 0);
  testing::writeFileBytes(dir / "bad.json", R"({"min_mask_areaa": 2})");
  const auto bad = runCli({"perceive", livingRoom().string(), "--segmenter-config",
                           (dir / "bad.json").string(), "--out", (dir / "q").string(), "-q"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("min_mask_areaa"));
  EXPECT_FALSE(fs::exists(dir / "q"));
}

TEST(PerceiveCli, ClearErrorsAndNoOutput) {
  testing::TempDir dir;
  const auto out = dir / "out";
  const auto missing = runCli({"perceive", (dir / "nope").string(), "--out", out.string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("nope"));

  fs::create_directories(dir / "empty");
  const auto not_a_scan = runCli({"perceive", (dir / "empty").string(), "--out", out.string()});
  EXPECT_EQ(not_a_scan.exit_code, 2);

  if (testing::haveData("livingroom1-micro") || testing::sharedDataRequired()) {
    const auto bogus = runCli(
        {"perceive", livingRoom().string(), "--segmenter", "sam", "--out", out.string()});
    EXPECT_EQ(bogus.exit_code, 2);
    EXPECT_THAT(bogus.err, HasSubstr("unknown segmenter 'sam'"));

    const auto no_model = runCli({"perceive", livingRoom().string(), "--segmenter",
                                  "torchscript:" + (dir / "missing.pt").string(), "--out",
                                  out.string()});
    EXPECT_EQ(no_model.exit_code, 2);
    EXPECT_THAT(no_model.err, HasSubstr("missing.pt"));

    const auto no_clip = runCli({"perceive", livingRoom().string(), "--clip",
                                 (dir / "no-clip").string(), "--out", out.string()});
    EXPECT_EQ(no_clip.exit_code, 2);
    EXPECT_THAT(no_clip.err, HasSubstr("no-clip"));

    const auto stride = runCli(
        {"perceive", livingRoom().string(), "--stride", "0", "--out", out.string()});
    EXPECT_EQ(stride.exit_code, 2);
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(PerceiveCli, BuildWithALiveSegmenterNeedsAClipModel) {
  OG_REQUIRE_DATA("livingroom1-micro");
  testing::TempDir dir;
  const auto r = runCli({"build", livingRoom().string(), "--perception", "builtin", "--out",
                         (dir / "map").string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("needs --clip MODEL_DIR"));
  const auto missing = runCli({"build", livingRoom().string(), "--perception", "builtin",
                               "--clip", (dir / "no-clip").string(), "--out",
                               (dir / "map").string(), "-q"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.err, HasSubstr("no-clip"));
  EXPECT_FALSE(fs::exists(dir / "map"));
}

TEST(PerceiveCli, BuildRejectsFeaturelessPerceiveOutput) {
  OG_REQUIRE_DATA("livingroom1-micro");
  testing::TempDir dir;
  const auto p = runCli({"perceive", livingRoom().string(), "--stride", "50", "--out",
                         (dir / "p").string(), "-q"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  const auto r = runCli({"build", livingRoom().string(), "--perception", (dir / "p").string(),
                         "--stride", "50", "--encoder", "hash", "--out", (dir / "map").string(),
                         "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_THAT(r.err, HasSubstr("no features"));
  EXPECT_FALSE(fs::exists(dir / "map"));
}

}  // namespace
}  // namespace og
