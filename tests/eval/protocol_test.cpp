// The evaluation protocols: where the paper's conventions and the benchmark's change a score,
// on hand-made predictions with hand-derived values.
#include <gtest/gtest.h>

#include "og/core/error.hpp"
#include "og/eval/instance_ap.hpp"
#include "og/eval/protocol.hpp"
#include "og/eval/semantic.hpp"
#include "instance_fixtures.hpp"

namespace og {
namespace {

using testing::range;

InstanceScene scene() { return testing::baseScene(); }

const ClassAp& chair(const InstanceApResult& r) { return testing::classResult(r, "chair"); }

TEST(EvalProtocol, NamesAndRules) {
  EXPECT_EQ(evalProtocolFromName("paper"), EvalProtocol::Paper);
  EXPECT_EQ(evalProtocolFromName("benchmark"), EvalProtocol::Benchmark);
  EXPECT_EQ(evalProtocolName(EvalProtocol::Benchmark), "benchmark");
  try {
    evalProtocolFromName("official");
    FAIL() << "no error for an unknown protocol";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("paper or benchmark"), std::string::npos) << e.what();
  }
  const ProtocolRules paper = protocolRules(EvalProtocol::Paper);
  EXPECT_TRUE(paper.unit_confidence && paper.instance_temperature && paper.scannet20_semantics &&
              paper.paint_in_map_order && paper.agnostic_before_ifa);
  EXPECT_EQ(paper.agnostic_ground_truth, "paper");
  const ProtocolRules bench = protocolRules(EvalProtocol::Benchmark);
  EXPECT_FALSE(bench.unit_confidence || bench.instance_temperature || bench.scannet20_semantics ||
               bench.paint_in_map_order || bench.agnostic_before_ifa);
  EXPECT_EQ(bench.agnostic_ground_truth, "benchmark");
}

// The chair is found (confidence 0.4) and a chair is also predicted on the table (0.9).
// Ranked by confidence the false positive comes first: AP = 1/4 at every overlap. With the
// paper's confidence 1.0 for all, both form one threshold: precision 1/2, recall 1, and the
// evaluator's curve gives r·(1 + p)/2 = 3/4.
TEST(EvalProtocol, UnitConfidencesChangeTheCurve) {
  InstanceScene ranked = scene();
  ranked.predictions = {{range(0, 150), 2, 0.4}, {range(150, 350), 2, 0.9}};
  InstanceScene unit = ranked;
  for (auto& p : unit.predictions) p.confidence = 1.0;
  const ClassAp a = chair(testing::runScene(ranked)), b = chair(testing::runScene(unit));
  EXPECT_DOUBLE_EQ(a.ap50, 0.25);
  EXPECT_DOUBLE_EQ(a.ap25, 0.25);
  EXPECT_DOUBLE_EQ(a.ap, 0.25);
  EXPECT_DOUBLE_EQ(b.ap50, 0.75);
  EXPECT_DOUBLE_EQ(b.ap25, 0.75);
  EXPECT_DOUBLE_EQ(b.ap, 0.75);
}

// Predictions exactly on the chair, on the wall and on the unannotated vertices, all at 1.0.
// benchmark: the wall and the unannotated vertices are void, so those two predictions are
// ignored; GT = {chair, table}: one found, one missed → AP 1/2. paper: GT = {unannotated, chair,
// table, wall}: three found, the table missed → precision 1, recall 3/4 → AP 3/4.
TEST(EvalProtocol, ClassAgnosticGroundTruth) {
  InstanceScene s = scene();
  s.predictions = {{range(0, 150), 2, 1.0}, {range(350, 650), 2, 1.0}, {range(650, 850), 2, 1.0}};
  InstanceEvalConfig config;
  config.class_agnostic = true;
  config.agnostic_ground_truth = "benchmark";
  const InstanceApResult bench = testing::runScene(s, config);
  EXPECT_DOUBLE_EQ(bench.ap50, 0.5);
  EXPECT_DOUBLE_EQ(bench.ap25, 0.5);
  EXPECT_DOUBLE_EQ(bench.ap, 0.5);
  ASSERT_EQ(bench.classes.size(), 1u);
  EXPECT_EQ(bench.classes[0].gt_instances, 2u);
  config.agnostic_ground_truth = "paper";
  const InstanceApResult paper = testing::runScene(s, config);
  EXPECT_DOUBLE_EQ(paper.ap50, 0.75);
  EXPECT_DOUBLE_EQ(paper.ap25, 0.75);
  EXPECT_DOUBLE_EQ(paper.ap, 0.75);
  EXPECT_EQ(paper.classes[0].gt_instances, 4u);
  // The default is the paper's.
  InstanceEvalConfig defaults;
  defaults.class_agnostic = true;
  EXPECT_DOUBLE_EQ(testing::runScene(s, defaults).ap50, 0.75);
}

// The paper's ground truth takes instance ids modulo 1000 (benchmark files hold class·1000 +
// instance): ids 1001 and 2001 are one instance there, two of 100 vertices each otherwise. A
// prediction over both has IoU 1 with the merged one, 1/2 (not > 0.5) with each of the two.
TEST(EvalProtocol, PaperGroundTruthTakesIdsModuloThousand) {
  InstanceScene s;
  s.name = "ids";
  s.gt_instance.assign(200, 1001);
  for (VertexId v = 100; v < 200; ++v) s.gt_instance[v] = 2001;
  s.gt_class = {{1001, 2}, {2001, 4}};
  s.predictions = {{range(0, 200), 2, 1.0}};
  InstanceEvalConfig config;
  config.class_agnostic = true;
  const InstanceApResult paper = testing::runScene(s, config);
  EXPECT_EQ(paper.classes[0].gt_instances, 1u);
  EXPECT_DOUBLE_EQ(paper.ap50, 1.0);
  config.agnostic_ground_truth = "benchmark";
  const InstanceApResult bench = testing::runScene(s, config);
  EXPECT_EQ(bench.classes[0].gt_instances, 2u);
  EXPECT_DOUBLE_EQ(bench.ap50, 0.0);
  // At 0.25 the prediction matches the first instance; the second is missed: AP 1/2.
  EXPECT_DOUBLE_EQ(bench.ap25, 0.5);
}

// Two overlapping instances, the small one (class 2, vertices 0–3) before the large one (class
// 4, 0–9); ground truth 0–3 class 2, 4–9 class 4. Largest first keeps the small one on top:
// perfect. Map order lets the large one overwrite it: class 4 IoU 6/10, class 2 IoU 0 → mIoU 0.3.
TEST(EvalProtocol, PaintingOrderChangesSemanticScores) {
  const ClassTable t("test", {{2, "chair"}, {4, "table"}});
  const std::vector<std::uint32_t> gt{2, 2, 2, 2, 4, 4, 4, 4, 4, 4};
  const std::vector<std::int64_t> largest_first{2, 2, 2, 2, 4, 4, 4, 4, 4, 4};
  const std::vector<std::int64_t> map_order(10, 4);
  SemanticEvalConfig config;
  config.fill = "none";
  config.ignore = "none";
  EXPECT_DOUBLE_EQ(evaluateSemantic(largest_first, gt, {}, t, config).miou, 1.0);
  const SemanticResult r = evaluateSemantic(map_order, gt, {}, t, config);
  EXPECT_DOUBLE_EQ(r.miou, 0.3);
  EXPECT_DOUBLE_EQ(r.macc, 0.5);
}

TEST(EvalProtocol, SemanticTruthOfAScanNetScan) {
  SceneGroundTruth gt;
  gt.source = "scan";
  gt.semantic = {2, 5, 0};    // ScanNet200 ids of the scan's labels table
  gt.nyu40 = {5, 4, 0};       // their NYU40 ids
  gt.classes = {{2, "chair"}, {5, "bed"}};
  const SemanticTruth paper = semanticTruth(gt, EvalProtocol::Paper, "");
  EXPECT_EQ(paper.table.source(), "scannet20");
  EXPECT_EQ(paper.ids, gt.nyu40);
  const SemanticTruth bench = semanticTruth(gt, EvalProtocol::Benchmark, "");
  EXPECT_EQ(bench.table.size(), 2u);
  EXPECT_EQ(bench.ids, gt.semantic);
  // An explicit NYU40-id table scores the NYU40 ids under either protocol; another its own ids.
  EXPECT_EQ(semanticTruth(gt, EvalProtocol::Benchmark, "scannet20").ids, gt.nyu40);
  EXPECT_EQ(semanticTruth(gt, EvalProtocol::Paper, "scannet200").ids, gt.semantic);
  // Without NYU40 ids (ScanNet arrays already hold them as `semantic`): the fallback table.
  SceneGroundTruth arrays;
  arrays.semantic = {5, 4};
  const SemanticTruth a = semanticTruth(arrays, EvalProtocol::Paper, "");
  EXPECT_EQ(a.table.source(), "scannet20");
  EXPECT_EQ(a.ids, arrays.semantic);
}

}  // namespace
}  // namespace og
