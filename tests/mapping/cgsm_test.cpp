#include "og/mapping/cgsm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

namespace og {
namespace {

// Scene: vertices on a line 0.011 m apart, so with eps 0.1 each vertex has its 9 neighbours on
// either side and any contiguous id range of ≥ 10 vertices is one DBSCAN cluster.
constexpr std::size_t kN = 6000;

const std::vector<Eigen::Vector3f>& lineScene() {
  static const std::vector<Eigen::Vector3f> pts = [] {
    std::vector<Eigen::Vector3f> p;
    for (std::size_t i = 0; i < kN; ++i) p.emplace_back(0.011f * static_cast<float>(i), 0, 0);
    return p;
  }();
  return pts;
}

const SceneClusterer& clusterer() {
  static const SceneClusterer c(lineScene(), 0.1, std::size_t{1} << 26);
  return c;
}

// A unit feature with cos(f, (1, 0)) = c.
std::vector<float> feat(double c) {
  return {static_cast<float>(c), static_cast<float>(std::sqrt(std::max(0.0, 1 - c * c)))};
}

VertexSet range(VertexId a, VertexId b) {
  std::vector<VertexId> ids(b - a);
  std::iota(ids.begin(), ids.end(), a);
  return VertexSet::fromSorted(std::move(ids));
}

VertexSet unite(const VertexSet& a, const VertexSet& b) { return setUnion(a, b); }

// A segment over [a, b). `small_sizes` sets its detection size to 10 so the median rule of the
// size filter does not remove it (a one-detection instance never exceeds its own median).
Instance seg(VertexId a, VertexId b, double cosine = 1.0, bool centred = false,
             bool small_sizes = true, std::uint32_t frame = 0) {
  Instance s = makeSegment(range(a, b), feat(cosine), frame, centred, 0);
  if (small_sizes) s.detection_sizes = {10};
  return s;
}

std::vector<VertexId> allVertices() {
  std::vector<VertexId> v(kN);
  std::iota(v.begin(), v.end(), 0);
  return v;
}

struct Fixture {
  CgsmConfig config;
  Cgsm cgsm;
  explicit Fixture(CgsmConfig c = {}) : config(c), cgsm(kN, c, clusterer(), clusterer()) {}
};

// ---------------------------------------------------------------- group interval

TEST(Cgsm, GroupIntervalRule) {
  const CgsmConfig c;
  EXPECT_EQ(groupInterval(400, c), 100u);
  EXPECT_EQ(groupInterval(450, c), 100u);  // ⌊4.5⌋·100 / 4
  EXPECT_EQ(groupInterval(250, c), 50u);
  EXPECT_EQ(groupInterval(100, c), 25u);
  EXPECT_EQ(groupInterval(99, c), 24u);  // F < 100: max(1, ⌊F/4⌋)
  EXPECT_EQ(groupInterval(3, c), 1u);
  EXPECT_EQ(groupInterval(0, c), 1u);
  CgsmConfig fixed;
  fixed.group_interval = 30;
  EXPECT_EQ(groupInterval(400, fixed), 30u);
}

TEST(Cgsm, GroupBoundaries) {
  EXPECT_FALSE(isGroupBoundary(0, 400, 100));
  EXPECT_FALSE(isGroupBoundary(99, 400, 100));
  EXPECT_TRUE(isGroupBoundary(100, 400, 100));
  EXPECT_TRUE(isGroupBoundary(300, 400, 100));
  EXPECT_TRUE(isGroupBoundary(399, 400, 100));  // last frame
  EXPECT_TRUE(isGroupBoundary(0, 1, 1));
}

// ---------------------------------------------------------------- light merge

TEST(Cgsm, LightMergeSeedsTheFirstFrame) {
  Fixture f;
  const auto vis = allVertices();
  std::vector<Instance> s;
  s.push_back(seg(0, 100));
  s.push_back(seg(50, 150));  // overlapping segments of one frame are not merged together
  const auto st = f.cgsm.lightMerge(std::move(s), vis);
  EXPECT_EQ(st.created, 2u);
  ASSERT_EQ(f.cgsm.instances().size(), 2u);
  EXPECT_EQ(f.cgsm.instances()[1].vertices, range(50, 150));
}

std::size_t lightMergeCount(CgsmConfig c, VertexSet seed, VertexSet next, double cosine = 1.0,
                            std::span<const VertexId> visible = {}) {
  Fixture f(c);
  const auto all = allVertices();
  std::vector<Instance> a;
  a.push_back(makeSegment(std::move(seed), feat(1.0), 0, false, 0));
  f.cgsm.lightMerge(std::move(a), all);
  std::vector<Instance> b;
  b.push_back(makeSegment(std::move(next), feat(cosine), 1, false, 1));
  f.cgsm.lightMerge(std::move(b), visible.empty() ? std::span<const VertexId>(all) : visible);
  return f.cgsm.instances().size();
}

// IoU = 58/142 = 0.408 merges, 57/143 = 0.399 does not (ScanNet 0.4).
TEST(Cgsm, LightMergeIouThresholdScanNet) {
  EXPECT_EQ(lightMergeCount({}, range(0, 100), range(42, 142)), 1u);
  EXPECT_EQ(lightMergeCount({}, range(0, 100), range(43, 143)), 2u);
}

// Replica 0.5: 67/133 = 0.504 merges, 66/134 = 0.493 does not.
TEST(Cgsm, LightMergeIouThresholdReplica) {
  CgsmConfig c = presets::replica().cgsm;
  EXPECT_EQ(lightMergeCount(c, range(0, 100), range(33, 133)), 1u);
  EXPECT_EQ(lightMergeCount(c, range(0, 100), range(34, 134)), 2u);
}

TEST(Cgsm, LightMergeCosineThreshold) {
  EXPECT_EQ(lightMergeCount({}, range(0, 100), range(0, 100), 0.81), 1u);
  EXPECT_EQ(lightMergeCount({}, range(0, 100), range(0, 100), 0.79), 2u);
}

// IoU is taken against B ∩ visible: [0, 300) seen only on [0, 100) matches [0, 100) fully.
TEST(Cgsm, LightMergeRestrictsInstancesToVisibleVertices) {
  const auto visible = range(0, 100);
  EXPECT_EQ(lightMergeCount({}, range(0, 300), range(0, 100), 1.0, visible.ids()), 1u);
  EXPECT_EQ(lightMergeCount({}, range(0, 300), range(0, 100)), 2u);  // IoU 1/3 with all visible
}

TEST(Cgsm, LightMergePicksTheHighestIou) {
  Fixture f;
  const auto all = allVertices();
  std::vector<Instance> a;
  a.push_back(seg(0, 100));   // IoU with [40, 140): 60/140
  a.push_back(seg(50, 150));  // 90/110
  f.cgsm.lightMerge(std::move(a), all);
  std::vector<Instance> b;
  b.push_back(seg(40, 140));
  f.cgsm.lightMerge(std::move(b), all);
  ASSERT_EQ(f.cgsm.instances().size(), 2u);
  EXPECT_EQ(f.cgsm.instances()[0].vertices, range(0, 100));
  EXPECT_EQ(f.cgsm.instances()[1].vertices, range(40, 150));
}

TEST(Cgsm, LightMergeTiesGoToTheFirstInstance) {
  Fixture f;
  const auto all = allVertices();
  std::vector<Instance> a;
  a.push_back(seg(0, 100));
  a.push_back(seg(0, 100));
  f.cgsm.lightMerge(std::move(a), all);
  std::vector<Instance> b;
  b.push_back(seg(0, 100));
  f.cgsm.lightMerge(std::move(b), all);
  EXPECT_EQ(f.cgsm.instances()[0].merge_count, 2u);
  EXPECT_EQ(f.cgsm.instances()[1].merge_count, 1u);
}

// Decisions use the frame-start instances: [60, 150) has IoU 40/150 with [0, 100) and stays
// separate even though [0, 150) merged into it first (its IoU with the result would be 0.6).
TEST(Cgsm, LightMergeDoesNotRecomputeWithinAFrame) {
  Fixture f;
  const auto all = allVertices();
  std::vector<Instance> a;
  a.push_back(seg(0, 100));
  f.cgsm.lightMerge(std::move(a), all);
  std::vector<Instance> b;
  b.push_back(seg(0, 150));
  b.push_back(seg(60, 150));
  const auto st = f.cgsm.lightMerge(std::move(b), all);
  EXPECT_EQ(st.merged, 1u);
  EXPECT_EQ(st.created, 1u);
  ASSERT_EQ(f.cgsm.instances().size(), 2u);
  EXPECT_EQ(f.cgsm.instances()[0].vertices, range(0, 150));
  EXPECT_EQ(f.cgsm.instances()[1].vertices, range(60, 150));
}

TEST(Cgsm, LightMergeAppendsUnmatchedInMaskOrder) {
  Fixture f;
  const auto all = allVertices();
  std::vector<Instance> a;
  a.push_back(seg(0, 100));
  f.cgsm.lightMerge(std::move(a), all);
  std::vector<Instance> b;
  b.push_back(seg(3000, 3100));
  b.push_back(seg(0, 100));
  b.push_back(seg(1000, 1100));
  f.cgsm.lightMerge(std::move(b), all);
  ASSERT_EQ(f.cgsm.instances().size(), 3u);
  EXPECT_EQ(f.cgsm.instances()[1].vertices, range(3000, 3100));
  EXPECT_EQ(f.cgsm.instances()[2].vertices, range(1000, 1100));
}

// ---------------------------------------------------------------- bridge guard

// Two instances from a first frame, `first` at cos 1 and `second` at cos `between` (vertex id
// ranges), then one mask with the first's feature.
struct BridgeCase {
  LightMergeStats stats;
  std::vector<Instance> instances;
};

BridgeCase bridgeCase(bool guard, std::pair<VertexId, VertexId> first,
                      std::pair<VertexId, VertexId> second, double between, VertexSet mask,
                      std::span<const VertexId> visible) {
  CgsmConfig c;
  c.bridge_guard = guard;
  Fixture f(c);
  const auto all = allVertices();
  std::vector<Instance> a;
  a.push_back(seg(first.first, first.second, 1.0));
  a.push_back(seg(second.first, second.second, between));
  f.cgsm.lightMerge(std::move(a), all);
  std::vector<Instance> b;
  b.push_back(makeSegment(std::move(mask), feat(1.0), 1, false, 1));
  BridgeCase out;
  out.stats = f.cgsm.lightMerge(std::move(b), visible);
  out.instances = f.cgsm.instances();
  return out;
}

// Two touching objects [0, 200) and [200, 300), then a mask (an under-segmented detection).
BridgeCase bridge(bool guard, double between, VertexSet mask, std::span<const VertexId> visible) {
  return bridgeCase(guard, {0, 200}, {200, 300}, between, std::move(mask), visible);
}

// Without the guard the mask (IoU 200/300 with the first) carries the second object into the
// first; with it, a mask over two alike pieces (cos 0.95 > bridge_cosine 0.9) still joins them:
// it is the evidence that they are one object.
TEST(Cgsm, BridgeGuardOffOrAlikePiecesMergeTheWholeMask) {
  const auto all = allVertices();
  for (const auto& [guard, between] : {std::pair{false, 0.85}, std::pair{true, 0.95}}) {
    const BridgeCase r = bridge(guard, between, range(0, 300), all);
    EXPECT_EQ(r.stats.bridging, 0u);
    EXPECT_EQ(r.stats.merged, 1u);
    EXPECT_EQ(r.instances[0].vertices, range(0, 300));
  }
}

// The mask matches the first object (IoU 200/300) and is merged into it without the second's
// vertices.
TEST(Cgsm, BridgeGuardCarvesTheOtherObjectOut) {
  const auto all = allVertices();
  const BridgeCase r = bridge(true, 0.85, range(0, 300), all);
  EXPECT_EQ(r.stats.bridging, 1u);
  EXPECT_EQ(r.stats.merged, 1u);
  ASSERT_EQ(r.instances.size(), 2u);
  EXPECT_EQ(r.instances[0].vertices, range(0, 200));
  EXPECT_EQ(r.instances[0].merge_count, 2u);
  EXPECT_EQ(r.instances[0].detection_sizes.back(), 200u);
  EXPECT_EQ(r.instances[1].vertices, range(200, 300));
}

// A mask over two dissimilar objects that matches neither (IoU 100/300 each) is dropped; off,
// it would become a third instance holding both.
TEST(Cgsm, BridgeGuardDropsAMaskThatMatchesNeither) {
  const auto all = allVertices();
  for (const bool guard : {true, false}) {
    const BridgeCase r = bridgeCase(guard, {0, 100}, {100, 200}, 0.85, range(0, 300), all);
    EXPECT_EQ(r.stats.bridging, guard ? 1u : 0u);
    EXPECT_EQ(r.stats.created, guard ? 0u : 1u);
    EXPECT_EQ(r.instances.size(), guard ? 2u : 3u);
  }
}

// Coverage is of the visible part (≥ bridge_cover 0.5) and at least bridge_min_vertices (25).
TEST(Cgsm, BridgeGuardCoverageThresholds) {
  const auto all = allVertices();
  // 50 of the second object's 100 vertices: covered; 49: not.
  const BridgeCase half = bridge(true, 0.85, range(0, 250), all);
  EXPECT_EQ(half.stats.bridging, 1u);
  EXPECT_EQ(half.instances[0].vertices, range(0, 200));
  const BridgeCase partial = bridge(true, 0.85, range(0, 249), all);
  EXPECT_EQ(partial.stats.bridging, 0u);
  EXPECT_EQ(partial.instances[0].vertices, range(0, 249));
  // Seen only on [200, 240): the mask covers all 40 visible vertices, 40 ≥ 25.
  const auto visible = unite(range(0, 200), range(200, 240));
  EXPECT_EQ(bridge(true, 0.85, range(0, 240), visible.ids()).stats.bridging, 1u);
  // Seen only on [200, 220): 20 < 25 vertices.
  const auto barely = unite(range(0, 200), range(200, 220));
  EXPECT_EQ(bridge(true, 0.85, range(0, 220), barely.ids()).stats.bridging, 0u);
}

// Nested instances (a fragment inside a larger one) are not two objects.
TEST(Cgsm, BridgeGuardIgnoresNestedInstances) {
  const BridgeCase r = bridgeCase(true, {0, 200}, {50, 150}, 0.85, range(0, 200), allVertices());
  EXPECT_EQ(r.stats.bridging, 0u);
  EXPECT_EQ(r.stats.merged, 1u);
}

TEST(Cgsm, BridgeGuardIsInTheImprovedPresetOnly) {
  EXPECT_FALSE(presets::scannet().cgsm.bridge_guard);
  EXPECT_FALSE(presets::replica().cgsm.bridge_guard);
  EXPECT_TRUE(presets::improved().cgsm.bridge_guard);
}

TEST(Cgsm, MergingUnionsAndSums) {
  Instance a = makeSegment(range(0, 100), feat(1.0), 3, true, 7);
  const Instance b = makeSegment(range(50, 150), feat(0.0), 1, false, 9);
  mergeInto(a, b);
  EXPECT_EQ(a.vertices, range(0, 150));
  EXPECT_EQ(a.counts[0], 1u);
  EXPECT_EQ(a.counts[60], 2u);
  EXPECT_EQ(a.counts[120], 1u);
  EXPECT_EQ(a.detection_sizes, (std::vector<std::uint32_t>{100, 100}));
  EXPECT_EQ(a.merge_count, 2u);
  EXPECT_EQ(a.centred_count, 1u);
  EXPECT_EQ(a.frames, (std::vector<std::uint32_t>{1, 3}));
  EXPECT_EQ(a.detections, (std::vector<std::uint32_t>{7, 9}));
  EXPECT_FLOAT_EQ(a.feature_sum[0], 1.0f);
  EXPECT_FLOAT_EQ(a.feature_sum[1], 1.0f);
  EXPECT_DOUBLE_EQ(medianDetectionSize(a), 100.0);
}

// ---------------------------------------------------------------- A. clean-up

TEST(Cgsm, DenoiseKeepsTheLargestClusterAndCachesStableSets) {
  std::vector<Instance> list;
  list.push_back(makeSegment(unite(range(0, 100), range(1000, 1003)), feat(1), 0, false, 0));
  EXPECT_EQ(denoiseInstances(list, clusterer(), 10, 5), 1u);
  EXPECT_EQ(list[0].vertices, range(0, 100));
  EXPECT_EQ(list[0].counts.size(), 100u);
  EXPECT_FALSE(list[0].denoise_stable);
  EXPECT_EQ(denoiseInstances(list, clusterer(), 10, 5), 0u);
  EXPECT_TRUE(list[0].denoise_stable);
}

// With min_points 3 two 4-point clusters form; the largest (4) is below 5: unchanged.
TEST(Cgsm, DenoiseLeavesTheSetWhenTheLargestClusterIsBelowFive) {
  std::vector<Instance> list;
  list.push_back(makeSegment(unite(range(0, 4), range(1000, 1004)), feat(1), 0, false, 0));
  list.push_back(makeSegment(unite(range(0, 4), range(1000, 1005)), feat(1), 0, false, 0));
  denoiseInstances(list, clusterer(), 3, 5);
  EXPECT_EQ(list[0].size(), 8u);
  EXPECT_EQ(list[1].vertices, range(1000, 1005));
}

// count / visible_count < 0.1 drops a vertex: 1/11 goes, 1/10 stays (single precision).
TEST(Cgsm, VisibilityRatioFilter) {
  std::vector<Instance> list;
  list.push_back(makeSegment(range(0, 10), feat(1), 0, false, 0));
  list[0].counts[2] = 2;
  std::vector<std::uint32_t> visible(kN, 1);
  visible[0] = 11;
  visible[1] = 10;
  visible[2] = 20;
  filterByVisibility(list, visible, 0.1);
  EXPECT_EQ(list[0].size(), 9u);
  EXPECT_EQ(list[0].vertices[0], 1u);
  filterByVisibility(list, visible, 0.15);  // Replica-like stricter ratio: 1/10 and 2/20 go
  EXPECT_EQ(list[0].size(), 7u);
}

TEST(Cgsm, SizeFilterNeedsMoreThanMinAndMedian) {
  std::vector<Instance> list;
  auto with = [&](VertexId n, std::vector<std::uint32_t> sizes) {
    Instance s = makeSegment(range(0, n), feat(1), 0, false, 0);
    s.detection_sizes = std::move(sizes);
    list.push_back(std::move(s));
  };
  with(25, {10});          // 0: not > 25
  with(26, {10});          // 1: kept
  with(26, {26});          // 2: not > its own median
  with(30, {10, 30, 50});  // 3: median 30
  with(31, {10, 30, 50});  // 4: kept
  with(30, {20, 40});      // 5: median 30 (mean of the middle two)
  with(31, {20, 40});      // 6: kept
  auto copy = list;
  filterBySize(list, 25, true);
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].size(), 26u);
  EXPECT_EQ(list[1].size(), 31u);
  EXPECT_EQ(list[2].size(), 31u);
  filterBySize(copy, 25, false);
  EXPECT_EQ(copy.size(), 6u);
}

// ---------------------------------------------------------------- B. under-segment removal

std::vector<Instance> container(std::uint32_t merge_count, std::vector<double> contained_cos,
                                VertexId each = 100) {
  std::vector<Instance> list;
  const auto n = static_cast<VertexId>(contained_cos.size());
  list.push_back(seg(0, n * each, 1.0));
  list[0].merge_count = merge_count;
  for (VertexId k = 0; k < n; ++k) list.push_back(seg(k * each, (k + 1) * each, contained_cos[k]));
  return list;
}

TEST(Cgsm, UndersegmentDeletesDissimilarContainers) {
  const CgsmConfig c;
  // 2 of 3 contained are dissimilar (cos 0.85 ≤ 0.9): 0.67 > 0.6.
  EXPECT_EQ(undersegmentedInstances(container(1, {1.0, 0.85, 0.85}), c, kN),
            std::vector<std::uint32_t>{0});
  // 1 of 3: kept.
  EXPECT_TRUE(undersegmentedInstances(container(1, {1.0, 1.0, 0.85}), c, kN).empty());
  // Exactly 60 % (3 of 5) is not more than 60 %.
  EXPECT_TRUE(
      undersegmentedInstances(container(1, {1.0, 1.0, 0.85, 0.85, 0.85}, 60), c, kN).empty());
  // Replica needs more than 75 %: 3 of 4 is not enough, 4 of 5 is.
  const CgsmConfig r = presets::replica().cgsm;
  EXPECT_TRUE(undersegmentedInstances(container(1, {1.0, 0.85, 0.85, 0.85}), r, kN).empty());
  EXPECT_EQ(undersegmentedInstances(container(1, {1.0, 0.85, 0.85, 0.85, 0.85}, 60), r, kN),
            std::vector<std::uint32_t>{0});
}

TEST(Cgsm, UndersegmentNeedsTwoContained) {
  const CgsmConfig c;
  EXPECT_TRUE(undersegmentedInstances(container(1, {0.5}), c, kN).empty());
  EXPECT_EQ(undersegmentedInstances(container(1, {0.5, 0.5}), c, kN),
            std::vector<std::uint32_t>{0});
}

TEST(Cgsm, UndersegmentSparesInstancesWithManyMerges) {
  const CgsmConfig c;
  EXPECT_EQ(undersegmentedInstances(container(10, {0.5, 0.5}), c, kN),
            std::vector<std::uint32_t>{0});
  EXPECT_TRUE(undersegmentedInstances(container(11, {0.5, 0.5}), c, kN).empty());
}

// j is contained when |i ∩ j| / |j| ≥ 0.8: 80 of 100 counts, 79 does not.
TEST(Cgsm, UndersegmentContainmentThreshold) {
  const CgsmConfig c;
  auto make = [](VertexId end) {
    std::vector<Instance> list;
    list.push_back(seg(0, end, 1.0));
    list.push_back(seg(0, 100, 1.0));
    list.push_back(seg(100, 200, 0.5));
    list.push_back(seg(200, 300, 0.5));
    return list;
  };
  EXPECT_EQ(undersegmentedInstances(make(280), c, kN), std::vector<std::uint32_t>{0});
  EXPECT_TRUE(undersegmentedInstances(make(279), c, kN).empty());  // 1 of 2 dissimilar
}

TEST(Cgsm, UndersegmentVarianceVariant) {
  CgsmConfig c;
  c.undersegment = "variance";
  // Identical contained features: variance 0.
  EXPECT_TRUE(undersegmentedInstances(container(1, {0.5, 0.5}), c, kN).empty());
  // (1, 0) and (0, 1): mean ‖f̂ − mean‖² = 0.5 > 0.02.
  EXPECT_EQ(undersegmentedInstances(container(1, {1.0, 0.0}), c, kN),
            std::vector<std::uint32_t>{0});
  c.undersegment = "none";
  EXPECT_TRUE(undersegmentedInstances(container(1, {1.0, 0.0}), c, kN).empty());
}

// ---------------------------------------------------------------- C. split

TEST(Cgsm, SplitPullsOverlappingSimilarInstancesIntoTheCentredSet) {
  std::vector<Instance> list;
  list.push_back(seg(3000, 3100, 1.0));       // 0: not centred, alone → A
  list.push_back(seg(0, 100, 1.0, true));     // 1: centred → F
  list.push_back(seg(0, 150, 0.95));          // 2: 100/150 of it in 1, IoU 0.67, cos 0.95 → F
  list.push_back(seg(0, 150, 0.85));          // 3: cos 0.85 < 0.9 → A
  list.push_back(seg(0, 400, 1.0));           // 4: precision 1, IoU 0.25 < 0.3 → A
  list.push_back(seg(2000, 2100, 1.0, true));  // 5: centred → F
  list.push_back(seg(30, 100, 1.0));           // 6: inside 1 (recall 1), IoU 0.7 → F
  const auto split = splitCentred(list, CgsmConfig{}, kN);
  EXPECT_EQ(split.centred, (std::vector<std::uint32_t>{1, 2, 5, 6}));
  EXPECT_EQ(split.rest, (std::vector<std::uint32_t>{0, 3, 4}));
}

// ---------------------------------------------------------------- D/E/F. merge loops

const CgsmConfig kScanNet{};

TEST(Cgsm, LoopMergesComponentsAndAppendsThemInOrder) {
  std::vector<Instance> list;
  list.push_back(seg(0, 100));
  list.push_back(seg(1000, 1100));
  list.push_back(seg(2000, 2100));
  list.push_back(seg(0, 100));
  list.push_back(seg(2000, 2100));
  list.push_back(seg(60, 160));  // IoU 40/160 and R 0.4 with 0 and 3: never adjacent
  const auto rep = runMergeLoop(list, kScanNet.loop_centred, kScanNet, &clusterer(), kN);
  ASSERT_EQ(list.size(), 4u);
  EXPECT_EQ(list[0].vertices, range(1000, 1100));
  EXPECT_EQ(list[1].vertices, range(60, 160));
  EXPECT_EQ(list[2].vertices, range(0, 100));
  EXPECT_EQ(list[2].merge_count, 2u);
  EXPECT_EQ(list[3].vertices, range(2000, 2100));
  EXPECT_EQ(rep.merged, (std::vector<std::size_t>{2, 0, 0, 0, 0}));
  EXPECT_EQ(rep.instances_after, 4u);
}

TEST(Cgsm, LoopMergesWholeComponentsTransitively) {
  std::vector<Instance> list;
  list.push_back(seg(0, 100));
  list.push_back(seg(3000, 3100));
  list.push_back(seg(20, 120));  // IoU with 0: 80/120
  list.push_back(seg(40, 140));  // IoU with 2: 80/120, with 0: 60/140
  runMergeLoop(list, kScanNet.loop_centred, kScanNet, &clusterer(), kN);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].vertices, range(0, 140));
  EXPECT_EQ(list[1].merge_count, 3u);
}

// R(i, j) = 0.65 only (IoU 65/435): r decays 0.70, 0.68, 0.66, 0.64 → merged at iteration 4.
TEST(Cgsm, LoopThresholdsDecayEachIteration) {
  std::vector<Instance> list;
  list.push_back(seg(0, 100));
  list.push_back(seg(35, 435));
  const auto rep = runMergeLoop(list, kScanNet.loop_centred, kScanNet, &clusterer(), kN);
  EXPECT_EQ(rep.merged, (std::vector<std::size_t>{0, 0, 0, 1, 0}));
  EXPECT_EQ(list.size(), 1u);
}

// R = 0.59 stays below the 0.6 floor; R = 0.61 would pass at iteration 6, but iteration 5
// merged nothing and the minimum of 5 was reached, so the loop stopped.
TEST(Cgsm, LoopFloorAndStopRule) {
  for (VertexId start : {41u, 39u}) {
    std::vector<Instance> list;
    list.push_back(seg(0, 100));
    list.push_back(seg(start, start + 400));
    const auto rep = runMergeLoop(list, kScanNet.loop_centred, kScanNet, &clusterer(), kN);
    EXPECT_EQ(rep.merged, (std::vector<std::size_t>(5, 0))) << start;
    EXPECT_EQ(list.size(), 2u);
  }
}

// The cosine threshold 0.90 − 0.01·k reaches 0.86 at iteration 5: cos 0.862 merges there, and
// the loop runs one more iteration since that one merged.
TEST(Cgsm, LoopContinuesAfterAMergeAtTheMinimum) {
  std::vector<Instance> list;
  list.push_back(seg(0, 100, 1.0));
  list.push_back(seg(0, 100, 0.862));
  const auto rep = runMergeLoop(list, kScanNet.loop_centred, kScanNet, &clusterer(), kN);
  EXPECT_EQ(rep.merged, (std::vector<std::size_t>{0, 0, 0, 0, 1, 0}));
}

TEST(Cgsm, LoopMinimumIterations) {
  for (const auto* loop : {&kScanNet.loop_centred, &kScanNet.loop_rest, &kScanNet.loop_all}) {
    std::vector<Instance> list;
    list.push_back(seg(0, 100));
    list.push_back(seg(1000, 1100));
    const auto rep = runMergeLoop(list, *loop, kScanNet, &clusterer(), kN);
    EXPECT_EQ(rep.merged.size(), static_cast<std::size_t>(loop->min_iterations));
  }
  EXPECT_EQ(kScanNet.loop_centred.min_iterations, 5);
  EXPECT_EQ(kScanNet.loop_rest.min_iterations, 10);
  EXPECT_EQ(kScanNet.loop_all.min_iterations, 5);
}

// Loop E: cos threshold 0.85 − 0.005·k reaches 0.83 at iteration 5 (cos 0.832), before the
// minimum of 10 iterations.
TEST(Cgsm, LoopRestDecayAndMinimum) {
  std::vector<Instance> list;
  list.push_back(seg(0, 100, 1.0));
  list.push_back(seg(0, 100, 0.832));
  const auto rep = runMergeLoop(list, kScanNet.loop_rest, kScanNet, &clusterer(), kN);
  EXPECT_EQ(rep.merged, (std::vector<std::size_t>{0, 0, 0, 0, 1, 0, 0, 0, 0, 0}));
}

// IoU 39/161 = 0.242 < 0.25, weighted by (cos + 0.1) = 1.05 it is 0.254 ≥ 0.25.
TEST(Cgsm, LoopCosineWeighting) {
  MergeLoopConfig loop = kScanNet.loop_rest;
  loop.recall_decay = loop.iou_decay = loop.cosine_decay = 0;
  loop.min_iterations = 1;
  for (bool weighting : {true, false}) {
    loop.cosine_weighting = weighting;
    std::vector<Instance> list;
    list.push_back(seg(0, 100, 1.0));
    list.push_back(seg(61, 161, 0.95));
    runMergeLoop(list, loop, kScanNet, &clusterer(), kN);
    EXPECT_EQ(list.size(), weighting ? 1u : 2u);
  }
}

// R(small, large) = 1 while R(large, small) and IoU are 0.125: the symmetrised test merges.
TEST(Cgsm, LoopSymmetrisesRecall) {
  for (bool small_first : {true, false}) {
    std::vector<Instance> list;
    if (small_first) list.push_back(seg(0, 50));
    list.push_back(seg(0, 400));
    if (!small_first) list.push_back(seg(0, 50));
    runMergeLoop(list, kScanNet.loop_centred, kScanNet, &clusterer(), kN);
    EXPECT_EQ(list.size(), 1u) << small_first;
  }
}

// Between iterations the DBSCAN denoise and the size filter run.
TEST(Cgsm, LoopFiltersBetweenIterations) {
  std::vector<Instance> list;
  list.push_back(seg(0, 20));  // 20 ≤ 25: removed after the first iteration
  list.push_back(seg(1000, 1100));
  Instance noisy = makeSegment(unite(range(2000, 2100), range(4000, 4003)), feat(1), 0, false, 0);
  noisy.detection_sizes = {10};
  list.push_back(std::move(noisy));
  const auto rep = runMergeLoop(list, kScanNet.loop_centred, kScanNet, &clusterer(), kN);
  EXPECT_EQ(rep.instances_after, 2u);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].vertices, range(2000, 2100));
  // Replica loops do not denoise.
  std::vector<Instance> list2;
  Instance noisy2 = makeSegment(unite(range(2000, 2100), range(4000, 4003)), feat(1), 0, false, 0);
  noisy2.detection_sizes = {10};
  list2.push_back(std::move(noisy2));
  const CgsmConfig r = presets::replica().cgsm;
  runMergeLoop(list2, r.loop_centred, r, nullptr, kN);
  EXPECT_EQ(list2[0].size(), 103u);
}

TEST(Cgsm, LoopOnEmptyListIsSafe) {
  std::vector<Instance> list;
  const auto rep = runMergeLoop(list, kScanNet.loop_rest, kScanNet, &clusterer(), kN);
  EXPECT_EQ(rep.merged.size(), 10u);
  EXPECT_EQ(rep.instances_after, 0u);
}

// ---------------------------------------------------------------- A. shared vertices

// `base` over [a, b) with `extra` more detections over [a, c) (c ≤ b): counts 1 + extra there.
Instance detectedOften(VertexId a, VertexId b, VertexId c, int extra, double cosine) {
  Instance s = seg(a, b, cosine);
  for (int k = 0; k < extra; ++k) mergeInto(s, seg(a, c, cosine));
  s.detection_sizes = {10};
  return s;
}

// A wall [0, 300) that a bridging mask gave a bookshelf's [200, 300) once, and the bookshelf
// [200, 300) seen twice on its own.
std::vector<Instance> wallAndBookshelf(double between) {
  std::vector<Instance> list;
  list.push_back(detectedOften(0, 300, 200, 2, 1.0));
  list.push_back(detectedOften(200, 300, 300, 1, between));
  return list;
}

TEST(Cgsm, SharedVerticesOfDissimilarInstancesStayWithTheStrongerHolder) {
  auto list = wallAndBookshelf(0.85);
  EXPECT_EQ(keepSharedWithMostDetections(list, CgsmConfig{}, kN), 100u);
  EXPECT_EQ(list[0].vertices, range(0, 200));
  EXPECT_EQ(list[0].counts, std::vector<std::uint32_t>(200, 3));
  EXPECT_EQ(list[1].vertices, range(200, 300));
  EXPECT_EQ(list[0].detection_sizes, std::vector<std::uint32_t>{6});  // 10 × 200 / 300
  // Alike instances (cos 0.95 > 0.9) may be two pieces of one object: both keep the vertices.
  auto alike = wallAndBookshelf(0.95);
  EXPECT_EQ(keepSharedWithMostDetections(alike, CgsmConfig{}, kN), 0u);
  EXPECT_EQ(alike[0].vertices, range(0, 300));
}

// Giving up [100, 150) cuts the holder in two: it keeps its largest piece, [150, 300), and its
// detection sizes shrink with it (10 × 150 / 300), so the median rule does not delete it.
TEST(Cgsm, AHolderCutInPiecesBySharedVerticesKeepsItsLargestPiece) {
  std::vector<Instance> list;
  list.push_back(seg(0, 300, 1.0));
  list.push_back(detectedOften(100, 150, 150, 1, 0.5));
  EXPECT_EQ(keepSharedWithMostDetections(list, CgsmConfig{}, kN, &clusterer()), 50u);
  EXPECT_EQ(list[0].vertices, range(150, 300));
  EXPECT_EQ(list[0].detection_sizes, std::vector<std::uint32_t>{5});
  EXPECT_EQ(list[1].vertices, range(100, 150));
  // Without a clusterer both pieces stay.
  std::vector<Instance> plain;
  plain.push_back(seg(0, 300, 1.0));
  plain.push_back(detectedOften(100, 150, 150, 1, 0.5));
  keepSharedWithMostDetections(plain, CgsmConfig{}, kN);
  EXPECT_EQ(plain[0].vertices, unite(range(0, 100), range(150, 300)));
}

TEST(Cgsm, SharedVerticesWithEqualCountsStayWithBoth) {
  std::vector<Instance> list;
  list.push_back(seg(0, 200, 1.0));
  list.push_back(seg(100, 300, 0.5));
  EXPECT_EQ(keepSharedWithMostDetections(list, CgsmConfig{}, kN), 0u);
  EXPECT_EQ(list[0].vertices, range(0, 200));
  EXPECT_EQ(list[1].vertices, range(100, 300));
}

// The top holder decides: of three holders, one alike to it keeps the vertex, one dissimilar
// gives it up.
TEST(Cgsm, SharedVerticesAreJudgedAgainstTheirTopHolder) {
  std::vector<Instance> list;
  list.push_back(detectedOften(0, 100, 100, 2, 1.0));  // counts 3
  list.push_back(seg(50, 150, 0.97));                  // alike, counts 1
  list.push_back(seg(50, 250, 0.5));                   // dissimilar, counts 1
  EXPECT_EQ(keepSharedWithMostDetections(list, CgsmConfig{}, kN), 50u);
  EXPECT_EQ(list[0].vertices, range(0, 100));
  EXPECT_EQ(list[1].vertices, range(50, 150));
  EXPECT_EQ(list[2].vertices, range(100, 250));
  std::vector<Instance> bad;
  bad.push_back(seg(0, 10));
  EXPECT_THROW(keepSharedWithMostDetections(bad, CgsmConfig{}, 5), std::out_of_range);
}

// Through the shared vertices the loops join the two (the bookshelf is wholly in the wall, cos
// 0.85 passes the loops' floor); with exclusive_dissimilar they stay two objects.
TEST(Cgsm, HeavyMergeKeepsABridgedObjectOutOfTheOther) {
  for (const bool exclusive : {false, true}) {
    CgsmConfig c;
    c.exclusive_dissimilar = exclusive;
    Fixture f(c);
    const auto all = allVertices();
    f.cgsm.observe(all);
    f.cgsm.lightMerge(wallAndBookshelf(0.85), all);
    const auto rep = f.cgsm.heavyMerge(5);
    EXPECT_EQ(rep.exclusive_dropped, exclusive ? 100u : 0u);
    const auto& out = f.cgsm.instances();
    if (!exclusive) {
      ASSERT_EQ(out.size(), 1u);
      EXPECT_EQ(out[0].vertices, range(0, 300));
      continue;
    }
    ASSERT_EQ(out.size(), 2u);
    EXPECT_EQ(out[0].vertices, range(0, 200));
    EXPECT_EQ(out[1].vertices, range(200, 300));
  }
  EXPECT_FALSE(presets::scannet().cgsm.exclusive_dissimilar);
  EXPECT_FALSE(presets::replica().cgsm.exclusive_dissimilar);
  EXPECT_TRUE(presets::improved().cgsm.exclusive_dissimilar);
}

// ---------------------------------------------------------------- heavy merge and finish

TEST(Cgsm, HeavyMergeOnNothingIsSafe) {
  Fixture f;
  const auto rep = f.cgsm.heavyMerge(0);
  EXPECT_EQ(rep.instances_after, 0u);
  f.cgsm.finish();
  EXPECT_TRUE(f.cgsm.instances().empty());
}

// One-detection instances never exceed their median size: the clean-up removes them all, and
// the rest of the heavy merge runs on an empty list.
TEST(Cgsm, HeavyMergeWhenEverythingIsFiltered) {
  Fixture f;
  const auto all = allVertices();
  std::vector<Instance> s;
  s.push_back(seg(0, 100, 1.0, true, false));
  s.push_back(seg(1000, 1100, 1.0, false, false));
  f.cgsm.observe(all);
  f.cgsm.lightMerge(std::move(s), all);
  const auto rep = f.cgsm.heavyMerge(5);
  EXPECT_EQ(rep.instances_before, 2u);
  EXPECT_EQ(rep.after_cleanup, 0u);
  EXPECT_EQ(rep.instances_after, 0u);
  // The next frame seeds the list again.
  std::vector<Instance> t;
  t.push_back(seg(0, 100));
  f.cgsm.lightMerge(std::move(t), all);
  EXPECT_EQ(f.cgsm.instances().size(), 1u);
}

// Loop F runs on A followed by F: with nothing to merge the centred instance ends up last.
TEST(Cgsm, HeavyMergeAppendsTheCentredSetAfterTheRest) {
  Fixture f;
  const auto all = allVertices();
  std::vector<Instance> s;
  s.push_back(seg(0, 100, 1.0, true));
  s.push_back(seg(1000, 1100, 0.0, false));
  f.cgsm.observe(all);
  f.cgsm.lightMerge(std::move(s), all);
  const auto rep = f.cgsm.heavyMerge(5);
  EXPECT_EQ(rep.centred_set, 1u);
  EXPECT_EQ(rep.rest_set, 1u);
  ASSERT_EQ(f.cgsm.instances().size(), 2u);
  EXPECT_EQ(f.cgsm.instances()[0].vertices, range(1000, 1100));
  EXPECT_EQ(f.cgsm.instances()[1].vertices, range(0, 100));
  EXPECT_EQ(rep.loop_centred.merged.size(), 5u);
  EXPECT_EQ(rep.loop_rest.merged.size(), 10u);
  EXPECT_EQ(rep.loop_all.merged.size(), 5u);
}

// ScanNet end of scan: largest connected part, then more than 10 vertices.
TEST(Cgsm, FinishKeepsTheLargestComponentAndDropsSmallInstances) {
  CgsmConfig c;
  c.final_denoise = false;
  Fixture f(c);
  const auto all = allVertices();
  std::vector<Instance> s;
  s.push_back(makeSegment(unite(range(0, 100), range(1000, 1030)), feat(1), 0, false, 0));
  s.push_back(makeSegment(range(3000, 3010), feat(1), 0, false, 1));
  s.push_back(makeSegment(range(4000, 4011), feat(1), 0, false, 2));
  f.cgsm.lightMerge(std::move(s), all);
  EXPECT_EQ(f.cgsm.finish(), 3u);
  ASSERT_EQ(f.cgsm.instances().size(), 2u);
  EXPECT_EQ(f.cgsm.instances()[0].vertices, range(0, 100));
  EXPECT_EQ(f.cgsm.instances()[1].size(), 11u);
}

TEST(Cgsm, FinishReplicaFiltersByVisibility) {
  Fixture f(presets::replica().cgsm);
  const auto all = allVertices();
  std::vector<Instance> s;
  s.push_back(makeSegment(range(0, 100), feat(1), 0, false, 0));
  s.push_back(makeSegment(range(1000, 1100), feat(1), 0, false, 1));
  f.cgsm.lightMerge(std::move(s), all);
  const auto half = range(0, 50);
  for (int k = 0; k < 11; ++k) f.cgsm.observe(half.ids());  // 1/11 < 0.1 on [0, 50)
  f.cgsm.finish();
  ASSERT_EQ(f.cgsm.instances().size(), 2u);
  EXPECT_EQ(f.cgsm.instances()[0].vertices, range(50, 100));
  EXPECT_EQ(f.cgsm.instances()[1].size(), 100u);
}

TEST(Cgsm, FeatureCosine) {
  EXPECT_FLOAT_EQ(featureCosine(feat(0.3), feat(1.0)), 0.3f);
  EXPECT_FLOAT_EQ(featureCosine({}, {}), 1.0f);  // no features: geometry decides
  const std::vector<float> zero{0, 0};
  EXPECT_FLOAT_EQ(featureCosine(zero, feat(1.0)), 0.0f);
}

// Without features (dimension 0) instances merge on geometry alone.
TEST(Cgsm, LightMergeWithoutFeatures) {
  Fixture f;
  const auto all = allVertices();
  std::vector<Instance> a;
  a.push_back(makeSegment(range(0, 100), {}, 0, false, 0));
  f.cgsm.lightMerge(std::move(a), all);
  std::vector<Instance> b;
  b.push_back(makeSegment(range(10, 110), {}, 1, false, 1));
  f.cgsm.lightMerge(std::move(b), all);
  EXPECT_EQ(f.cgsm.instances().size(), 1u);
}

// --- the improved merge's options --------------------------------------------------------

FrameVisibilityBits seenIn(const std::vector<VertexSet>& frames) {
  FrameVisibilityBits bits(kN, frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f)
    bits.add(frames[f].ids(), static_cast<std::uint32_t>(f));
  return bits;
}

TEST(Cgsm, FrameVisibilityBitsCountFramesOfAMask) {
  const FrameVisibilityBits bits = seenIn({range(0, 10), range(5, 15), range(0, 3)});
  const std::vector<std::uint32_t> all{0, 1, 2}, second{1};
  EXPECT_EQ(bits.countIn(2, bits.mask(all)), 2u);
  EXPECT_EQ(bits.countIn(7, bits.mask(all)), 2u);
  EXPECT_EQ(bits.countIn(12, bits.mask(all)), 1u);
  EXPECT_EQ(bits.countIn(20, bits.mask(all)), 0u);
  EXPECT_TRUE(bits.seenIn(12, bits.mask(second)));
  EXPECT_FALSE(bits.seenIn(2, bits.mask(second)));
  FrameVisibilityBits many(10, 130);  // masks of more than one word
  const std::vector<VertexId> v{3};
  many.add(v, 129);
  const std::vector<std::uint32_t> last{129};
  EXPECT_EQ(many.countIn(3, many.mask(last)), 1u);
  EXPECT_THROW(many.add(v, 130), std::out_of_range);
}

// Two fragments of one object, each detected once (frames 0 and 5), share vertices 50–99; every
// vertex was visible in all 11 frames. The official ratio, 1 detection / 11 frames < 0.1, drops
// every vertex of both; over each fragment's own frame it is 1, and both keep theirs.
TEST(Cgsm, VisibilityRatioOverOwnFramesKeepsSharedVertices) {
  std::vector<VertexSet> frames(11, range(0, 200));
  const FrameVisibilityBits bits = seenIn(frames);
  std::vector<Instance> official{seg(0, 100, 1.0, false, true, 0), seg(50, 150, 1.0, false, true, 5)};
  std::vector<Instance> own = official;
  filterByVisibility(official, std::vector<std::uint32_t>(kN, 11), 0.1);
  EXPECT_TRUE(official[0].empty());
  EXPECT_TRUE(official[1].empty());
  filterByOwnVisibility(own, bits, 0.1);
  EXPECT_EQ(own[0].vertices, range(0, 100));
  EXPECT_EQ(own[1].vertices, range(50, 150));
}

// Fragment i (0–99) was detected in frame 0, which saw only 0–99; fragment j (70–269) in frame
// 1, which saw only 70–269. On all vertices R = 0.3 / 0.15 and IoU 30/270: never merged. On what
// each could see of the other (30 vertices each way) R = 1: merged.
TEST(Cgsm, LoopOnCoObservedVerticesMergesFragmentsOfDifferentViews) {
  const FrameVisibilityBits bits = seenIn({range(0, 100), range(70, 270)});
  const std::vector<Instance> pair{seg(0, 100, 1.0, false, true, 0), seg(70, 270, 1.0, false, true, 1)};
  std::vector<Instance> official = pair;
  runMergeLoop(official, kScanNet.loop_centred, kScanNet, &clusterer(), kN, &bits);
  EXPECT_EQ(official.size(), 2u);
  CgsmConfig co = kScanNet;
  co.heavy_overlap = "co_observed";
  std::vector<Instance> merged = pair;
  runMergeLoop(merged, co.loop_centred, co, &clusterer(), kN, &bits);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].vertices, range(0, 270));
  std::vector<Instance> none = pair;
  EXPECT_THROW(runMergeLoop(none, co.loop_centred, co, &clusterer(), kN), std::invalid_argument);
}

// Two distinct objects sharing a 5-vertex seam, both wholly visible in both frames: co-observed
// ratios are the plain ones (R 0.05, IoU 0.025), so they stay apart. And ratios whose
// denominator has fewer than co_observed_min vertices do not count.
TEST(Cgsm, LoopOnCoObservedVerticesKeepsDistinctObjectsApart) {
  CgsmConfig co = kScanNet;
  co.heavy_overlap = "co_observed";
  const FrameVisibilityBits both = seenIn({range(0, 200), range(0, 200)});
  std::vector<Instance> seam{seg(0, 100, 1.0, false, true, 0), seg(95, 200, 1.0, false, true, 1)};
  runMergeLoop(seam, co.loop_centred, co, &clusterer(), kN, &both);
  EXPECT_EQ(seam.size(), 2u);
  // i saw by j's frame: 10 vertices (< 25), so R_ij, R_ji and the IoU are not counted.
  const FrameVisibilityBits apart = seenIn({range(0, 100), range(90, 290)});
  std::vector<Instance> few{seg(0, 100, 1.0, false, true, 0), seg(90, 290, 1.0, false, true, 1)};
  runMergeLoop(few, co.loop_centred, co, &clusterer(), kN, &apart);
  EXPECT_EQ(few.size(), 2u);
  co.co_observed_min = 5;
  runMergeLoop(few, co.loop_centred, co, &clusterer(), kN, &apart);
  EXPECT_EQ(few.size(), 1u);
}

TEST(Cgsm, FrameOptionsNeedTheFrameCount) {
  CgsmConfig co = kScanNet;
  co.heavy_overlap = "co_observed";
  EXPECT_THROW(Cgsm(kN, co, clusterer(), clusterer()), std::invalid_argument);
  CgsmConfig own = kScanNet;
  own.visibility_frames = "own";
  EXPECT_THROW(Cgsm(kN, own, clusterer(), clusterer()), std::invalid_argument);
  Cgsm cgsm(kN, co, clusterer(), clusterer(), 3);
  cgsm.observe(range(0, 10).ids(), 2);
  EXPECT_EQ(cgsm.visibleCount()[5], 1u);
}

}  // namespace
}  // namespace og
