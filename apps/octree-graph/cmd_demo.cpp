// octree-graph demo: the whole pipeline on data it makes itself — a synthetic scan, the build,
// the evaluation against its ground truth, text queries and a path to a queried object.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "demo_steps.hpp"
#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/oracle.hpp"
#include "og/pipeline/build_scene.hpp"
#include "og/pipeline/evaluate_scene.hpp"
#include "og/synth/synth_scan.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

struct DemoOptions {
  std::string data = defaultDataDir();
  std::string out = "out/demo";
  std::string preset = "small";
  std::uint64_t seed = 1;
  int frames = 0;  ///< 0 = the whole path
};

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// 1. A synthetic scan with ground truth and oracle perception (default error model).
fs::path demoSynth(const DemoOptions& o, const fs::path& scan) {
  const auto t0 = std::chrono::steady_clock::now();
  SynthScanConfig config;
  config.scene.preset = o.preset;
  config.scene.seed = o.seed;
  config.cloud_spacing = 0.03;  // about a ScanNet mesh's vertex density
  config.max_frames = o.frames;
  const auto encoder = makeTextEncoder(TextEncoderKind::Auto, o.data);
  Progress progress;
  AtomicDirectory dir(scan);
  const ScanSummary s = writeSynthScan(config, dir.path(), scan.filename().string(), &progress);
  OracleConfig oracle;
  oracle.seed = o.seed;
  const OracleSummary os = writeOraclePerception(dir.path(), oracle, *encoder, &progress);
  dir.commit();
  std::cout << fmt::format(
      "1. Synthetic scan (octree-graph synth --preset {} --seed {}, 3 cm cloud): {} objects in {} room(s), "
      "{} RGB-D frames, {} scene-cloud points;\n   oracle perception with the default error "
      "model: {} masks, features from {} ({:.1f} s)\n",
      o.preset, o.seed, s.instances, s.rooms, s.frames, s.vertices, os.detections, os.encoder,
      secondsSince(t0));
  return scan;
}

// 2. The build.
SceneBuild demoBuild(const DemoOptions& o, const fs::path& scan, const fs::path& out) {
  BuildRequest r;
  r.dataset = scan;
  r.stride = 1;  // synthetic paths are already sparse (a frame every few centimetres)
  r.data_dir = o.data;
  SceneBuild built = buildScene(r);
  const nlohmann::json report = writeSceneOutputs(built, out);
  const auto& c = report["counts"];
  std::string stages;
  for (const auto& st : report["stages"])
    stages += fmt::format("{} {:.2f} s, ", st["stage"].get<std::string>(),
                          st["seconds"].get<double>());
  stages.resize(stages.size() - 2);
  std::cout << fmt::format(
      "\n2. Build (octree-graph build {} --stride 1 --out {}):\n"
      "   {} segments → {} instances → Octree-Graph of {} nodes and {} edges, {} bytes "
      "(peak memory {:.0f} MB)\n   stages: {}\n",
      scan.string(), out.string(), c["segments"].get<std::size_t>(),
      c["instances"].get<std::size_t>(), c["graph_nodes"].get<std::size_t>(),
      c["graph_edges"].get<std::size_t>(), report["storage_bytes"]["ogx"].get<std::size_t>(),
      report["peak_rss_bytes"].get<double>() / (1024.0 * 1024.0), stages);
  return built;
}

// 3. Evaluation against the scan's ground truth, under the paper protocol (as `build` wrote).
void demoEval(const SceneBuild& built, const fs::path& scan) {
  const SceneScores scores = evaluateSceneBuild(built, scan);
  const InstanceApResult& aware = scores.instances;
  const InstanceApResult& agnostic = scores.agnostic;
  const SemanticResult& sem = scores.semantic;
  std::cout << fmt::format(
      "\n3. Evaluation against the ground truth (octree-graph eval instance|semantic, paper "
      "protocol):\n"
      "   instances, ScanNet200 classes: AP {:.3f}  AP50 {:.3f}  AP25 {:.3f}\n"
      "   instances, class-agnostic:     AP {:.3f}  AP50 {:.3f}  AP25 {:.3f}\n"
      "   semantic ({}, 5-NN fill): mIoU {:.3f}  F-mIoU {:.3f}  mAcc {:.3f} over {} classes\n",
      aware.ap, aware.ap50, aware.ap25, agnostic.ap, agnostic.ap50, agnostic.ap25,
      scores.semantic_table, sem.miou, sem.fmiou, sem.macc, sem.classes.size());
}

int runDemo(const DemoOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  std::cout << "octree-graph demo: synthetic scan → build → evaluate → query → plan\n\n";
  const fs::path root = o.out;
  fs::create_directories(root);
  const fs::path scan = demoSynth(o, root / fmt::format("synth_{}_s{}", o.preset, o.seed));
  demoEval(demoBuild(o, scan, root / "build"), scan);
  const fs::path ogx = root / "build" / "scene.ogx";
  const OctreeGraph graph = OctreeGraph::load(ogx);
  const auto dataset = openDataset(scan);
  Eigen::Vector3d start = dataset->pose(0).translation();
  start.z() = 0;  // the floor under the first camera
  demoQueriesAndPath(graph, ogx, o.data, start);
  std::cout << fmt::format(
      "\nDone in {:.1f} s. Everything is in {}/: look inside with\n"
      "  octree-graph inspect {} --edges\n",
      secondsSince(t0), root.string(), ogx.string());
  return 0;
}

Registrar demo_command{{"demo", "Run the whole pipeline on a synthetic scan it generates and print the results", 1,
               [](CLI::App& app, const GlobalOptions&) {
                 auto o = std::make_shared<DemoOptions>();
                 app.description(
                     "Generates a synthetic labelled scan, builds its Octree-Graph, evaluates "
                     "the instances against the ground truth, answers text queries and plans a "
                     "path to a queried object. Needs no input.");
                 app.add_option("--data", o->data, "Shared data folder (CLIP text table)")
                     ->capture_default_str();
                 app.add_option("--out", o->out, "Where to write outputs")->capture_default_str();
                 app.add_option("--preset", o->preset, "Synthetic scene size: small, medium, large")
                     ->check(CLI::IsMember({"small", "medium", "large"}))
                     ->capture_default_str();
                 app.add_option("--seed", o->seed, "Scene seed")->capture_default_str();
                 app.add_option("--frames", o->frames, "Frames of the scan (0 = the whole path)")
                     ->check(CLI::NonNegativeNumber);
                 return [o] { return runDemo(*o); };
               }}};

}  // namespace
}  // namespace og::cli
