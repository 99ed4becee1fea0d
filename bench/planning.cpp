// Path planning on the Octree-Graph grid vs the dense point-cloud grid (the paper's Table on
// planning: A* 0.032 s vs 2.154 s, storage 268 KB vs 71 MB). Scenes: a generated "medium" scan
// (two rooms and a doorway) and ScanNet scene0000_00 from the shared data (skipped when absent),
// both as Octree-Graphs of their ground-truth instances. Each benchmark plans the same start/goal
// pairs (drawn in ground-truth free space) one per iteration; after the runs the protocol summary
// (success rates, mean times, storage, ratios to the paper) is printed.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <unistd.h>

#include "og/io/ply.hpp"
#include "og/planning/planner.hpp"
#include "og/eval/planning_protocol.hpp"
#include "og/synth/classes.hpp"
#include "og/synth/free_space.hpp"
#include "og/synth/labelled_cloud.hpp"
#include "og/synth/synth_scan.hpp"

namespace fs = std::filesystem;

namespace {

fs::path dataDir() {
  if (const char* env = std::getenv("OG_DATA_DIR")) return env;
  return OG_DATA_DIR;
}

struct BenchScene {
  std::string name;
  og::OctreeGraph graph;
  std::vector<Eigen::Vector3f> cloud;
  og::GroundTruthSpace gt;
  std::size_t ogx_bytes = 0;
};

std::size_t ogxBytes(const og::OctreeGraph& graph, const fs::path& dir) {
  const fs::path file = dir / "scene.ogx";
  graph.save(file);
  return static_cast<std::size_t>(fs::file_size(file));
}

BenchScene synthScene(const fs::path& tmp) {
  og::SynthScanConfig cfg;
  cfg.scene.preset = "medium";
  cfg.scene.seed = 1;
  cfg.max_frames = 2;
  cfg.write_mesh = false;
  cfg.observed_only = false;  // the whole scene cloud: the map holds every object
  const fs::path scan = tmp / "synth_medium_s1";
  fs::create_directories(scan);
  og::writeSynthScan(cfg, scan, "synth_medium_s1");
  BenchScene s;
  s.name = "synth-medium";
  s.graph = og::groundTruthGraph(scan);
  for (const auto& e : fs::directory_iterator(scan))
    if (e.path().string().ends_with("_vh_clean_2.ply")) s.cloud = og::readPly(e.path()).cloud.positions;
  s.gt = og::loadGroundTruthSpace(scan);
  s.ogx_bytes = ogxBytes(s.graph, tmp);
  return s;
}

std::optional<BenchScene> scannetScene(const fs::path& tmp) {
  const fs::path file = dataDir() / "scannet-scene0000" / "scene0000_00_vert_all.npy";
  if (!fs::exists(file)) return std::nullopt;
  const og::LabelledCloud lc = og::readLabelledCloud(file);
  std::map<std::uint32_t, og::NodeInput> nodes;
  std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> votes;
  for (std::size_t i = 0; i < lc.size(); ++i) {
    if (!lc.instance[i]) continue;
    nodes[lc.instance[i]].points.push_back(lc.cloud.positions[i]);
    ++votes[lc.instance[i]][lc.class_id[i]];
  }
  std::vector<og::NodeInput> inputs;
  for (auto& [id, in] : nodes) {
    std::uint32_t best = 0;
    std::size_t n = 0;
    for (const auto& [c, k] : votes[id])
      if (k > n) best = c, n = k;
    const auto cls = og::findSynthClass(best);
    in.id = id;
    in.label = cls ? std::string(cls->name) : "object";
    inputs.push_back(std::move(in));
  }
  BenchScene s;
  s.name = "scannet-scene0000_00";
  s.graph = og::buildOctreeGraph(std::move(inputs));
  s.cloud = lc.cloud.positions;
  s.gt = og::groundTruthSpaceFromJson(og::toJson(og::cloudFreeSpace(lc)), file.string());
  s.ogx_bytes = ogxBytes(s.graph, tmp);
  return s;
}

std::vector<std::unique_ptr<BenchScene>>& scenes() {
  static std::vector<std::unique_ptr<BenchScene>> s;
  return s;
}

og::PlanningProtocolConfig protocol() {
  og::PlanningProtocolConfig cfg;
  cfg.pairs = 100;
  return cfg;
}

void registerScene(const BenchScene& scene) {
  const og::PlanningProtocolConfig cfg = protocol();
  const auto pairs = std::make_shared<std::vector<og::PlanningPair>>(og::samplePlanningPairs(scene.gt, cfg));
  for (const bool dense : {false, true}) {
    auto planner = std::make_shared<og::GridPlanner>(
        dense ? og::GridPlanner::fromCloud(scene.cloud, cfg.planner, cfg.dense_voxel)
              : og::GridPlanner::fromGraph(scene.graph, cfg.planner));
    for (const auto algo : {og::SearchAlgorithm::AStar, og::SearchAlgorithm::Jps, og::SearchAlgorithm::MultiRes}) {
      const std::string name = fmt::format("BM_Plan/{}/{}/{}", scene.name, dense ? "point-cloud" : "octree-graph",
                                           og::algorithmName(algo));
      benchmark::RegisterBenchmark(name.c_str(), [planner, pairs, algo, &scene, dense](benchmark::State& state) {
        std::size_t k = 0, expanded = 0, ok = 0;
        for (auto _ : state) {
          const auto& p = (*pairs)[k++ % pairs->size()];
          const og::PlanResult r = planner->plan(p.start, p.goal, algo);
          benchmark::DoNotOptimize(r.length);
          expanded += r.nodes_expanded;
          ok += r.success;
        }
        state.counters["expanded"] = benchmark::Counter(double(expanded), benchmark::Counter::kAvgIterations);
        state.counters["planned"] = benchmark::Counter(double(ok), benchmark::Counter::kAvgIterations);
        state.counters["grid_cells"] = double(planner->grid().cellCount());
        state.counters["storage_B"] =
            dense ? double(scene.cloud.size() * 15) : double(og::graphOccupancyBytes(scene.graph));
      })->Unit(benchmark::kMillisecond);
    }
  }
}

void printSummary(const BenchScene& scene) {
  const og::PlanningEvaluation ev = og::evaluatePlanning(scene.graph, scene.gt, scene.cloud, protocol());
  std::cout << "\n== " << scene.name << " ==\n" << ev.text();
  std::cout << fmt::format("  .ogx file      {:>12} B\n", scene.ogx_bytes);
  const auto& g = *ev.score("octree-graph", "astar");
  const auto& m = *ev.score("octree-graph", "multires");
  const auto& c = *ev.score("point-cloud", "astar");
  std::cout << fmt::format(
      "  A* time: octree-graph {:.3f} ms, point cloud {:.3f} ms, ratio x{:.1f} (paper 32 vs 2154 ms, x67.3); "
      "octree-graph multi-resolution A* {:.3f} ms, ratio x{:.1f}\n",
      1e3 * g.mean_seconds, 1e3 * c.mean_seconds, c.mean_seconds / g.mean_seconds, 1e3 * m.mean_seconds,
      c.mean_seconds / m.mean_seconds);
  std::cout << fmt::format(
      "  storage: octrees {:.1f} KB (.ogx {:.1f} KB), point cloud {:.2f} MB, ratio x{:.0f} / x{:.0f} (paper 268 KB vs "
      "71 MB, x265)\n",
      ev.representations[0].storage_bytes / 1e3, scene.ogx_bytes / 1e3, ev.representations[1].storage_bytes / 1e6,
      double(ev.representations[1].storage_bytes) / double(ev.representations[0].storage_bytes),
      double(ev.representations[1].storage_bytes) / double(scene.ogx_bytes));
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const fs::path tmp = fs::temp_directory_path() / fmt::format("og_bench_planning_{}", ::getpid());
  fs::create_directories(tmp);
  scenes().push_back(std::make_unique<BenchScene>(synthScene(tmp)));
  if (auto s = scannetScene(tmp)) {
    scenes().push_back(std::make_unique<BenchScene>(std::move(*s)));
  } else {
    std::cerr << "shared data not found: ScanNet scene0000_00 skipped\n";
  }
  for (const auto& s : scenes()) registerScene(*s);
  benchmark::RunSpecifiedBenchmarks();
  for (const auto& s : scenes()) printSummary(*s);
  benchmark::Shutdown();
  fs::remove_all(tmp);
  return 0;
}
