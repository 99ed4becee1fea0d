#include "og/mapping/mapping.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <omp.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <random>

#include "og/core/error.hpp"
#include "og/mapping/labeling.hpp"

namespace og {
namespace {

// A plane z = 2 of vertices (2.5 cm grid) seen by a 160×120 camera that slides sideways with
// identity rotation; two rectangular objects on it are what the fake perception detects.
constexpr int kW = 160, kH = 120;

struct Rect {
  float x0, x1, y0, y1;
  bool contains(const Eigen::Vector3f& p) const {
    return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1;
  }
};
const Rect kObjects[2] = {{-0.7f, -0.2f, -0.4f, 0.3f}, {0.2f, 0.7f, -0.3f, 0.4f}};

PointCloud planeScene() {
  PointCloud c;
  for (int j = 0; j <= 60; ++j)
    for (int i = 0; i <= 80; ++i) c.positions.emplace_back(-1.0f + 0.025f * i, -0.75f + 0.025f * j, 2.0f);
  return c;
}

Intrinsics camera() {
  Intrinsics K;
  K.fx = K.fy = 100;
  K.cx = 79.5;
  K.cy = 59.5;
  K.width = kW;
  K.height = kH;
  return K;
}

class SlidingFrames : public FrameSequence {
 public:
  explicit SlidingFrames(std::size_t n, std::size_t bad = SIZE_MAX) : n_(n), bad_(bad) {}
  std::size_t frameCount() const override { return n_; }
  Frame frame(std::size_t i) const override {
    Frame f;
    f.index = i;
    f.id = std::to_string(10 * i);
    f.K = camera();
    f.depth = DepthImage(kW, kH, 2.0f);
    f.color = ColorImage(kW, kH);
    f.pose.matrix(0, 3) = 0.06 * std::sin(static_cast<double>(i));
    f.pose.matrix(1, 3) = 0.04 * std::cos(1.3 * static_cast<double>(i));
    if (i == bad_) f.pose.matrix(0, 0) = std::numeric_limits<double>::quiet_NaN();
    return f;
  }

 private:
  std::size_t n_, bad_;
};

std::vector<float> classFeature(int k) {
  std::vector<float> f(4, 0.0f);
  f[static_cast<std::size_t>(k)] = 1.0f;
  return f;
}

// Masks = the objects' rectangles projected into the frame, each side jittered by up to 2 px
// (identical masks in every frame would give an instance no larger than its median detection,
// which the size filter removes, as in the official code).
class FakePerception : public PerceptionSource {
 public:
  bool extract_ = false;
  float score = 0.9f;
  bool none = false;
  int mask_width = kW;
  mutable std::atomic<int> extract_calls{0};
  bool colour = true;                  // needsColor()
  bool concurrent = false;             // concurrentDetect()
  std::vector<std::size_t> detected;   // frame indices in call order
  std::vector<bool> had_colour;        // whether each detected frame carried colour
  std::vector<bool> in_parallel;       // omp_in_parallel() during each call
  std::mutex record;

  std::string name() const override { return "fake"; }
  bool needsColor() const override { return colour; }
  bool concurrentDetect() const override { return concurrent; }
  FrameDetections detect(const Frame& frame) override {
    {
      std::lock_guard g(record);
      detected.push_back(frame.index);
      had_colour.push_back(!frame.color.empty());
      in_parallel.push_back(omp_in_parallel() != 0);
    }
    FrameDetections d;
    if (none) return d;
    std::mt19937 rng(static_cast<unsigned>(frame.index));
    std::normal_distribution<float> noise(0, 0.01f);
    for (int k = 0; k < 2; ++k) {
      const Rect& r = kObjects[k];
      const double tx = frame.pose.matrix(0, 3), ty = frame.pose.matrix(1, 3);
      auto jitter = [&] { return static_cast<int>(rng() % 5) - 2; };
      const int u0 = static_cast<int>(std::lround(100 * (r.x0 - tx) / 2 + 79.5)) + jitter();
      const int u1 = static_cast<int>(std::lround(100 * (r.x1 - tx) / 2 + 79.5)) + jitter();
      const int v0 = static_cast<int>(std::lround(100 * (r.y0 - ty) / 2 + 59.5)) + jitter();
      const int v1 = static_cast<int>(std::lround(100 * (r.y1 - ty) / 2 + 59.5)) + jitter();
      MaskImage m(mask_width, kH, 0);
      for (int v = std::max(0, v0); v <= std::min(kH - 1, v1); ++v)
        for (int u = std::max(0, u0); u <= std::min(mask_width - 1, u1); ++u) m(u, v) = 1;
      d.masks.push_back(std::move(m));
      d.scores.push_back(score);
      auto f = classFeature(k);
      for (float& x : f) x += noise(rng);
      d.features.appendRow(f);
      d.captions.push_back(k == 0 ? "a chair" : "a table");
      d.caption_features.appendRow(classFeature(k));
    }
    return d;
  }
  bool canExtract() const override { return extract_; }
  std::optional<RegionFeatures> extract(const Frame& frame, const MaskImage& mask) override {
    ++extract_calls;
    double sx = 0, n = 0;
    for (int y = 0; y < mask.height(); ++y)
      for (int x = 0; x < mask.width(); ++x)
        if (mask(x, y)) {
          sx += x;
          ++n;
        }
    const double world_x = (sx / n - 79.5) * 2 / 100 + frame.pose.matrix(0, 3);
    RegionFeatures rf;
    const int k = world_x < 0 ? 0 : 1;
    rf.visual = classFeature(k);
    rf.caption = k == 0 ? "chair (extracted)" : "table (extracted)";
    rf.caption_feature = classFeature(k);
    return rf;
  }
};

Vocabulary vocabulary() {
  Vocabulary v;
  v.names = {"chair", "table", "lamp", "door"};
  for (int k = 0; k < 4; ++k) v.visual_text.appendRow(classFeature(k));
  return v;
}

// Index of the map instance lying on object k (≥ 70 % of its vertices inside the rectangle; masks overhang by up to 2 px).
int instanceOn(const InstanceMap& map, const PointCloud& scene, int k) {
  for (std::size_t i = 0; i < map.instances.size(); ++i) {
    std::size_t inside = 0;
    for (VertexId v : map.instances[i].vertices) inside += kObjects[k].contains(scene.positions[v]);
    if (inside * 10 >= map.instances[i].size() * 7) return static_cast<int>(i);
  }
  return -1;
}

// The same instances: vertices, counts, features and views.
void expectSameInstances(const InstanceMap& a, const InstanceMap& b) {
  ASSERT_EQ(a.instances.size(), b.instances.size());
  for (std::size_t i = 0; i < a.instances.size(); ++i) {
    EXPECT_EQ(a.instances[i].vertices, b.instances[i].vertices);
    EXPECT_EQ(a.instances[i].detection_counts, b.instances[i].detection_counts);
    EXPECT_EQ(a.instances[i].feature, b.instances[i].feature);
    EXPECT_EQ(a.instances[i].views, b.instances[i].views);
  }
}

TEST(Mapping, TwoObjectsEndToEnd) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12);
  FakePerception perception;
  MappingReport report;
  MappingConfig config = presets::scannet();
  config.cgsm.neighbour_graph_max_neighbours = 1000;  // the test plane is dense: force the graph
  InstanceMap map = buildInstanceMap(frames, scene, perception, config, nullptr, &report);
  ASSERT_EQ(map.instances.size(), 2u) << report.toJson().dump(1);
  for (int k = 0; k < 2; ++k) {
    const int i = instanceOn(map, scene, k);
    ASSERT_GE(i, 0) << k;
    std::size_t on_object = 0;
    for (const auto& p : scene.positions) on_object += kObjects[k].contains(p);
    EXPECT_GT(map.instances[static_cast<std::size_t>(i)].size() * 10, on_object * 8);
    EXPECT_EQ(map.instances[static_cast<std::size_t>(i)].frames.size(), 12u);
    EXPECT_EQ(map.instances[static_cast<std::size_t>(i)].caption, k == 0 ? "a chair" : "a table");
  }
  labelInstances(map, vocabulary(), presets::scannet().labels);
  EXPECT_EQ(map.instances[static_cast<std::size_t>(instanceOn(map, scene, 0))].label_name, "chair");
  EXPECT_EQ(map.instances[static_cast<std::size_t>(instanceOn(map, scene, 1))].label_name, "table");
  EXPECT_EQ(map.frame_ids[3], "30");
  // Report: F = 12 → I = 3, heavy merges at 3, 6, 9 and the last frame.
  EXPECT_EQ(report.group_interval, 3u);
  ASSERT_EQ(report.heavy_merges.size(), 4u);
  EXPECT_EQ(report.heavy_merges[0].frame, 3u);
  EXPECT_EQ(report.heavy_merges[3].frame, 11u);
  EXPECT_EQ(report.lift.masks, 24u);
  EXPECT_EQ(report.lift.segments, 24u);
  EXPECT_EQ(report.light_created + report.light_merged, 24u);
  EXPECT_EQ(report.views_stored, report.views);
  EXPECT_EQ(report.instances, 2u);
  EXPECT_GT(report.neighbour_graph_bytes, 0u);
  const auto j = report.toJson();
  EXPECT_EQ(j["heavy_merges"].size(), 4u);
  EXPECT_EQ(j["heavy_merges"][0]["loop_rest"]["merged_per_iteration"].size(), 10u);
  EXPECT_EQ(j["instances"]["final"], 2);
  EXPECT_TRUE(j["seconds"].contains("lift"));
}

TEST(Mapping, ReExtractsFeaturesWhenTheSourceCan) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12);
  FakePerception perception;
  perception.extract_ = true;
  MappingReport report;
  InstanceMap map = buildInstanceMap(frames, scene, perception, presets::scannet(), nullptr,
                                     &report);
  ASSERT_EQ(map.instances.size(), 2u);
  EXPECT_GT(report.views_extracted, 0u);
  EXPECT_EQ(report.views_stored, 0u);
  EXPECT_EQ(static_cast<std::size_t>(perception.extract_calls), report.views);
  // 90 % of 12 views.
  EXPECT_EQ(map.instances[0].views.size(), 10u);
  const int a = instanceOn(map, scene, 0);
  EXPECT_EQ(map.instances[static_cast<std::size_t>(a)].caption, "chair (extracted)");
  EXPECT_NEAR(map.instances[static_cast<std::size_t>(a)].feature[0], 1.0f, 1e-5);
}

TEST(Mapping, NonFinitePoseIsSkippedWithAWarning) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12, 5);
  FakePerception perception;
  MappingReport report;
  const InstanceMap map = buildInstanceMap(frames, scene, perception, presets::scannet(),
                                           nullptr, &report);
  EXPECT_EQ(report.frames_bad_pose, 1u);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("frame 50"), std::string::npos);
  EXPECT_EQ(map.instances.size(), 2u);
  EXPECT_EQ(map.instances[0].frames.size(), 11u);
}

TEST(Mapping, NoDetectionsGiveAnEmptyMap) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(6);
  FakePerception perception;
  perception.none = true;
  MappingReport report;
  const auto map = buildInstanceMap(frames, scene, perception, presets::scannet(), nullptr, &report);
  EXPECT_TRUE(map.instances.empty());
  EXPECT_EQ(report.frames_without_masks, 6u);
  EXPECT_TRUE(report.heavy_merges.empty());
  perception.none = false;
  perception.score = 0.3f;  // every mask below the score threshold
  const auto map2 = buildInstanceMap(frames, scene, perception, presets::scannet());
  EXPECT_TRUE(map2.instances.empty());
  const auto empty = buildInstanceMap(frames, PointCloud{}, perception, presets::scannet());
  EXPECT_TRUE(empty.instances.empty());
}

TEST(Mapping, ReplicaPresetAlsoFindsBothObjects) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12);
  FakePerception perception;
  const auto map = buildInstanceMap(frames, scene, perception, presets::replica());
  EXPECT_EQ(map.instances.size(), 2u);
  EXPECT_EQ(map.instances[0].views.size(), 12u);  // every view
}

TEST(Mapping, DeterministicForAnyThreadCount) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12);
  auto run = [&](int threads) {
    const int before = omp_get_max_threads();
    omp_set_num_threads(threads);
    FakePerception perception;
    perception.extract_ = true;
    auto map = buildInstanceMap(frames, scene, perception, presets::scannet());
    omp_set_num_threads(before);
    return map;
  };
  const auto a = run(1), b = run(3);
  expectSameInstances(a, b);
}

TEST(Mapping, MaskOfTheWrongSizeIsAnInputError) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(3);
  FakePerception perception;
  perception.mask_width = kW - 1;
  try {
    buildInstanceMap(frames, scene, perception, presets::scannet());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 0: mask 0 is 159×120"), std::string::npos)
        << e.what();
  }
}

TEST(Mapping, IfaCanBeDisabled) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12);
  FakePerception perception;
  MappingConfig c = presets::scannet();
  c.ifa.enabled = false;
  const auto map = buildInstanceMap(frames, scene, perception, c);
  ASSERT_EQ(map.instances.size(), 2u);
  EXPECT_EQ(map.instances[0].feature, map.instances[0].merge_feature);
  EXPECT_EQ(map.instances[0].views, map.instances[0].frames);
}

// A source that is not thread-safe sees the frames one at a time, in order, however many
// threads lift them.
TEST(Mapping, SourcesThatAreNotThreadSafeSeeFramesInOrder) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12);
  const int before = omp_get_max_threads();
  omp_set_num_threads(4);
  FakePerception perception;
  const auto map = buildInstanceMap(frames, scene, perception, presets::scannet());
  omp_set_num_threads(before);
  ASSERT_EQ(perception.detected.size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(perception.detected[i], i);
  // …outside any active parallel region, so a model's own threads stay available.
  for (bool p : perception.in_parallel) EXPECT_FALSE(p);
  EXPECT_EQ(map.instances.size(), 2u);
}

// A thread-safe source is perceived ahead on several threads; the map is the same.
TEST(Mapping, ThreadSafeSourcesArePerceivedInParallelWithTheSameResult) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12);
  const int before = omp_get_max_threads();
  omp_set_num_threads(4);
  FakePerception serial, parallel;
  parallel.concurrent = true;
  serial.extract_ = parallel.extract_ = true;
  const auto a = buildInstanceMap(frames, scene, serial, presets::scannet());
  const auto b = buildInstanceMap(frames, scene, parallel, presets::scannet());
  omp_set_num_threads(before);
  EXPECT_EQ(std::count(parallel.in_parallel.begin(), parallel.in_parallel.end(), true), 12);
  expectSameInstances(a, b);
}

// Colour is decoded only for sources that read it; the map does not change.
TEST(Mapping, FramesComeWithoutColourWhenTheSourceDoesNotNeedIt) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12);
  FakePerception with, without;
  without.colour = false;
  const auto a = buildInstanceMap(frames, scene, with, presets::scannet());
  const auto b = buildInstanceMap(frames, scene, without, presets::scannet());
  EXPECT_EQ(std::count(with.had_colour.begin(), with.had_colour.end(), true), 12);
  EXPECT_EQ(std::count(without.had_colour.begin(), without.had_colour.end(), true), 0);
  ASSERT_EQ(a.instances.size(), b.instances.size());
  for (std::size_t i = 0; i < a.instances.size(); ++i) {
    EXPECT_EQ(a.instances[i].vertices, b.instances[i].vertices);
    EXPECT_EQ(a.instances[i].feature, b.instances[i].feature);
  }
}

// IFA's views from the lifting pass's stored visibility equal those from re-reading depth.
TEST(Mapping, StoredVisibilityGivesTheSameViewsAsReadingDepthAgain) {
  const PointCloud scene = planeScene();
  const SlidingFrames frames(12);
  MappingConfig off = presets::scannet();
  off.ifa.visibility_cache_mb = 0;
  for (bool extract : {false, true}) {
    FakePerception p1, p2;
    p1.extract_ = p2.extract_ = extract;
    MappingReport r1, r2;
    const auto a = buildInstanceMap(frames, scene, p1, presets::scannet(), nullptr, &r1);
    const auto b = buildInstanceMap(frames, scene, p2, off, nullptr, &r2);
    EXPECT_EQ(r1.visibility_frames, 12u);
    EXPECT_GT(r1.visibility_bytes, 0u);
    EXPECT_EQ(r2.visibility_frames, 0u);
    ASSERT_EQ(a.instances.size(), b.instances.size());
    for (std::size_t i = 0; i < a.instances.size(); ++i) {
      EXPECT_EQ(a.instances[i].views, b.instances[i].views);
      EXPECT_EQ(a.instances[i].feature, b.instances[i].feature);
      EXPECT_EQ(a.instances[i].caption_feature, b.instances[i].caption_feature);
    }
    EXPECT_EQ(r1.views, r2.views);
    EXPECT_EQ(r1.views_extracted, r2.views_extracted);
  }
}

}  // namespace
}  // namespace og
