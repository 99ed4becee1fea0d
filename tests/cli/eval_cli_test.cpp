#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "og/eval/ground_truth_input.hpp"
#include "og/eval/prediction_layout.hpp"
#include "og/io/ground_truth.hpp"
#include "og/io/npy.hpp"
#include "testing.hpp"

namespace og {
namespace {

using testing::runCli;

template <class T>
void writeArray(const std::filesystem::path& file, const std::vector<T>& values,
                std::vector<std::size_t> shape) {
  writeNpy(file, NpyArray::from<T>(values, std::move(shape)));
}

using testing::contains;

// Runs of spaces as one, so table checks do not depend on column widths.
std::string squash(const std::string& text) {
  std::string out;
  for (char c : text)
    if (c != ' ' || out.empty() || out.back() != ' ') out += c;
  return out;
}

// The hand case of the semantic tests: ScanNet20 ids, mIoU 19/56 with the official protocol.
struct SemanticFiles {
  testing::TempDir dir;
  SemanticFiles() {
    writeArray<std::uint32_t>(dir / "gt.npy", {5, 5, 5, 5, 3, 3, 1, 1, 0, 13}, {10});
    writeArray<std::int32_t>(dir / "pred.npy", {5, 5, 5, 3, 3, 7, 5, 5, 5, 3}, {10});
    writeArray<std::int32_t>(dir / "short.npy", {5, 5}, {2});
  }
};

TEST(EvalCli, HelpListsTheProtocols) {
  const auto r = runCli({"eval", "--help"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "semantic")) << r.out;
  EXPECT_TRUE(contains(r.out, "instance")) << r.out;
  EXPECT_EQ(runCli({"eval"}).exit_code, 2);
  EXPECT_TRUE(contains(runCli({"eval", "instance", "--help"}).out, "--class-agnostic"));
}

TEST(EvalCli, SemanticPrintsTheTableAndWritesJson) {
  SemanticFiles f;
  const auto json = (f.dir / "out/metrics.json").string();
  std::filesystem::create_directories(f.dir / "out");
  const auto r = runCli({"eval", "semantic", "--pred", (f.dir / "pred.npy").string(),
                         "--gt-semantic", (f.dir / "gt.npy").string(), "--fill", "none",
                         "--classes", "scannet20", "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(squash(r.out), "mIoU 0.339 F-mIoU 0.369 mAcc 0.625 pAcc 0.667")) << r.out;
  EXPECT_TRUE(contains(r.out, "chair")) << r.out;
  const auto j = nlohmann::json::parse(testing::readFileBytes(json));
  EXPECT_DOUBLE_EQ(j["miou"].get<double>(), 19.0 / 56.0);
  EXPECT_DOUBLE_EQ(j["fmiou"].get<double>(), 31.0 / 84.0);
  EXPECT_EQ(j["kind"], "semantic");
  EXPECT_EQ(j["config"]["fill"], "none");
}

TEST(EvalCli, SemanticErrorsExitTwo) {
  SemanticFiles f;
  auto r = runCli({"eval", "semantic", "--pred", (f.dir / "short.npy").string(), "--gt-semantic",
                   (f.dir / "gt.npy").string(), "--fill", "none"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "2 vertices")) << r.err;
  EXPECT_TRUE(contains(r.err, "has 10")) << r.err;

  r = runCli({"eval", "semantic", "--pred", (f.dir / "nope.npy").string(), "--gt-semantic",
              (f.dir / "gt.npy").string(), "--fill", "none"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "nope.npy")) << r.err;

  r = runCli({"eval", "semantic", "--pred", (f.dir / "pred.npy").string(), "--gt-semantic",
              (f.dir / "gt.npy").string()});  // the default fill needs positions
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--positions")) << r.err;

  r = runCli({"eval", "semantic", "--pred", (f.dir / "pred.npy").string(), "--gt-semantic",
              (f.dir / "gt.npy").string(), "--fill", "none", "--classes", "scannet21"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "built-in")) << r.err;

  r = runCli({"eval", "semantic", "--pred", (f.dir / "pred.npy").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--gt")) << r.err;
  EXPECT_FALSE(std::filesystem::exists(f.dir / "partial.json"));
}

// Two chairs (150 and 120 vertices) and 30 unannotated vertices.
struct InstanceFiles {
  testing::TempDir dir;
  InstanceFiles() {
    std::filesystem::create_directories(dir / "gt");
    std::vector<std::uint32_t> ins(300, 0), sem(300, 0);
    for (std::uint32_t v = 0; v < 270; ++v) {
      ins[v] = v < 150 ? 1 : 2;
      sem[v] = 5;
    }
    writeArray<std::uint32_t>(dir / "gt/sceneA_ins_label_all.npy", ins, {300});
    writeArray<std::uint32_t>(dir / "gt/sceneA_sem_label_all.npy", sem, {300});
    std::vector<VertexId> a, b;
    for (VertexId v = 0; v < 270; ++v) (v < 150 ? a : b).push_back(v);
    const std::vector<InstancePrediction> preds{{VertexSet::fromSorted(a), 5, 0.9},
                                                {VertexSet::fromSorted(b), 5, 0.8}};
    writeInstancePredictions(dir / "pred", "sceneA", preds, 300);
    writeInstancePredictions(dir / "short", "sceneA", preds, 280);
  }
};

TEST(EvalCli, InstancePerfectPredictionsScoreOne) {
  InstanceFiles f;
  const auto json = (f.dir / "ap.json").string();
  auto r = runCli({"eval", "instance", "--pred", (f.dir / "pred").string(), "--gt",
                   (f.dir / "gt").string(), "--classes", "nyu40", "--json", json});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(squash(r.out), "average 1.000 1.000 1.000")) << r.out;
  const auto j = nlohmann::json::parse(testing::readFileBytes(json));
  EXPECT_DOUBLE_EQ(j["ap"].get<double>(), 1.0);
  EXPECT_EQ(j["scene_names"][0], "sceneA");
  EXPECT_EQ(j["classes"].size(), 38u);  // NYU40 without wall and floor

  r = runCli({"eval", "instance", "--pred", (f.dir / "pred").string(), "--gt-instance",
              (f.dir / "gt/sceneA_ins_label_all.npy").string(), "--class-agnostic"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "object")) << r.out;
  EXPECT_TRUE(contains(squash(r.out), "average 1.000 1.000 1.000")) << r.out;
}

// Chair 0–149, wall 150–299, unannotated 300–449; one prediction, on the chair. The paper's
// class-agnostic ground truth also counts the wall and the unannotated vertices: 1 of 3 found,
// AP = (1/3)·(1 + 1)/2. The benchmark's voids them: 1 of 1.
TEST(EvalCli, ClassAgnosticGroundTruthFollowsTheProtocol) {
  testing::TempDir dir;
  std::vector<std::uint32_t> ins(450, 0), sem(450, 0);
  for (std::uint32_t v = 0; v < 300; ++v) {
    ins[v] = v < 150 ? 1 : 2;
    sem[v] = v < 150 ? 5 : 1;  // NYU40 chair, wall
  }
  writeArray<std::uint32_t>(dir / "ins.npy", ins, {450});
  writeArray<std::uint32_t>(dir / "sem.npy", sem, {450});
  std::vector<VertexId> chair;
  for (VertexId v = 0; v < 150; ++v) chair.push_back(v);
  const std::vector<InstancePrediction> preds{{VertexSet::fromSorted(chair), 5, 1.0}};
  writeInstancePredictions(dir / "pred", "s", preds, 450);
  const auto ap50 = [&](const std::vector<std::string>& extra) {
    const auto json = (dir / "ap.json").string();
    std::vector<std::string> args{"eval", "instance", "--pred", (dir / "pred").string(),
                                  "--gt-instance", (dir / "ins.npy").string(), "--gt-semantic",
                                  (dir / "sem.npy").string(), "--classes", "nyu40",
                                  "--class-agnostic", "--json", json};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = runCli(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(testing::readFileBytes(json))["ap50"].get<double>();
  };
  EXPECT_NEAR(ap50({}), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(ap50({"--protocol", "paper"}), 1.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(ap50({"--protocol", "benchmark"}), 1.0);
  const auto r = runCli({"eval", "instance", "--pred", (dir / "pred").string(), "--gt-instance",
                         (dir / "ins.npy").string(), "--class-agnostic", "--protocol", "ours"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "paper or benchmark")) << r.err;
}

TEST(EvalCli, InstanceErrorsExitTwo) {
  InstanceFiles f;
  auto r = runCli({"eval", "instance", "--pred", (f.dir / "short").string(), "--gt",
                   (f.dir / "gt").string(), "--classes", "nyu40"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "280 lines")) << r.err;
  EXPECT_TRUE(contains(r.err, "300 vertices")) << r.err;

  r = runCli({"eval", "instance", "--pred", (f.dir / "missing").string(), "--gt",
              (f.dir / "gt").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "missing")) << r.err;

  r = runCli({"eval", "instance", "--pred", (f.dir / "pred").string(), "--gt",
              (f.dir / "gt").string(), "--scene", "sceneB"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "sceneB")) << r.err;

  r = runCli({"eval", "instance", "--pred", (f.dir / "pred").string(), "--gt-instance",
              (f.dir / "gt/sceneA_ins_label_all.npy").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--gt-semantic")) << r.err;
}

TEST(EvalCli, ScanNetGroundTruthAsPredictionsScoresOne) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_ins_label_all.npy");
  const auto data = testing::dataDir() / "scannet-scene0000";
  const auto gt = loadSceneGroundTruth(data, "scene0000_00");
  const auto classes = majorityClassPerInstance(gt.instance, gt.semantic);
  std::map<std::uint32_t, std::vector<VertexId>> members;
  for (std::size_t v = 0; v < gt.instance.size(); ++v)
    if (gt.instance[v] != 0) members[gt.instance[v]].push_back(static_cast<VertexId>(v));
  std::vector<InstancePrediction> preds;
  for (auto& [id, ids] : members)
    preds.push_back({VertexSet::fromSorted(std::move(ids)), classes.at(id), 1.0});
  testing::TempDir dir;
  writeInstancePredictions(dir / "pred", "scene0000_00", preds, gt.instance.size());

  auto r = runCli({"eval", "instance", "--pred", (dir / "pred").string(), "--gt", data.string(),
                   "--classes", "nyu40"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(squash(r.out), "average 1.000 1.000 1.000")) << r.out;

  // The same masks painted per vertex, scored with the semantic protocol (ScanNet20 classes).
  r = runCli({"eval", "semantic", "--pred", (dir / "pred").string(), "--gt", data.string(),
              "--scene", "scene0000_00", "--fill", "unlabelled"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "mAcc ")) << r.out;
}

}  // namespace
}  // namespace og
