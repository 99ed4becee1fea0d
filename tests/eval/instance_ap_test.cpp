#include <gtest/gtest.h>

#include <cmath>

#include "og/core/error.hpp"
#include "og/eval/ground_truth_input.hpp"
#include "og/eval/instance_ap.hpp"
#include "og/io/ground_truth.hpp"
#include "instance_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

using testing::baseScene;
using testing::range;

VertexSet join(const VertexSet& a, const VertexSet& b) { return setUnion(a, b); }

TEST(EvaluatorOverlaps, MatchNumpyArangeBitForBit) {
  const auto& o = evaluatorOverlaps();
  ASSERT_EQ(o.size(), 10u);
  EXPECT_EQ(o[0], 0.5);
  EXPECT_EQ(o[1], 0.55);
  EXPECT_EQ(o[2], 0.6000000000000001);
  EXPECT_NE(o[2], 0.6);
  EXPECT_EQ(o[6], 0.8000000000000003);
  EXPECT_EQ(o[8], 0.9000000000000004);
  EXPECT_EQ(o[9], 0.25);
}

TEST(EvaluatorAp, HandComputedCurves) {
  const auto ap = [](std::vector<double> scores, std::vector<std::uint8_t> truth, std::size_t fn) {
    return evaluatorAveragePrecision(scores, truth, fn);
  };
  EXPECT_DOUBLE_EQ(ap({1.0}, {1}, 0), 1.0);
  // A false positive ranked above the true positive: the evaluator's curve gives 1/4.
  EXPECT_DOUBLE_EQ(ap({0.5, 0.9}, {1, 0}, 0), 0.25);
  // … ranked below it costs nothing.
  EXPECT_DOUBLE_EQ(ap({0.9, 0.5}, {1, 0}, 0), 1.0);
  // One found, one missed.
  EXPECT_DOUBLE_EQ(ap({0.8}, {1}, 1), 0.5);
  // Equal scores form one threshold.
  EXPECT_DOUBLE_EQ(ap({0.7, 0.7}, {1, 0}, 0), 0.75);
  EXPECT_DOUBLE_EQ(ap({}, {}, 2), 0.0);
  EXPECT_THROW(ap({1.0}, {}, 0), std::invalid_argument);
}

TEST(InstanceAp, PerfectPredictionsScoreOne) {
  InstanceScene s = baseScene();
  s.predictions = {{range(0, 150), 2, 1.0}, {range(150, 350), 4, 0.7}, {range(350, 650), 1, 1.0}};
  const auto r = testing::runScene(s);
  ASSERT_EQ(r.classes.size(), 2u);  // wall and floor are left out
  EXPECT_DOUBLE_EQ(r.ap, 1.0);
  EXPECT_DOUBLE_EQ(r.ap50, 1.0);
  EXPECT_DOUBLE_EQ(r.ap25, 1.0);
  EXPECT_EQ(testing::classResult(r, "chair").gt_instances, 1u);
  EXPECT_EQ(testing::classResult(r, "chair").predictions, 1u);
}

TEST(InstanceAp, FalsePositiveAboveTheTruePositiveGivesTheEvaluatorsValue) {
  InstanceScene s = baseScene();
  s.predictions = {{range(0, 150), 2, 0.5},
                   {range(150, 350), 4, 1.0},
                   {range(150, 270), 2, 0.9}};  // "chair" on table vertices: a false positive
  const auto r = testing::runScene(s);
  EXPECT_DOUBLE_EQ(testing::classResult(r, "chair").ap, 0.25);
  EXPECT_DOUBLE_EQ(testing::classResult(r, "chair").ap50, 0.25);
  EXPECT_DOUBLE_EQ(testing::classResult(r, "chair").ap25, 0.25);
  EXPECT_DOUBLE_EQ(testing::classResult(r, "table").ap, 1.0);
  EXPECT_DOUBLE_EQ(r.ap, 0.625);
}

TEST(InstanceAp, PredictionsOnVoidAreNotFalsePositives) {
  for (const VertexSet& region : {range(650, 770), range(350, 470)}) {  // unannotated; wall
    InstanceScene s = baseScene();
    s.predictions = {{range(0, 150), 2, 0.5}, {region, 2, 0.9}};
    EXPECT_DOUBLE_EQ(testing::classResult(testing::runScene(s), "chair").ap, 1.0);
  }
  // 60 % void: ignored while 0.6 > threshold (0.5, 0.55, 0.25), a false positive from 0.6 on.
  InstanceScene s = baseScene();
  s.predictions = {{range(0, 150), 2, 0.5}, {join(range(650, 710), range(150, 190)), 2, 0.9}};
  const auto r = testing::runScene(s);
  const auto& c = testing::classResult(r, "chair");
  EXPECT_DOUBLE_EQ(c.ap_per_overlap[0], 1.0);
  EXPECT_DOUBLE_EQ(c.ap_per_overlap[1], 1.0);
  for (std::size_t i = 2; i < 9; ++i) EXPECT_DOUBLE_EQ(c.ap_per_overlap[i], 0.25) << i;
  EXPECT_NEAR(c.ap, 3.75 / 9.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.ap50, 1.0);
  EXPECT_DOUBLE_EQ(c.ap25, 1.0);
}

TEST(InstanceAp, MinimumRegionSize) {
  // A chair of 80 vertices is below the 100-vertex minimum: not evaluated; a prediction that
  // mostly covers it is neither a hit nor a false positive; an 80-vertex prediction is dropped.
  InstanceScene s = baseScene();
  for (VertexId v = 0; v < 150; ++v) s.gt_instance[v] = v < 80 ? 4 : 0;
  s.gt_class[4] = 2;
  s.predictions = {{range(0, 80), 2, 1.0}, {range(0, 120), 2, 0.9}, {range(150, 350), 4, 1.0}};
  auto r = testing::runScene(s);
  EXPECT_TRUE(std::isnan(testing::classResult(r, "chair").ap));
  EXPECT_EQ(testing::classResult(r, "chair").gt_instances, 0u);
  EXPECT_EQ(testing::classResult(r, "chair").predictions, 1u);
  EXPECT_DOUBLE_EQ(r.ap, 1.0);  // the NaN class is left out of the mean

  InstanceEvalConfig small;
  small.min_region_size = 50;
  r = testing::runScene(s, small);
  EXPECT_EQ(testing::classResult(r, "chair").gt_instances, 1u);
  EXPECT_DOUBLE_EQ(testing::classResult(r, "chair").ap, 1.0);  // both match; the second is a lower-scored FP

  // A 99-vertex prediction of a real chair is dropped: the chair is missed.
  InstanceScene t = baseScene();
  t.predictions = {{range(0, 99), 2, 1.0}};
  EXPECT_DOUBLE_EQ(testing::classResult(testing::runScene(t), "chair").ap, 0.0);
}

TEST(InstanceAp, SecondMatchIsAFalsePositiveAndTheGtKeepsTheHigherScore) {
  // pred 1 = chair A (0.6); pred 2 = 120 of its 150 vertices (overlap 0.8, score 0.9).
  InstanceScene s = baseScene();
  s.predictions = {{range(0, 150), 2, 0.6}, {range(0, 120), 2, 0.9}};
  const auto r = testing::runScene(s);
  const auto& c = testing::classResult(r, "chair");
  for (std::size_t i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(c.ap_per_overlap[i], 1.0) << i;
  for (std::size_t i = 6; i < 9; ++i) EXPECT_DOUBLE_EQ(c.ap_per_overlap[i], 0.25) << i;
  EXPECT_DOUBLE_EQ(c.ap_per_overlap[9], 1.0);
  EXPECT_NEAR(c.ap, 6.75 / 9.0, 1e-12);
}

TEST(InstanceAp, ClassAgnosticUsesEveryEvaluatedInstance) {
  InstanceScene s = baseScene();
  s.predictions = {{range(0, 150), 999, 1.0},
                   {range(150, 350), 7, 1.0},
                   {range(350, 650), 1, 1.0},
                   {range(650, 800), 2, 0.9}};  // unannotated: void (benchmark)
  InstanceEvalConfig config;
  config.class_agnostic = true;
  config.agnostic_ground_truth = "benchmark";
  const auto r = testing::runScene(s, config);
  ASSERT_EQ(r.classes.size(), 1u);
  EXPECT_EQ(r.classes[0].name, "object");
  EXPECT_EQ(r.classes[0].gt_instances, 2u);  // the wall instance is void
  EXPECT_DOUBLE_EQ(r.ap, 1.0);
  config.exclude_classes.clear();
  const auto all = testing::runScene(s, config);
  EXPECT_EQ(all.classes[0].gt_instances, 3u);
  EXPECT_DOUBLE_EQ(all.ap, 1.0);

  // The paper's ground truth: the 200 unannotated vertices are a fourth instance. The last
  // prediction covers 150 of them, IoU 0.75: a hit up to the threshold 0.70, then a false
  // positive ranked below three hits with one miss, whose curve gives 3/4. AP = (5 + 4·3/4)/9.
  config.agnostic_ground_truth = "paper";
  const auto paper = testing::runScene(s, config);
  EXPECT_EQ(paper.classes[0].gt_instances, 4u);
  EXPECT_DOUBLE_EQ(paper.ap50, 1.0);
  EXPECT_DOUBLE_EQ(paper.ap25, 1.0);
  EXPECT_DOUBLE_EQ(paper.classes[0].ap_per_overlap[5], 0.75);
  EXPECT_NEAR(paper.ap, 8.0 / 9.0, 1e-12);
}

TEST(InstanceAp, ScenesArePooled) {
  InstanceScene a = baseScene(), b = baseScene();
  a.gt_class = b.gt_class = {{1, 2}};  // only the chairs have a class
  a.predictions = {{range(0, 150), 2, 1.0}};
  b.name = "other";
  const std::vector<InstanceScene> scenes{a, b};
  const auto r = evaluateInstances(scenes, testing::instanceTable());
  EXPECT_EQ(r.scenes, 2u);
  EXPECT_EQ(testing::classResult(r, "chair").gt_instances, 2u);
  EXPECT_DOUBLE_EQ(r.ap, 0.5);
  EXPECT_TRUE(std::isnan(testing::classResult(r, "table").ap));
}

TEST(InstanceAp, VertexOutsideTheSceneIsAnInputError) {
  InstanceScene s = baseScene();
  s.predictions = {{range(800, 900), 2, 1.0}};
  EXPECT_THROW(testing::runScene(s), InputError);
}

TEST(InstanceAp, ScanNetSceneGroundTruthAsPredictionsScoresOne) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_ins_label_all.npy");
  const auto gt = loadSceneGroundTruth(testing::dataDir() / "scannet-scene0000", "scene0000_00");
  ASSERT_EQ(gt.instance.size(), 81369u);
  InstanceScene s;
  s.name = gt.scene;
  s.gt_instance = gt.instance;
  s.gt_class = majorityClassPerInstance(gt.instance, gt.semantic);
  std::map<std::uint32_t, std::vector<VertexId>> members;
  for (std::size_t v = 0; v < gt.instance.size(); ++v)
    if (gt.instance[v] != 0) members[gt.instance[v]].push_back(static_cast<VertexId>(v));
  for (auto& [id, ids] : members)
    s.predictions.push_back({VertexSet::fromSorted(std::move(ids)), s.gt_class[id], 1.0});
  const auto r = evaluateInstances(std::span<const InstanceScene>(&s, 1),
                                   builtinClassTable("nyu40"));
  std::size_t evaluated = 0;
  for (const auto& c : r.classes) evaluated += c.gt_instances;
  EXPECT_GT(evaluated, 20u);
  EXPECT_DOUBLE_EQ(r.ap, 1.0);
  EXPECT_DOUBLE_EQ(r.ap50, 1.0);
  EXPECT_DOUBLE_EQ(r.ap25, 1.0);
  InstanceEvalConfig agnostic;
  agnostic.class_agnostic = true;
  agnostic.agnostic_ground_truth = "benchmark";
  EXPECT_DOUBLE_EQ(
      evaluateInstances(std::span<const InstanceScene>(&s, 1), builtinClassTable("nyu40"), agnostic)
          .ap,
      1.0);
  // The paper's class-agnostic ground truth also has the unannotated vertices as one instance.
  std::vector<VertexId> unannotated;
  for (std::size_t v = 0; v < gt.instance.size(); ++v)
    if (gt.instance[v] == 0) unannotated.push_back(static_cast<VertexId>(v));
  agnostic.agnostic_ground_truth = "paper";
  const auto scoreOf = [&](const InstanceScene& scene) {
    return evaluateInstances(std::span<const InstanceScene>(&scene, 1), builtinClassTable("nyu40"),
                             agnostic);
  };
  EXPECT_LT(scoreOf(s).ap50, 1.0);
  s.predictions.push_back({VertexSet::fromSorted(std::move(unannotated)), 0, 1.0});
  const auto paper = scoreOf(s);
  EXPECT_DOUBLE_EQ(paper.ap, 1.0);
  EXPECT_DOUBLE_EQ(paper.ap50, 1.0);
  EXPECT_DOUBLE_EQ(paper.ap25, 1.0);
}

}  // namespace
}  // namespace og
