// octree-graph build end to end: a synthetic scan → build → eval, on the files the commands write.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>

#include "og/core/hash.hpp"
#include "og/eval/class_table.hpp"
#include "og/eval/ground_truth_input.hpp"
#include "og/eval/prediction_layout.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/io/npy.hpp"
#include "og/mapping/instance_map.hpp"
#include "og/mapping/instance_map_file.hpp"
#include "testing.hpp"

namespace og {
namespace {

namespace fs = std::filesystem;
using testing::runCli;

using testing::contains;

// Recorded from dd79c7e's `build --preset scannet --stride 1` on the BuildEndToEnd scan.
constexpr std::uint64_t kScanNetInstancesHash = 0x817633039ff89943ULL;
constexpr std::uint64_t kScanNetLabelsHash = 0x4f1685dbb160a2faULL;
constexpr int kScanNetInstances = 25;

nlohmann::json readJson(const fs::path& file) {
  return nlohmann::json::parse(testing::readFileBytes(file));
}

// One synthetic scan for the whole suite: the small preset, seed 1, 115 of its 230 frames
// (≈ stride 2 of the full path), a 3 cm scene cloud; oracle perception with the default
// error model in SCAN/perception.
class BuildEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir();
    const std::string config =
        R"({"cloud_spacing": 0.03, "write_mesh": false, "max_frames": 115})";
    // Every CTest entry of the suite is its own process: generate the scan once for all.
    scan_ = new fs::path(testing::sharedFixture(
        "synth_small", config + testing::dataDir().string(), [&](const fs::path& folder) {
          const fs::path config_file = dir() / "synth.json";
          testing::writeFileBytes(config_file, config);
          const auto r = runCli({"synth", "--preset", "small", "--seed", "1", "--config",
                                 config_file.string(), "--data", testing::dataDir().string(),
                                 "--out", (folder / "synth_small").string(), "-q"});
          if (r.exit_code != 0) throw std::runtime_error("synth failed: " + r.err);
        }) / "synth_small");
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete scan_;
    dir_ = nullptr;
    scan_ = nullptr;
  }
  static const fs::path& scan() { return *scan_; }
  static fs::path dir() { return dir_->path(); }

  /// Runs build with the extra arguments into OUT; asserts success.
  static void build(const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> args{"build", scan().string(), "--stride", "1", "--data",
                                  testing::dataDir().string(), "--out", out.string(), "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto r = runCli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  /// eval instance / semantic through the CLI, as JSON, under the protocol the build used.
  /// Class-agnostic AP scores pred_agnostic/ (the paper's: the instances before IFA).
  static nlohmann::json evalInstance(const fs::path& out, bool agnostic,
                                     const std::string& protocol = "paper") {
    const fs::path json = out / (agnostic ? "ap_agnostic.json" : "ap.json");
    std::vector<std::string> args{"eval", "instance", "--pred",
                                  (out / (agnostic ? "pred_agnostic" : "pred")).string(), "--gt",
                                  scan().string(), "--json", json.string(), "--protocol", protocol};
    if (agnostic) args.push_back("--class-agnostic");
    const auto r = runCli(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return readJson(json);
  }
  static nlohmann::json evalSemantic(const fs::path& out, bool official,
                                     const std::string& protocol = "paper") {
    const fs::path json = out / (official ? "sem.json" : "sem_evaluated_only.json");
    std::vector<std::string> args{"eval", "semantic", "--pred",
                                  (out / "vertex_labels.npy").string(), "--gt", scan().string(),
                                  "--json", json.string(), "--protocol", protocol};
    if (!official) args.push_back("--exclude-ignored-pred");
    const auto r = runCli(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return readJson(json);
  }

  /// The figures of one build, printed for the docs.
  struct Figures {
    nlohmann::json agnostic, aware, semantic, evaluated_only;
  };
  static Figures figures(const fs::path& out, const std::string& protocol, const char* what) {
    Figures f{evalInstance(out, true, protocol), evalInstance(out, false, protocol),
              evalSemantic(out, true, protocol), evalSemantic(out, false, protocol)};
    std::printf("[ measured ] %s, %s protocol: class-agnostic AP %.3f AP50 %.3f AP25 %.3f; "
                "ScanNet200 AP %.3f AP50 %.3f AP25 %.3f; mIoU %.3f F-mIoU %.3f mAcc %.3f (%s, "
                "official fill), mIoU %.3f (predictions counted on evaluated GT only)\n",
                what, protocol.c_str(), f.agnostic["ap"].get<double>(),
                f.agnostic["ap50"].get<double>(), f.agnostic["ap25"].get<double>(),
                f.aware["ap"].get<double>(), f.aware["ap50"].get<double>(),
                f.aware["ap25"].get<double>(), f.semantic["miou"].get<double>(),
                f.semantic["fmiou"].get<double>(), f.semantic["macc"].get<double>(),
                f.semantic["class_table"].get<std::string>().c_str(),
                f.evaluated_only["miou"].get<double>());
    return f;
  }

  static testing::TempDir* dir_;
  static fs::path* scan_;
};
testing::TempDir* BuildEndToEnd::dir_ = nullptr;
fs::path* BuildEndToEnd::scan_ = nullptr;

TEST_F(BuildEndToEnd, NoiseFreeOracleFindsEveryObject) {
  const fs::path out = dir() / "perfect", bench = dir() / "perfect_benchmark";
  build(out, {"--perception", "oracle", "--oracle-config", "perfect"});
  build(bench, {"--perception", "oracle", "--oracle-config", "perfect", "--protocol", "benchmark"});
  const Figures paper = figures(out, "paper", "noise-free oracle");
  const Figures b = figures(bench, "benchmark", "noise-free oracle");
  // Every object found: the benchmark protocol's class-agnostic AP (annotated objects only) and
  // ScanNet200 AP50 are 1.000; its mIoU 0.901 official (wall points behind pictures and books
  // pass the official 0.1 m depth test), 0.927 with predictions counted on evaluated GT.
  EXPECT_GE(b.agnostic["ap50"].get<double>(), 0.95);
  EXPECT_GE(b.aware["ap50"].get<double>(), 0.95);
  EXPECT_GE(b.agnostic["ap25"].get<double>(), 0.95);
  EXPECT_GE(b.semantic["miou"].get<double>(), 0.86);
  EXPECT_GE(b.evaluated_only["miou"].get<double>(), 0.9);
  EXPECT_GE(b.semantic["macc"].get<double>(), 0.93);
  // The paper protocol, measured: class-agnostic AP50 1.000 (wall, floor, ceiling and the
  // unannotated vertices count as instances), ScanNet200 AP50 1.000, mIoU 0.618 on the 20
  // ScanNet classes (objects of other classes take one of the 20 labels, and larger instances
  // painted later cover smaller ones).
  EXPECT_GE(paper.agnostic["ap50"].get<double>(), 0.85);
  EXPECT_GE(paper.aware["ap50"].get<double>(), 0.95);
  EXPECT_GE(paper.semantic["miou"].get<double>(), 0.55);
  EXPECT_GE(paper.semantic["macc"].get<double>(), 0.72);
  EXPECT_EQ(paper.semantic["class_table"], "scannet20");
}

TEST_F(BuildEndToEnd, DefaultErrorModelFigures) {
  const fs::path out = dir() / "default", bench = dir() / "default_benchmark";
  build(out, {});  // SCAN/perception, the oracle's default error model
  build(bench, {"--protocol", "benchmark"});
  const Figures paper = figures(out, "paper", "default error model");
  const Figures b = figures(bench, "benchmark", "default error model");
  // Lower bounds a regression would break, a margin below what was measured. Paper: AP50
  // 1.000 class-agnostic (0.957 without the merge rules exclusive_dissimilar and
  // surfaces.peel), 1.000 ScanNet200, mIoU 0.615, mAcc 0.784; benchmark: 1.000, 1.000, mIoU
  // 0.879, mAcc 0.948.
  EXPECT_GE(paper.agnostic["ap50"].get<double>(), 0.90);
  EXPECT_GE(paper.aware["ap50"].get<double>(), 0.80);
  EXPECT_GE(paper.semantic["miou"].get<double>(), 0.50);
  EXPECT_GE(paper.semantic["macc"].get<double>(), 0.72);
  EXPECT_GE(b.agnostic["ap50"].get<double>(), 0.75);
  EXPECT_GE(b.aware["ap50"].get<double>(), 0.80);
  EXPECT_GE(b.semantic["miou"].get<double>(), 0.72);
  EXPECT_GE(b.semantic["macc"].get<double>(), 0.82);
}

// Text queries on the graph `build` makes, against the oracle bound (the best node of any
// label). Measured: Acc@0.1 0.903, Acc@0.25 0.667, bound 0.667 at 0.25; without the merge rules
// exclusive_dissimilar and surfaces.peel 0.833 and 0.597 (docs/retrieval.md).
TEST_F(BuildEndToEnd, DefaultBuildAnswersQueriesAsWellAsItsNodesAllow) {
  const fs::path out = dir() / "retrieval";
  build(out, {});
  const fs::path json = out / "retrieval.json";
  const auto r = runCli({"eval", "retrieval", (out / "scene.ogx").string(), "--gt",
                         scan().string(), "--per-relation", "0", "--json", json.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto overall = readJson(json)["overall"];
  std::printf("[ measured ] retrieval on the default build: Acc@0.1 %.3f Acc@0.25 %.3f, bound "
              "%.3f / %.3f, %d queries\n",
              overall["acc_010"].get<double>(), overall["acc_025"].get<double>(),
              overall["bound_010"].get<double>(), overall["bound_025"].get<double>(),
              overall["queries"].get<int>());
  EXPECT_GE(overall["queries"].get<int>(), 50);
  EXPECT_GE(overall["acc_025"].get<double>(), overall["bound_025"].get<double>() - 0.05);
  EXPECT_GE(overall["acc_025"].get<double>(), 0.63);
  EXPECT_GE(overall["acc_010"].get<double>(), 0.87);
}

TEST_F(BuildEndToEnd, OutputsAgreeWithEachOther) {
  const fs::path out = dir() / "outputs";
  build(out, {});
  for (const char* f : {"instances.npz", "vertex_labels.npy", "vertex_instances.npy",
                        "vertex_visibility.npy", "instances.ply", "scene.ogx", "report.json", "pred/synth_small.txt",
                        "pred_agnostic/synth_small.txt"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;

  const InstanceMap map = loadInstanceMap(out / "instances.npz");
  ASSERT_GT(map.instances.size(), 10u);
  EXPECT_EQ(map.vocabulary.size(), 200u);  // scannet200
  const auto vertex_instance = readNpy(out / "vertex_instances.npy").as<std::int32_t>();
  ASSERT_EQ(vertex_instance.size(), map.vertex_count);
  const std::vector<std::int32_t> painted = paintInstances(map, PaintOrder::MapOrder);  // paper
  for (std::size_t v = 0; v < painted.size(); ++v) ASSERT_EQ(vertex_instance[v], painted[v] + 1);
  // Every vertex an instance holds was seen in some frame with masks, none in more frames
  // than the scan has.
  const auto visibility = readNpy(out / "vertex_visibility.npy").as<std::uint32_t>();
  ASSERT_EQ(visibility.size(), map.vertex_count);
  for (const MapInstance& inst : map.instances)
    for (VertexId v : inst.vertices.ids()) ASSERT_GE(visibility[v], 1u) << v;
  const auto frames = readJson(out / "report.json")["mapping"]["frames"]["total"].get<std::uint32_t>();
  EXPECT_LE(*std::max_element(visibility.begin(), visibility.end()), frames);
  EXPECT_GT(*std::max_element(visibility.begin(), visibility.end()), frames / 4);
  for (const MapInstance& inst : map.instances) {
    EXPECT_GE(inst.label, 0);
    EXPECT_EQ(inst.label_name, map.vocabulary[inst.label]);
    EXPECT_GT(inst.confidence, 0.0f);
    EXPECT_EQ(inst.feature.size(), 512u);
    EXPECT_EQ(inst.instance_feature.size(), 512u);  // the paper's temperature-10 pass
  }

  const OctreeGraph graph = OctreeGraph::load(out / "scene.ogx");
  ASSERT_EQ(graph.nodes.size(), map.instances.size());
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    EXPECT_EQ(graph.nodes[i].label, map.instances[i].label_name);
    EXPECT_EQ(graph.nodes[i].vertex_count, map.instances[i].size());
  }
  const auto metadata = nlohmann::json::parse(graph.metadata);
  EXPECT_EQ(metadata["text_encoder"], readJson(scan() / "perception/oracle.json")["encoder"]);
  EXPECT_EQ(metadata["scene"], "synth_small");

  const auto report = readJson(out / "report.json");
  EXPECT_EQ(report["counts"]["instances"].get<std::size_t>(), map.instances.size());
  EXPECT_GT(report["counts"]["segments"].get<std::size_t>(), map.instances.size());
  EXPECT_EQ(report["dataset"]["frames"].get<std::size_t>(), 115u);
  std::vector<std::string> stages;
  for (const auto& s : report["stages"]) {
    stages.push_back(s["stage"]);
    EXPECT_GE(s["seconds"].get<double>(), 0.0);
    EXPECT_GT(s["peak_rss_bytes"].get<std::size_t>(), 0u);
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"open", "scene_cloud", "lift_merge", "ifa",
                                              "labels", "graph", "write"}));
  EXPECT_FALSE(report["mapping"]["heavy_merges"].empty());
}

// Speed must not move a vertex: the ordered pipeline on 1 thread or 4, IFA reusing the
// lifting pass's visibility or re-projecting depth, DBSCAN through the scene's neighbour graph
// or the grid — every output file but the report is byte-identical.
TEST_F(BuildEndToEnd, FastPathsGiveByteIdenticalOutputs) {
  const fs::path fast = dir() / "paths_fast", slow = dir() / "paths_slow";
  {
    // Threads on, whatever the environment of the test run says.
    const testing::ScopedEnv threads("OMP_NUM_THREADS", "4");
    build(fast, {});
  }
  const fs::path config = dir() / "slow_paths.json";
  testing::writeFileBytes(config, R"({"mapping": {"ifa": {"visibility_cache_mb": 0},
      "cgsm": {"neighbour_graph_max_neighbours": 1e9}}})");
  {
    const testing::ScopedEnv threads("OMP_NUM_THREADS", "1");
    build(slow, {"--config", config.string()});
  }
  const auto fast_report = readJson(fast / "report.json")["mapping"];
  const auto slow_report = readJson(slow / "report.json")["mapping"];
  EXPECT_GT(fast_report["visibility_cache"]["frames"].get<int>(), 0);
  EXPECT_EQ(slow_report["visibility_cache"]["frames"].get<int>(), 0);
  EXPECT_EQ(fast_report["neighbour_graph_bytes"].get<std::size_t>(), 0u);  // 3 cm cloud: dense
  EXPECT_GT(slow_report["neighbour_graph_bytes"].get<std::size_t>(), 0u);
  std::size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(fast)) {
    if (!e.is_regular_file() || e.path().filename() == "report.json") continue;
    const fs::path other = slow / fs::relative(e.path(), fast);
    ASSERT_TRUE(fs::is_regular_file(other)) << other;
    EXPECT_EQ(testing::readFileBytes(e.path()), testing::readFileBytes(other)) << e.path();
    ++files;
  }
  EXPECT_GE(files, 8u);
}

// The authors' merge stays what it was, bit for bit: `--preset scannet` on the suite's scan
// gives the per-vertex instances and labels that the binary before `improved` became build's
// default (dd79c7e) wrote. A change that moves one vertex of the reference fails here.
TEST_F(BuildEndToEnd, ScanNetPresetGivesTheRecordedOutputs) {
  const fs::path out = dir() / "scannet_preset";
  build(out, {"--preset", "scannet"});
  const auto hashOf = [&](const char* name) {
    const std::string bytes = testing::readFileBytes(out / name);
    return hashBytes(bytes.data(), bytes.size());
  };
  EXPECT_EQ(hashOf("vertex_instances.npy"), kScanNetInstancesHash);
  EXPECT_EQ(hashOf("vertex_labels.npy"), kScanNetLabelsHash);
  EXPECT_EQ(readJson(out / "report.json")["mapping"]["instances"]["final"].get<int>(),
            kScanNetInstances);
}

// What each protocol makes build write (docs/evaluation.md#protocols); the map and the graph
// are the same under both.
TEST_F(BuildEndToEnd, ProtocolsWriteWhatTheirEvaluationReads) {
  const fs::path paper = dir() / "protocol_paper", bench = dir() / "protocol_benchmark";
  build(paper, {});
  build(bench, {"--protocol", "benchmark"});
  EXPECT_EQ(readJson(paper / "report.json")["protocol"], "paper");
  EXPECT_EQ(readJson(bench / "report.json")["protocol"], "benchmark");
  EXPECT_EQ(testing::readFileBytes(paper / "scene.ogx"), testing::readFileBytes(bench / "scene.ogx"));
  const InstanceMap map = loadInstanceMap(paper / "instances.npz");
  const std::size_t n = map.vertex_count;
  const ClassTable s200 = builtinClassTable("scannet200"), s20 = builtinClassTable("scannet20");

  // paper: confidence 1.0, the merged instances before IFA for class-agnostic AP, per-vertex
  // labels in the 20 ScanNet classes painted in map order.
  const auto paper_pred = readInstancePredictions(paper / "pred/synth_small.txt", n);
  const auto paper_agnostic = readInstancePredictions(paper / "pred_agnostic/synth_small.txt", n);
  ASSERT_EQ(paper_pred.size(), map.instances.size());
  EXPECT_GE(paper_agnostic.size(), paper_pred.size());
  for (const auto* preds : {&paper_pred, &paper_agnostic})
    for (const InstancePrediction& p : *preds) EXPECT_EQ(p.confidence, 1.0);
  std::size_t other_class = 0;
  for (std::size_t i = 0; i < map.instances.size(); ++i) {
    EXPECT_EQ(paper_pred[i].vertices, map.instances[i].vertices);
    EXPECT_TRUE(s200.contains(paper_pred[i].class_id));
    other_class += paper_pred[i].class_id != *s200.idOf(map.instances[i].label_name);
  }
  std::printf("[ measured ] %zu of %zu instances change class with IFA at temperature 10\n",
              other_class, map.instances.size());
  const auto paper_labels = readNpy(paper / "vertex_labels.npy").as<std::int32_t>();
  const auto paper_instances = readNpy(paper / "vertex_instances.npy").as<std::int32_t>();
  const auto map_order = paintInstances(map, PaintOrder::MapOrder);
  for (std::size_t v = 0; v < n; ++v) {
    ASSERT_EQ(paper_instances[v], map_order[v] + 1);
    if (paper_labels[v] != 0) {
      ASSERT_TRUE(s20.contains(static_cast<std::uint32_t>(paper_labels[v])));
    }
  }

  // benchmark: the map's labels and confidences, pred_agnostic = pred, per-vertex labels in
  // ScanNet200 painted largest first.
  const auto bench_pred = readInstancePredictions(bench / "pred/synth_small.txt", n);
  const auto bench_agnostic = readInstancePredictions(bench / "pred_agnostic/synth_small.txt", n);
  ASSERT_EQ(bench_pred.size(), map.instances.size());
  ASSERT_EQ(bench_agnostic.size(), bench_pred.size());
  for (std::size_t i = 0; i < map.instances.size(); ++i) {
    EXPECT_EQ(bench_pred[i].class_id, *s200.idOf(map.instances[i].label_name));
    EXPECT_FLOAT_EQ(static_cast<float>(bench_pred[i].confidence), map.instances[i].confidence);
    EXPECT_EQ(bench_agnostic[i].vertices, bench_pred[i].vertices);
    EXPECT_EQ(bench_agnostic[i].confidence, bench_pred[i].confidence);
  }
  const auto bench_labels = readNpy(bench / "vertex_labels.npy").as<std::int32_t>();
  const auto largest_first = paintInstances(map, PaintOrder::LargestFirst);
  for (std::size_t v = 0; v < n; ++v) {
    const std::int32_t want =
        largest_first[v] < 0
            ? 0
            : static_cast<std::int32_t>(
                  *s200.idOf(map.instances[static_cast<std::size_t>(largest_first[v])].label_name));
    ASSERT_EQ(bench_labels[v], want) << v;
  }
}

// Ground planning on the graph build made (not on ground truth): the floor layer makes it
// independent of which instances the merge made of the floor. Measured: A* and JPS SR 100 %.
TEST_F(BuildEndToEnd, PlansOnTheGraphItBuilt) {
  const fs::path out = dir() / "planning";
  build(out, {});
  const OctreeGraph graph = OctreeGraph::load(out / "scene.ogx");
  ASSERT_TRUE(graph.floor_layer);
  EXPECT_GT(graph.floor_layer->count(FloorCell::Observed), 1000u);
  EXPECT_GT(graph.floor_layer->count(FloorCell::Occupied), 100u);
  EXPECT_GT(graph.floor_layer->count(FloorCell::Traversed), 0u);
  const fs::path json = out / "planning.json";
  const auto r = runCli({"eval", "planning", (out / "scene.ogx").string(), "--gt", scan().string(),
                         "--no-cloud", "--json", json.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = readJson(json);
  for (const auto& score : j["scores"]) {
    std::printf("[ measured ] built graph, %s: SR@1 / 0.5 / 0.25 = %.2f / %.2f / %.2f\n",
                score["algorithm"].get<std::string>().c_str(), score["success_rate"][0].get<double>(),
                score["success_rate"][1].get<double>(), score["success_rate"][2].get<double>());
    EXPECT_GE(score["success_rate"][0].get<double>(), 0.97);
    EXPECT_GE(score["success_rate"][2].get<double>(), 0.95);
  }
  EXPECT_EQ(j["scores"].size(), 3u);  // A*, JPS, multi-resolution A*
}

// The drone on the graph build made, scored in the scan's free volume (3D ground truth).
// Measured 40 pairs: SR@1 / 0.5 / 0.25 = 1.00 / 1.00 / 0.95 for A* and JPS.
TEST_F(BuildEndToEnd, DronePlansOnTheGraphItBuilt) {
  const fs::path out = dir() / "planning_drone";
  build(out, {});
  const fs::path json = out / "drone.json";
  const auto r = runCli({"eval", "planning", (out / "scene.ogx").string(), "--gt", scan().string(), "--agent",
                         "drone", "--pairs", "40", "--no-cloud", "--json", json.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = readJson(json);
  ASSERT_EQ(j["scores"].size(), 3u);
  for (const auto& score : j["scores"]) {
    std::printf("[ measured ] built graph, drone, %s: SR@1 / 0.5 / 0.25 = %.2f / %.2f / %.2f\n",
                score["algorithm"].get<std::string>().c_str(), score["success_rate"][0].get<double>(),
                score["success_rate"][1].get<double>(), score["success_rate"][2].get<double>());
    EXPECT_GE(score["success_rate"][0].get<double>(), 0.95);
    EXPECT_GE(score["success_rate"][2].get<double>(), 0.9);
  }
}

TEST_F(BuildEndToEnd, InstanceMapFileRoundTrips) {
  const fs::path out = dir() / "outputs_roundtrip";
  const fs::path names = dir() / "names.txt";
  testing::writeFileBytes(names, "chair\ntable\ncouch\n\nwall\r\nfloor\n");
  build(out, {"--vocabulary", names.string()});
  const InstanceMap map = loadInstanceMap(out / "instances.npz");
  EXPECT_EQ(map.vocabulary, (std::vector<std::string>{"chair", "table", "couch", "wall", "floor"}));
  saveInstanceMap(map, dir() / "again.npz");
  const InstanceMap back = loadInstanceMap(dir() / "again.npz");
  ASSERT_EQ(back.instances.size(), map.instances.size());
  EXPECT_EQ(back.frame_ids, map.frame_ids);
  for (std::size_t i = 0; i < map.instances.size(); ++i) {
    EXPECT_EQ(back.instances[i].vertices, map.instances[i].vertices);
    EXPECT_EQ(back.instances[i].detection_counts, map.instances[i].detection_counts);
    EXPECT_EQ(back.instances[i].feature, map.instances[i].feature);
    EXPECT_EQ(back.instances[i].caption, map.instances[i].caption);
    EXPECT_EQ(back.instances[i].views, map.instances[i].views);
    EXPECT_EQ(back.instances[i].label, map.instances[i].label);
  }
}

TEST_F(BuildEndToEnd, BadInputExitsTwoAndWritesNothing) {
  const fs::path out = dir() / "bad";
  auto r = runCli({"build", "/nonexistent/scan", "--out", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "/nonexistent/scan")) << r.err;
  EXPECT_FALSE(fs::exists(out));

  r = runCli({"build", scan().string(), "--perception", (dir() / "nowhere").string(), "--out",
              out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "perception folder not found")) << r.err;
  EXPECT_FALSE(fs::exists(out));

  // Unknown config keys, in the build section and in the mapping section.
  const fs::path config = dir() / "bad.json";
  testing::writeFileBytes(config, R"({"strid": 2})");
  r = runCli({"build", scan().string(), "--config", config.string(), "--out", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "bad.json") && contains(r.err, "strid")) << r.err;
  testing::writeFileBytes(config, R"({"mapping": {"cgsm": {"light_iouu": 0.3}}})");
  r = runCli({"build", scan().string(), "--config", config.string(), "--out", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "light_iouu")) << r.err;
  EXPECT_FALSE(fs::exists(out));

  // The oracle error model only applies to the oracle; an unknown vocabulary.
  r = runCli({"build", scan().string(), "--oracle-config", "perfect", "--out", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--perception oracle")) << r.err;
  r = runCli({"build", scan().string(), "--vocabulary", "klingon", "--out", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(out));

  // A perception file cut short.
  const fs::path broken = dir() / "broken_perception";
  fs::create_directories(broken);
  for (const auto& e : fs::directory_iterator(scan() / "perception"))
    fs::copy_file(e.path(), broken / e.path().filename());
  const std::string bytes = testing::readFileBytes(broken / "0.npz");
  testing::writeFileBytes(broken / "0.npz", bytes.substr(0, bytes.size() / 2));
  r = runCli({"build", scan().string(), "--perception", broken.string(), "--stride", "1",
              "--data", testing::dataDir().string(), "--out", out.string(), "-q"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "0.npz")) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// The ScanNet scene0000_00 mesh rendered by render-cloud, oracle perception with the default
// error model and CLIP ViT-B text features; the vocabulary is ScanNet200 through the CLIP table.
TEST(BuildScanNetRender, QualityWithClipVocabulary) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_vert_all.npy");
  OG_REQUIRE_DATA("clip/scannet200_text_features_vitb.npy");
  const fs::path scan =
      testing::sharedFixture("scene0000_00_render", testing::dataDir().string(),
                             [](const fs::path& folder) {
                               const auto r = runCli(
                                   {"render-cloud",
                                    (testing::dataDir() /
                                     "scannet-scene0000/scene0000_00_vert_all.npy")
                                        .string(),
                                    "--data", testing::dataDir().string(), "--out",
                                    (folder / "scene0000_00").string(), "-q"});
                               if (r.exit_code != 0)
                                 throw std::runtime_error("render-cloud failed: " + r.err);
                             }) /
      "scene0000_00";
  testing::TempDir dir;
  const fs::path out = dir / "build";
  auto r = runCli({"build", scan.string(), "--stride", "1", "--data", testing::dataDir().string(),
                   "--out", out.string(), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = readJson(out / "report.json");
  EXPECT_EQ(report["text_encoder"]["name"], "table:scannet200_text_features_vitb");
  double ap50[2] = {0, 0};
  for (int agnostic = 0; agnostic < 2; ++agnostic) {
    const fs::path json = dir / "ap.json";
    std::vector<std::string> args{"eval", "instance", "--pred",
                                  (out / (agnostic ? "pred_agnostic" : "pred")).string(), "--gt",
                                  scan.string(), "--json", json.string()};
    if (agnostic) args.push_back("--class-agnostic");
    r = runCli(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ap50[agnostic] = readJson(json)["ap50"].get<double>();
  }
  const fs::path sem_json = dir / "sem.json";
  r = runCli({"eval", "semantic", "--pred", (out / "vertex_labels.npy").string(), "--gt",
              scan.string(), "--json", sem_json.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sem = readJson(sem_json);
  std::printf("[ measured ] scene0000_00 render, default error model: ScanNet200 AP50 %.3f, "
              "class-agnostic AP50 %.3f, mIoU %.3f F-mIoU %.3f mAcc %.3f\n",
              ap50[0], ap50[1], sem["miou"].get<double>(), sem["fmiou"].get<double>(),
              sem["macc"].get<double>());
  // Measured (paper protocol): 0.481, 0.417, mIoU 0.509, mAcc 0.729.
  EXPECT_GE(ap50[0], 0.38);
  EXPECT_GE(ap50[1], 0.27);
  EXPECT_GE(sem["miou"].get<double>(), 0.43);
  EXPECT_GE(sem["macc"].get<double>(), 0.58);
}

// scene0000_00 rendered along a path dense enough for a hand-held scan (368 frames), default
// error model: the improved preset keeps the floor whole and scores above the authors' merge.
TEST(BuildScanNetRender, ImprovedPresetKeepsTheFloorWhole) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_vert_all.npy");
  OG_REQUIRE_DATA("clip/scannet200_text_features_vitb.npy");
  const fs::path scan =
      testing::sharedFixture("scene0000_00_dense_render", testing::dataDir().string(),
                             [](const fs::path& folder) {
                               const fs::path config = folder / "dense.json";
                               testing::writeFileBytes(config, R"({"trajectory": {"frame_stride": 4}})");
                               const auto r = runCli(
                                   {"render-cloud",
                                    (testing::dataDir() /
                                     "scannet-scene0000/scene0000_00_vert_all.npy")
                                        .string(),
                                    "--config", config.string(), "--data",
                                    testing::dataDir().string(), "--out",
                                    (folder / "scene0000_00").string(), "-q"});
                               if (r.exit_code != 0)
                                 throw std::runtime_error("render-cloud failed: " + r.err);
                             }) /
      "scene0000_00";
  const SceneGroundTruth gt = loadSceneGroundTruth(scan);
  testing::TempDir dir;
  struct Result {
    double ap50 = 0, floor_iou = 0;
    std::size_t same_class_pairs = 0;
    double mirror_held = 0;  ///< the largest share of the mirror's vertices in one instance
  };
  // Vertices and NYU40 class of each annotated object of ≥ 100 vertices that is not structure
  // (wall 1, floor 2, ceiling 22).
  std::map<std::uint32_t, std::size_t> object_size;
  std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> object_votes;
  for (std::size_t v = 0; v < gt.vertexCount(); ++v)
    if (gt.instance[v] != 0) {
      ++object_size[gt.instance[v]];
      ++object_votes[gt.instance[v]][gt.nyu40[v]];
    }
  std::map<std::uint32_t, std::uint32_t> object_class;
  std::uint32_t mirror = 0;  // NYU40 19: 52 vertices of the decimated mesh
  for (const auto& [o, votes] : object_votes) {
    if (votes.count(19) && 2 * votes.at(19) > object_size[o]) mirror = o;
    const auto best = std::max_element(votes.begin(), votes.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    if (object_size[o] >= 100 && best->first != 1 && best->first != 2 && best->first != 22)
      object_class[o] = best->first;
  }
  const auto run = [&](const std::string& preset) {
    const fs::path out = dir / preset;
    auto r = runCli({"build", scan.string(), "--stride", "1", "--preset", preset, "--data",
                     testing::dataDir().string(), "--out", out.string(), "-q"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const fs::path json = dir / (preset + ".json");
    r = runCli({"eval", "instance", "--class-agnostic", "--pred", (out / "pred_agnostic").string(),
                "--gt", scan.string(), "--json", json.string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    Result res;
    res.ap50 = readJson(json)["ap50"].get<double>();
    // The floor's observable part (NYU40 floor = 2, seen in some frame) against its best instance.
    const auto seen = readNpy(out / "vertex_visibility.npy").as<std::uint32_t>();
    std::vector<std::uint8_t> floor(gt.vertexCount(), 0);
    std::size_t floor_size = 0;
    for (std::size_t v = 0; v < floor.size(); ++v)
      floor_size += floor[v] = gt.nyu40[v] == 2 && seen[v] > 0;
    for (const InstancePrediction& p :
         readInstancePredictions(out / "pred_agnostic" / "scene0000_00.txt", gt.vertexCount())) {
      std::size_t inter = 0, on_mirror = 0;
      std::map<std::uint32_t, std::size_t> held;  // object → its vertices in p
      for (VertexId v : p.vertices) {
        inter += floor[v];
        on_mirror += mirror != 0 && gt.instance[v] == mirror;
        if (object_class.count(gt.instance[v])) ++held[gt.instance[v]];
      }
      if (mirror)
        res.mirror_held = std::max(res.mirror_held, static_cast<double>(on_mirror) /
                                                        static_cast<double>(object_size[mirror]));
      res.floor_iou = std::max(res.floor_iou, static_cast<double>(inter) /
                                                  static_cast<double>(p.vertices.size() + floor_size - inter));
      // Distinct objects of one class that p holds at least half of.
      std::map<std::uint32_t, std::size_t> per_class;
      for (const auto& [o, n] : held)
        if (2 * n >= object_size[o]) ++per_class[object_class[o]];
      for (const auto& [c, k] : per_class) res.same_class_pairs += k * (k - 1) / 2;
    }
    return res;
  };
  const Result official = run("scannet"), improved = run("improved");
  std::printf("[ measured ] scene0000_00 dense render: class-agnostic AP50 scannet %.3f, improved "
              "%.3f; floor IoU %.3f, %.3f; same-class pairs merged %zu, %zu; mirror held %.2f, %.2f\n",
              official.ap50, improved.ap50, official.floor_iou, improved.floor_iou,
              official.same_class_pairs, improved.same_class_pairs, official.mirror_held, improved.mirror_held);
  // Measured: AP50 0.512 → 0.815, floor IoU 0.110 → 0.88, same-class pairs 1 → 0.
  EXPECT_GT(improved.ap50, official.ap50 + 0.1);
  EXPECT_GE(improved.ap50, 0.62);
  EXPECT_GE(improved.floor_iou, 0.75);
  EXPECT_LT(official.floor_iou, 0.3);
  EXPECT_EQ(improved.same_class_pairs, 0u);
  // A small object (the mirror, 52 vertices) stays an instance: the official 25-vertex filters
  // drop every segment of it. Measured: 0.00 → 0.40.
  ASSERT_NE(mirror, 0u);
  EXPECT_EQ(official.mirror_held, 0.0);
  EXPECT_GE(improved.mirror_held, 0.3);
}

}  // namespace
}  // namespace og
