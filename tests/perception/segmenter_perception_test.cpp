// SegmenterPerception and writing segmenter output as perception .npz files.
#include "og/perception/segmenter_perception.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/perception_directory.hpp"
#include "og/perception/perception_sources.hpp"
#include "testing.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

constexpr int kFrameW = 160, kFrameH = 120;

/// A box (x0..x1, y0..y1) at 1.2 m before a wall at 2.5 m; colour from depth.
Frame boxFrame(std::size_t index, int x0, int y0, int x1, int y1) {
  Frame f;
  f.index = index;
  f.id = "frame" + std::to_string(index);
  f.K = {131.25, 131.25, 79.5, 59.5, kFrameW, kFrameH};
  f.depth = DepthImage(kFrameW, kFrameH, 2.5f);
  f.color = ColorImage(kFrameW, kFrameH, Rgb8{120, 120, 120});
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      f.depth(x, y) = 1.2f;
      f.color(x, y) = {200, 80, 40};
    }
  return f;
}

/// Frames in memory: two box frames and one without depth.
class MemoryDataset final : public Dataset {
 public:
  MemoryDataset() {
    frames_.push_back(boxFrame(0, 20, 20, 80, 90));
    frames_.push_back(boxFrame(1, 70, 30, 140, 100));
    Frame empty = boxFrame(2, 0, 0, 0, 0);
    empty.depth = DepthImage(kFrameW, kFrameH, 0.0f);
    frames_.push_back(empty);
  }
  std::string format() const override { return "memory"; }
  const fs::path& path() const override { return path_; }
  std::size_t frameCount() const override { return frames_.size(); }
  Frame frame(std::size_t i) const override {
    ++reads;
    if (fail_at && i == *fail_at) throw InputError("frame " + std::to_string(i), "unreadable");
    return frames_.at(i);
  }
  Pose pose(std::size_t) const override { return {}; }
  Intrinsics intrinsics() const override { return frames_[0].K; }
  double depthScale() const override { return 1000.0; }
  bool hasSceneCloud() const override { return false; }
  const PointCloud& sceneCloud(Progress*) const override { return cloud_; }
  std::optional<GroundTruth> groundTruth() const override { return std::nullopt; }

  std::optional<std::size_t> fail_at;
  mutable std::atomic<int> reads{0};

 private:
  fs::path path_ = "memory";
  std::vector<Frame> frames_;
  PointCloud cloud_;
};

RgbdSegmenterConfig smallFrames() {
  RgbdSegmenterConfig c;
  c.min_region_area = 100;
  c.min_mask_area = 200;
  return c;
}

/// A segmenter that returns a fixed answer (to test checks on what segmenters give).
class FixedSegmenter final : public Segmenter {
 public:
  explicit FixedSegmenter(SegmentedMasks masks) : masks_(std::move(masks)) {}
  std::string name() const override { return "fixed"; }
  SegmentedMasks segment(const Frame&) override { return masks_; }

 private:
  SegmentedMasks masks_;
};

TEST(SegmenterPerception, DetectsMasksAndScoresWithoutFeatures) {
  SegmenterPerception p(std::make_unique<RgbdSegmenter>(smallFrames()));
  EXPECT_EQ(p.name(), "segmenter:builtin-rgbd");
  EXPECT_FALSE(p.canExtract());
  EXPECT_EQ(p.encoder(), nullptr);
  const Frame f = boxFrame(0, 20, 20, 80, 90);
  const FrameDetections d = p.detect(f);
  // The box (4 200 px); the wall is 78 % of the frame and dropped.
  ASSERT_EQ(d.size(), 1u);
  ASSERT_EQ(d.scores.size(), 1u);
  EXPECT_EQ(std::count(d.masks[0].pixels().begin(), d.masks[0].pixels().end(), 1), 60 * 70);
  EXPECT_TRUE(d.features.empty());
  EXPECT_EQ(d.features.dim(), 0u);
  EXPECT_FALSE(p.extract(f, d.masks[0]).has_value());
}

TEST(SegmenterPerception, RejectsSegmenterOutputWithoutAScorePerMask) {
  SegmentedMasks bad;
  bad.masks.push_back(MaskImage(kFrameW, kFrameH, 1));
  SegmenterPerception p(std::make_unique<FixedSegmenter>(bad));
  EXPECT_THROW(p.detect(boxFrame(0, 0, 0, 1, 1)), InputError);
  EXPECT_THROW(SegmenterPerception(nullptr), InputError);
}

TEST(SegmenterPerception, MakesSegmentersFromSpecs) {
  EXPECT_TRUE(isSegmenterSpec("builtin"));
  EXPECT_TRUE(isSegmenterSpec("torchscript:model.pt"));
  EXPECT_FALSE(isSegmenterSpec("oracle"));
  EXPECT_FALSE(isSegmenterSpec("perception"));
  EXPECT_EQ(makeSegmenter("builtin")->name(), "builtin-rgbd");
  EXPECT_THROW(makeSegmenter("sam"), InputError);
  EXPECT_THROW(makeSegmenter("torchscript:"), InputError);
  try {
    makeSegmenter("torchscript:/no/such/model.pt");
    FAIL() << "no error for a missing model";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/model.pt"), std::string::npos) << e.what();
  }
  if (!torchAvailable()) {
    testing::TempDir dir;
    testing::writeFileBytes(dir / "model.pt", "not a model");
    try {
      makeSegmenter("torchscript:" + (dir / "model.pt").string());
      FAIL() << "no error without libtorch";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("libtorch"), std::string::npos) << e.what();
    }
  }
}

TEST(SegmenterPerception, WritesOneReadableFilePerFrame) {
  testing::TempDir dir;
  const MemoryDataset dataset;
  PerceiveOptions options;
  options.overlays = dir / "overlays";
  options.metadata = {{"note", "test"}};
  const PerceiveSummary s = writeSegmenterPerception(
      dataset, [] { return std::make_unique<RgbdSegmenter>(smallFrames()); }, nullptr,
      dir / "perception", options);
  EXPECT_EQ(s.frames, 3u);
  EXPECT_EQ(s.masks, 2u);
  EXPECT_EQ(s.min_masks, 0u);
  EXPECT_EQ(s.max_masks, 1u);
  EXPECT_EQ(s.dim, 0u);
  EXPECT_EQ(s.source, "segmenter:builtin-rgbd");

  PerceptionDirectory perception(dir / "perception");
  RgbdSegmenter direct(smallFrames());
  for (std::size_t i = 0; i < dataset.frameCount(); ++i) {
    const Frame f = dataset.frame(i);
    EXPECT_TRUE(fs::is_regular_file(dir / "perception" / (f.id + ".npz")));
    EXPECT_TRUE(fs::is_regular_file(dir / "overlays" / (f.id + ".png")));
    const FrameDetections read = perception.detect(f);
    const SegmentedMasks expected = direct.segment(f);
    ASSERT_EQ(read.size(), expected.size());
    for (std::size_t m = 0; m < read.size(); ++m) {
      EXPECT_EQ(read.masks[m], expected.masks[m]);
      EXPECT_FLOAT_EQ(read.scores[m], expected.scores[m]);
    }
    EXPECT_TRUE(read.features.empty());  // no `features` member without an encoder
  }
  const nlohmann::json info = loadJsonFile(dir / "perception" / "perception.json");
  EXPECT_EQ(info["source"], "segmenter:builtin-rgbd");
  EXPECT_TRUE(info["clip"].is_null());
  EXPECT_EQ(info["frames"], 3);
  EXPECT_EQ(info["detections"], 2);
  EXPECT_EQ(info["metadata"]["note"], "test");
  ASSERT_EQ(info["per_frame"].size(), 3u);
  EXPECT_EQ(info["per_frame"][2]["id"], "frame2");
  EXPECT_EQ(info["per_frame"][2]["masks"], 0);
}

TEST(SegmenterPerception, WorkersGiveTheSameBytes) {
  testing::TempDir dir;
  const MemoryDataset dataset;
  auto make = [] { return std::make_unique<RgbdSegmenter>(smallFrames()); };
  PerceiveOptions one, three;
  three.workers = 3;
  writeSegmenterPerception(dataset, make, nullptr, dir / "a", one);
  writeSegmenterPerception(dataset, make, nullptr, dir / "b", three);
  for (const char* name : {"frame0.npz", "frame1.npz", "frame2.npz", "perception.json"})
    EXPECT_EQ(testing::readFileBytes(dir / "a" / name), testing::readFileBytes(dir / "b" / name))
        << name;
}

TEST(SegmenterPerception, AFailedRunLeavesNoOutput) {
  testing::TempDir dir;
  MemoryDataset dataset;
  dataset.fail_at = 1;
  auto make = [] { return std::make_unique<RgbdSegmenter>(smallFrames()); };
  EXPECT_THROW(writeSegmenterPerception(dataset, make, nullptr, dir / "out"), InputError);
  EXPECT_FALSE(fs::exists(dir / "out"));
  // An existing folder stays as it was.
  fs::create_directories(dir / "old");
  testing::writeFileBytes(dir / "old" / "keep.txt", "x");
  PerceiveOptions two;
  two.workers = 2;
  EXPECT_THROW(writeSegmenterPerception(dataset, make, nullptr, dir / "old", two), InputError);
  EXPECT_TRUE(fs::is_regular_file(dir / "old" / "keep.txt"));
  EXPECT_FALSE(fs::exists(dir / "old" / "frame0.npz"));
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_TRUE(e.path().filename() == "old") << "left behind: " << e.path();
}

// A program's own segmenter and perception source join the registries by name; folders and
// segmenter specs still resolve as before.
TEST(PerceptionSources, RegisteredNamesFoldersAndSegmenters) {
  segmenters().add({"fixed", 0, "fixed", [](const std::string&, const SegmenterOptions&) {
                      SegmentedMasks one;
                      one.masks.push_back(MaskImage(kFrameW, kFrameH, 1));
                      one.scores.push_back(0.5f);
                      return std::unique_ptr<Segmenter>(std::make_unique<FixedSegmenter>(one));
                    }});
  EXPECT_TRUE(isSegmenterSpec("fixed"));
  auto live = makePerceptionSource("fixed", {});
  EXPECT_EQ(live->name(), "segmenter:fixed");
  EXPECT_EQ(live->detect(boxFrame(0, 0, 0, 1, 1)).masks.size(), 1u);

  perceptionSources().add({"none", 0, "none", [](const std::string&, const PerceptionContext&) {
                             return std::unique_ptr<PerceptionSource>(std::make_unique<SegmenterPerception>(
                                 std::make_unique<FixedSegmenter>(SegmentedMasks{})));
                           }});
  EXPECT_TRUE(makePerceptionSource("none", {})->detect(boxFrame(0, 0, 0, 1, 1)).masks.empty());

  testing::TempDir dir;
  // A bare path and folder:PATH are the same folder source (this one has no .npz files).
  const std::string bare = testing::inputErrorOf([&] { makePerceptionSource(dir.path().string(), {}); });
  EXPECT_THAT(bare, ::testing::HasSubstr("no .npz files"));
  EXPECT_EQ(bare, testing::inputErrorOf([&] { makePerceptionSource("folder:" + dir.path().string(), {}); }));
  EXPECT_THAT(testing::inputErrorOf([&] { makePerceptionSource((dir / "missing").string(), {}); }),
              ::testing::HasSubstr("perception folder not found"));
  EXPECT_THAT(testing::inputErrorOf([] { makePerceptionSource("oracle", {}); }),
              ::testing::HasSubstr("needs a text encoder"));
  EXPECT_THAT(testing::inputErrorOf([] { makePerceptionSource("", {}); }),
              ::testing::HasSubstr("oracle, folder:DIR, none, builtin, torchscript:FILE, fixed"));
}

}  // namespace
}  // namespace og
