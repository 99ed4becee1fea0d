#include "og/pipeline/demo.hpp"

#include <fmt/format.h>

#include <chrono>
#include <ostream>

#include "og/core/progress.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/oracle.hpp"
#include "og/pipeline/build_scene.hpp"
#include "og/pipeline/evaluate_scene.hpp"
#include "og/planning/path_file.hpp"
#include "og/session/scene_session.hpp"
#include "og/synth/synth_scan.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// 1. A synthetic scan with ground truth and oracle perception (default error model).
fs::path demoSynth(const DemoOptions& o, const fs::path& scan, std::ostream& log) {
  const auto t0 = std::chrono::steady_clock::now();
  SynthScanConfig config;
  config.scene.preset = o.preset;
  config.scene.seed = o.seed;
  config.cloud_spacing = 0.03;  // about a ScanNet mesh's vertex density
  config.max_frames = o.frames;
  const auto encoder = makeTextEncoder(TextEncoderKind::Auto, o.data_dir);
  Progress progress;
  AtomicDirectory dir(scan);
  const ScanSummary s = writeSynthScan(config, dir.path(), scan.filename().string(), &progress);
  OracleConfig oracle;
  oracle.seed = o.seed;
  const OracleSummary os = writeOraclePerception(dir.path(), oracle, *encoder, &progress);
  dir.commit();
  log << fmt::format(
      "1. Synthetic scan (octree-graph synth --preset {} --seed {}, 3 cm cloud): {} objects in {} room(s), "
      "{} RGB-D frames, {} scene-cloud points;\n   oracle perception with the default error "
      "model: {} masks, features from {} ({:.1f} s)\n",
      o.preset, o.seed, s.instances, s.rooms, s.frames, s.vertices, os.detections, os.encoder,
      secondsSince(t0));
  return scan;
}

// 2. The build.
SceneBuild demoBuild(const DemoOptions& o, const fs::path& scan, const fs::path& out, std::ostream& log) {
  BuildRequest r;
  r.dataset = scan;
  r.stride = 1;  // synthetic paths are already sparse (a frame every few centimetres)
  r.data_dir = o.data_dir;
  SceneBuild built = buildScene(r);
  const nlohmann::json report = writeSceneOutputs(built, out);
  const auto& c = report["counts"];
  std::string stages;
  for (const auto& st : report["stages"])
    stages += fmt::format("{} {:.2f} s, ", st["stage"].get<std::string>(),
                          st["seconds"].get<double>());
  stages.resize(stages.size() - 2);
  log << fmt::format(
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
void demoEval(const SceneBuild& built, const fs::path& scan, std::ostream& log) {
  const SceneScores scores = evaluateSceneBuild(built, scan);
  const InstanceApResult& aware = scores.instances;
  const InstanceApResult& agnostic = scores.agnostic;
  const SemanticResult& sem = scores.semantic;
  log << fmt::format(
      "\n3. Evaluation against the ground truth (octree-graph eval instance|semantic, paper "
      "protocol):\n"
      "   instances, ScanNet200 classes: AP {:.3f}  AP50 {:.3f}  AP25 {:.3f}\n"
      "   instances, class-agnostic:     AP {:.3f}  AP50 {:.3f}  AP25 {:.3f}\n"
      "   semantic ({}, 5-NN fill): mIoU {:.3f}  F-mIoU {:.3f}  mAcc {:.3f} over {} classes\n",
      aware.ap, aware.ap50, aware.ap25, agnostic.ap, agnostic.ap50, agnostic.ap25,
      scores.semantic_table, sem.miou, sem.fmiou, sem.macc, sem.classes.size());
}

// 4. Text queries with their answers; 5. a path from `start` to a queried object (written as a
// PLY polyline beside the .ogx).
void demoQueriesAndPath(const OctreeGraph& graph, const fs::path& ogx, const fs::path& data_dir,
                        const Eigen::Vector3d& start, std::ostream& log) {
  // As `query` and `plan`: OG_LLM_* when set.
  SceneSession session(graph, {.data_dir = data_dir, .llm = resolveLlmConfig()});
  session.retriever();  // InputError when the graph cannot be queried
  log << fmt::format("\n4. Text queries (octree-graph query {} \"…\"), text encoder {} ({}):\n",
                           ogx.string(), session.encoderName(), session.encoderReason());
  for (const char* text : {"the tv", "the lamp on the end table", "the bowl on the coffee table",
                           "the chair closest to the tv", "the picture above the couch",
                           "the second largest chair"}) {
    const auto t0 = std::chrono::steady_clock::now();
    const AskResult asked = session.ask(text);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!asked.understood) {
      log << fmt::format("   \"{}\"\n     {}\n", text, asked.reason);
      continue;
    }
    const Answer& a = asked.answer;
    if (a.empty()) {
      log << fmt::format("   \"{}\"\n     no answer\n", text);
      continue;
    }
    const RankedNode& best = a.best();
    const GraphNode& node = graph.nodes[best.index];
    const Eigen::Vector3f c = node.centre;
    log << fmt::format("   \"{}\"\n     → node {} ({}), score {:.3f}, at ({:.2f}, {:.2f}, {:.2f}) "
                             "[{:.2f} ms]\n",
                             text, node.id, node.label, best.score, c.x(), c.y(), c.z(), ms);
  }

  // 5. A path to a queried object.
  const char* goal_text = "the tv";
  const ResolvedGoal goal = session.resolveGoal({.text = goal_text});
  if (!goal.ok()) {
    log << fmt::format("\n5. Path planning skipped: \"{}\": {}\n", goal_text, goal.message);
    return;
  }
  const PlannerConfig& config = session.options().planner;
  log << fmt::format(
      "\n5. Path to \"{}\" (octree-graph plan {} --from {:.2f},{:.2f},{:.2f} --to-query \"{}\"),\n"
      "   ground robot of radius {} m on a {} m grid:\n",
      goal_text, ogx.string(), start.x(), start.y(), start.z(), goal_text, config.agent_radius,
      config.resolution);
  for (const SearchAlgorithm algo : {SearchAlgorithm::AStar, SearchAlgorithm::Jps}) {
    const PlanResult r = session.plan(start, goal, algo);
    if (!r.success) {
      log << fmt::format("   {}: no path: {}\n", r.algorithm, r.reason);
      continue;
    }
    log << fmt::format("   {}: {:.2f} m in {} waypoints, {} nodes expanded, {:.2f} ms\n",
                             r.algorithm, r.length, r.waypoints.size(), r.nodes_expanded,
                             1000 * r.seconds);
    if (algo == SearchAlgorithm::AStar) {
      const std::filesystem::path ply = ogx.parent_path() / "path_to_tv.ply";
      writePathPly(ply, r.waypoints);
      log << "   path written to " << ply.string() << "\n";
    }
  }
}

}  // namespace

void runDemo(const DemoOptions& o, std::ostream& log) {
  const auto t0 = std::chrono::steady_clock::now();
  log << "octree-graph demo: synthetic scan → build → evaluate → query → plan\n\n";
  const fs::path root = o.out;
  fs::create_directories(root);
  const fs::path scan = demoSynth(o, root / fmt::format("synth_{}_s{}", o.preset, o.seed), log);
  demoEval(demoBuild(o, scan, root / "build", log), scan, log);
  const fs::path ogx = root / "build" / "scene.ogx";
  const OctreeGraph graph = OctreeGraph::load(ogx);
  const auto dataset = openDataset(scan);
  Eigen::Vector3d start = dataset->pose(0).translation();
  start.z() = 0;  // the floor under the first camera
  demoQueriesAndPath(graph, ogx, o.data_dir, start, log);
  log << fmt::format(
      "\nDone in {:.1f} s. Everything is in {}/: look inside with\n"
      "  octree-graph inspect {} --edges\n",
      secondsSince(t0), root.string(), ogx.string());
}

}  // namespace og
