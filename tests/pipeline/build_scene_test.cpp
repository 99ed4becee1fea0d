// buildScene and writeSceneOutputs in-process on a small synthetic scan: what they return, what
// they write (the same bytes as `octree-graph build`), and their errors.
#include "og/pipeline/build_scene.hpp"
#include "og/pipeline/evaluate_scene.hpp"

#include <gtest/gtest.h>

#include <map>

#include "og/core/error.hpp"
#include "og/graph/ogx.hpp"
#include "og/mapping/instance_map_file.hpp"
#include "og/io/array_dataset.hpp"
#include "og/io/frame_stride.hpp"
#include "og/perception/array_perception.hpp"
#include "og/perception/oracle.hpp"
#include "og/perception/perception_directory.hpp"
#include "og/perception/perception_sources.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/synth/synth_scan.hpp"
#include "testing.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

/// A small synthetic scan (40 frames at 160×120, 4 cm cloud) with noise-free oracle masks whose
/// features come from the hash encoder, so nothing depends on shared data.
fs::path makeSynthScan(const fs::path& dir) {
  SynthScanConfig c;
  c.scene.seed = 3;
  c.camera.width = 160;
  c.camera.height = 120;
  c.max_frames = 40;
  c.cloud_spacing = 0.04;
  const fs::path scan = dir / "room";
  writeSynthScan(c, scan, "room");
  const auto encoder = makeTextEncoder(TextEncoderKind::Hash, {});
  writeOraclePerception(scan, OracleConfig::perfect(), *encoder);
  return scan;
}

BuildRequest requestFor(const fs::path& scan) {
  BuildRequest r;
  r.dataset = scan;
  r.stride = 1;
  r.quiet = true;
  return r;
}

std::map<std::string, std::string> outputFiles(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().filename() != "report.json")
      files[fs::relative(e.path(), root).string()] = testing::readFileBytes(e.path());
  return files;
}

class BuildScene : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    scan_ = new fs::path(makeSynthScan(dir_->path()));
  }
  static void TearDownTestSuite() {
    delete scan_;
    delete dir_;
  }
  static testing::TempDir* dir_;
  static fs::path* scan_;
};
testing::TempDir* BuildScene::dir_ = nullptr;
fs::path* BuildScene::scan_ = nullptr;

TEST_F(BuildScene, ReturnsTheMapTheGraphAndTheReportWithoutWriting) {
  const SceneBuild b = buildScene(requestFor(*scan_));
  EXPECT_EQ(b.scene_name, "room");
  ASSERT_GE(b.map.instances.size(), 5u);
  EXPECT_EQ(b.graph.nodes.size(), b.map.instances.size());
  EXPECT_EQ(b.instance_classes.size(), b.map.instances.size());
  EXPECT_EQ(b.semantic_classes.size(), b.map.instances.size());
  EXPECT_EQ(b.vertex_visibility.size(), b.scene.size());
  EXPECT_TRUE(b.agnostic_before_ifa);  // the paper protocol
  EXPECT_FALSE(b.agnostic_instances.empty());
  for (const MapInstance& inst : b.map.instances) {
    EXPECT_GE(inst.label, 0);
    for (std::uint32_t v : inst.vertices) ASSERT_LT(v, b.scene.size());
  }
  EXPECT_EQ(b.report["counts"]["instances"], b.map.instances.size());
  EXPECT_EQ(b.report["counts"]["graph_nodes"], b.graph.nodes.size());
  EXPECT_EQ(b.report["text_encoder"]["name"], "hash-512");  // the one the oracle recorded
  std::vector<std::string> stages;
  for (const auto& s : b.report["stages"]) stages.push_back(s["stage"].get<std::string>());
  EXPECT_EQ(stages, (std::vector<std::string>{"open", "scene_cloud", "lift_merge", "ifa", "labels",
                                              "graph"}));
  EXPECT_FALSE(b.report.contains("outputs"));
  EXPECT_TRUE(b.graph.floor_layer.has_value());
  EXPECT_TRUE(b.graph.volume_layer.has_value());
  EXPECT_FALSE(fs::exists(dir_->path() / "out"));
}

TEST_F(BuildScene, WritesWhatTheCommandWrites) {
  const fs::path lib = dir_->path() / "lib", cli = dir_->path() / "cli";
  const SceneBuild b = buildScene(requestFor(*scan_));
  const nlohmann::json report = writeSceneOutputs(b, lib);
  EXPECT_EQ(report, nlohmann::json::parse(testing::readFileBytes(lib / "report.json")));
  EXPECT_EQ(report["stages"].back()["stage"], "write");
  std::size_t peak = 0;
  for (const auto& s : report["stages"]) peak = std::max(peak, s["peak_rss_bytes"].get<std::size_t>());
  EXPECT_EQ(report["peak_rss_bytes"].get<std::size_t>(), peak);
  EXPECT_EQ(report["outputs"].size(), 9u);
  EXPECT_GE(report["seconds_total"].get<double>(), report["stages"][0]["seconds"].get<double>());

  // What was returned is what was written.
  const InstanceMap read = loadInstanceMap(lib / "instances.npz");
  ASSERT_EQ(read.instances.size(), b.map.instances.size());
  for (std::size_t i = 0; i < read.instances.size(); ++i)
    EXPECT_EQ(read.instances[i].vertices, b.map.instances[i].vertices);
  EXPECT_EQ(loadOgx(lib / "scene.ogx").nodes.size(), b.graph.nodes.size());

  const auto r = testing::runCli({"build", scan_->string(), "--stride", "1",
                                  "--out", cli.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(outputFiles(lib), outputFiles(cli));
  EXPECT_NE(r.out.find("wrote " + cli.string()), std::string::npos) << r.out;
  EXPECT_NE(describeSceneBuild(b, report, lib).find("text encoder hash"), std::string::npos);
}

TEST_F(BuildScene, RunsAPerceptionSourceTheProgramRegistered) {
  perceptionSources().add({"oracle-perfect", 0, "oracle-perfect",
                           [](const std::string&, const PerceptionContext& c) {
                             return std::unique_ptr<PerceptionSource>(std::make_unique<OraclePerception>(
                                 OraclePerception::fromScan(c.dataset, *c.encoder, OracleConfig::perfect())));
                           }});
  BuildRequest r = requestFor(*scan_);
  r.perception = "oracle-perfect";
  const SceneBuild live = buildScene(r);
  EXPECT_EQ(live.report["perception"], "oracle (live, re-extracts features)");
  EXPECT_EQ(live.perception_label, "oracle (live)");
  // The folder was written by the same noise-free oracle: the same instances.
  const SceneBuild folder = buildScene(requestFor(*scan_));
  EXPECT_EQ(live.map.instances.size(), folder.map.instances.size());
  r.perception = "folder:" + (*scan_ / "perception").string();
  EXPECT_EQ(buildScene(r).map.instances.size(), folder.map.instances.size());
}

/// The scan as in-memory arrays and the perception as in-memory detections, read back from its
/// folder.
struct InMemory {
  std::unique_ptr<Dataset> dataset;
  std::unique_ptr<ArrayPerception> perception;
};
InMemory inMemory(const fs::path& scan) {
  const auto folder = openDataset(scan);
  PerceptionDirectory files(scan / "perception");
  ArrayScan a;
  std::map<std::string, FrameDetections> detections;
  for (std::size_t i = 0; i < folder->frameCount(); ++i) {
    Frame f = folder->frame(i);
    detections[f.id] = files.detect(f);
    a.depth.push_back(std::move(f.depth));
    a.color.push_back(std::move(f.color));
    a.poses.push_back(f.pose);
    a.frame_ids.push_back(f.id);
  }
  a.K = folder->intrinsics();
  a.scene_cloud = folder->sceneCloud();
  a.name = "room";
  return {makeArrayDataset(std::move(a)), std::make_unique<ArrayPerception>(std::move(detections))};
}

TEST_F(BuildScene, FromArraysAsFromTheFolder) {
  const SceneBuild folder = buildScene(requestFor(*scan_));
  InMemory m = inMemory(*scan_);
  const SceneBuild arrays = buildScene(*m.dataset, *m.perception, requestFor({}));
  EXPECT_EQ(arrays.scene_name, "room");
  EXPECT_EQ(arrays.report["dataset"]["format"], "arrays");
  EXPECT_EQ(arrays.report["perception"], "arrays");
  ASSERT_EQ(arrays.map.instances.size(), folder.map.instances.size());
  for (std::size_t i = 0; i < folder.map.instances.size(); ++i) {
    EXPECT_EQ(arrays.map.instances[i].vertices, folder.map.instances[i].vertices) << i;
    EXPECT_EQ(arrays.map.instances[i].label, folder.map.instances[i].label) << i;
  }
  EXPECT_EQ(arrays.graph.edges.size(), folder.graph.edges.size());
  EXPECT_EQ(arrays.instance_classes, folder.instance_classes);
  EXPECT_EQ(arrays.graph.floor_layer->cells, folder.graph.floor_layer->cells);

  // Arrays that disagree are named errors.
  ArrayScan bad;
  bad.depth.assign(2, DepthImage(4, 3, 1.0f));
  bad.poses.resize(1);
  bad.K = {2, 2, 2, 1.5, 0, 0};
  EXPECT_NE(testing::inputErrorOf([&] { makeArrayDataset(bad); }).find("1 poses for 2 depth images"), std::string::npos);
  bad.poses.resize(2);
  bad.K.fx = 0;
  EXPECT_NE(testing::inputErrorOf([&] { makeArrayDataset(bad); }).find("focal lengths"), std::string::npos);
  std::map<std::string, FrameDetections> mismatched;
  mismatched["0"].masks.push_back(MaskImage(4, 3, 1));
  EXPECT_NE(testing::inputErrorOf([&] { ArrayPerception p(mismatched); }).find("0 scores for 1 masks"),
            std::string::npos);
}

// In memory, the scores `eval` gives on the written folder.
TEST_F(BuildScene, ScoresAsEvalScoresTheWrittenFolder) {
  const fs::path out = dir_->path() / "scored";
  const SceneBuild b = buildScene(requestFor(*scan_));
  writeSceneOutputs(b, out);
  const nlohmann::json scores = toJson(evaluateSceneBuild(b, *scan_));
  const auto eval = [&](std::vector<std::string> args) {
    const fs::path json = dir_->path() / "eval.json";
    args.insert(args.begin(), "eval");
    for (const char* a : {"--gt", "", "--json", ""}) args.push_back(a);
    args[args.size() - 3] = scan_->string();
    args.back() = json.string();
    const auto r = testing::runCli(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(testing::readFileBytes(json));
  };
  const nlohmann::json aware = eval({"instance", "--pred", (out / "pred").string()});
  const nlohmann::json agnostic = eval({"instance", "--class-agnostic", "--pred", (out / "pred_agnostic").string()});
  const nlohmann::json semantic = eval({"semantic", "--pred", (out / "vertex_labels.npy").string()});
  for (const char* k : {"ap", "ap50", "ap25"}) {
    EXPECT_NEAR(scores["instance"][k].get<double>(), aware[k].get<double>(), 1e-9) << k;
    EXPECT_NEAR(scores["agnostic"][k].get<double>(), agnostic[k].get<double>(), 1e-9) << k;
  }
  for (const char* k : {"miou", "fmiou", "macc"})
    EXPECT_NEAR(scores["semantic"][k].get<double>(), semantic[k].get<double>(), 1e-12) << k;
  EXPECT_EQ(scores["semantic"]["class_table"], semantic["class_table"]);
  EXPECT_GT(scores["agnostic"]["ap50"].get<double>(), 0.5);  // noise-free masks
  EXPECT_NE(testing::inputErrorOf([&] { evaluateSceneBuild(b, dir_->path() / "no-gt"); }), "");
}

TEST_F(BuildScene, StrideIsChosenFromTheCameraPathUnlessGiven) {
  // synth frames are about 9 cm and 6° apart, already sparser than stride 5 of 30 fps video.
  const StrideChoice expected = chooseFrameStride(*openDataset(*scan_));
  ASSERT_EQ(expected.stride, 1);
  EXPECT_GT(expected.per_frame.translation, 0.05);
  BuildRequest r = requestFor(*scan_);
  r.stride.reset();
  const SceneBuild b = buildScene(r);
  const nlohmann::json& d = b.report["dataset"];
  EXPECT_EQ(d["stride"], 1);
  EXPECT_EQ(d["frames"], 40);
  EXPECT_NEAR(d["stride_auto"]["per_frame"]["translation_m"].get<double>(), expected.per_frame.translation, 1e-12);
  EXPECT_EQ(b.report["config"]["build"]["stride"], 1);
  EXPECT_NE(describeSceneBuild(b, b.report, "out").find("(stride 1, auto: consecutive frames"), std::string::npos);
  EXPECT_EQ(b.map.instances.size(), buildScene(requestFor(*scan_)).map.instances.size());

  // The authors' presets keep their stride 5 unless asked.
  r.preset = "scannet";
  const SceneBuild official = buildScene(r);
  EXPECT_EQ(official.report["dataset"]["stride"], 5);
  EXPECT_EQ(official.report["dataset"]["frames"], 8);
  EXPECT_TRUE(official.report["dataset"]["stride_auto"].is_null());
  r.config = {{"stride", "auto"}};
  EXPECT_EQ(buildScene(r).report["dataset"]["stride"], 1);
  r.stride = kAutoStride;
  r.config = nlohmann::json::object();
  EXPECT_EQ(buildScene(r).report["dataset"]["stride"], 1);

  // Anything else is a named error.
  for (const nlohmann::json& bad : {nlohmann::json(0), nlohmann::json("fast"), nlohmann::json(2.5)}) {
    r.stride.reset();
    r.config = {{"stride", bad}};
    EXPECT_NE(testing::inputErrorOf([&] { buildScene(r); }).find("stride must be a positive integer or \"auto\""),
              std::string::npos) << bad;
  }
  EXPECT_EQ(parseStride("auto", "--stride"), kAutoStride);
  EXPECT_EQ(parseStride("3", "--stride"), 3);
  for (const char* bad : {"0", "-2", "3x", "", "five"})
    EXPECT_NE(testing::inputErrorOf([&] { parseStride(bad, "--stride"); }).find("--stride"), std::string::npos) << bad;
  const auto cli = testing::runCli({"build", scan_->string(), "--stride", "0", "--out", (dir_->path() / "s0").string()});
  EXPECT_EQ(cli.exit_code, 2);
  EXPECT_NE(cli.err.find("stride must be a positive integer or \"auto\" (got '0')"), std::string::npos) << cli.err;
  EXPECT_FALSE(fs::exists(dir_->path() / "s0"));
}

TEST_F(BuildScene, BadInputIsANamedErrorBeforeAnyOutput) {
  BuildRequest r = requestFor(*scan_);
  r.perception = (dir_->path() / "no-such-perception").string();
  const std::string missing = testing::inputErrorOf([&] { buildScene(r); });
  EXPECT_NE(missing.find("no-such-perception"), std::string::npos) << missing;
  EXPECT_NE(missing.find("perception folder not found"), std::string::npos) << missing;

  r = requestFor(*scan_);
  r.vocabulary = "no-such-vocabulary";
  EXPECT_NE(testing::inputErrorOf([&] { buildScene(r); }).find("no-such-vocabulary"), std::string::npos);

  r = requestFor(*scan_);
  r.perception = "builtin";  // a live segmenter needs CLIP features
  EXPECT_NE(testing::inputErrorOf([&] { buildScene(r); }).find("needs --clip"), std::string::npos);

  // A build whose arrays do not fit its map is refused and leaves no folder behind.
  SceneBuild b = buildScene(requestFor(*scan_));
  b.semantic_classes.pop_back();
  const fs::path out = dir_->path() / "refused";
  EXPECT_NE(testing::inputErrorOf([&] { writeSceneOutputs(b, out); }).find("do not fit"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(testing::inputErrorOf([&] { writeSceneOutputs(b, {}); }).find("--out"), std::string::npos);
}

}  // namespace
}  // namespace og
