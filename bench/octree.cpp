// Octrees and the Octree-Graph on the ground-truth instances of ScanNet scene0000_00 (generated
// box objects when the shared data is absent): build throughput, point-query rates, encoded
// size per L_max, scene occupancy, .ogx save/load, and storage + mEOR of adaptive vs cubic
// octrees (BM_StorageEor, one iteration each; the numbers are its counters).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>

#include "og/graph/ogx.hpp"
#include "og/graph/scene_occupancy.hpp"
#include "og/io/npy.hpp"
#include "og/octree/codec.hpp"
#include "og/octree/eor.hpp"

namespace fs = std::filesystem;

namespace {

fs::path dataDir() {
  if (const char* env = std::getenv("OG_DATA_DIR")) return env;
  return OG_DATA_DIR;
}

struct Scene {
  std::vector<std::vector<Eigen::Vector3f>> objects;  // one per instance id, ascending id
  std::vector<std::uint32_t> ids;
  std::size_t points = 0;
  bool real = false;
};

Scene loadScene() {
  Scene s;
  const fs::path dir = dataDir() / "scannet-scene0000";
  const fs::path verts = dir / "scene0000_00_vert_all.npy", ins = dir / "scene0000_00_ins_label_all.npy";
  if (fs::exists(verts) && fs::exists(ins)) {
    const og::NpyArray v = og::readNpy(verts), l = og::readNpy(ins);
    const auto xyz = v.as<float>();
    const auto label = l.as<std::uint32_t>();
    const std::size_t cols = v.shape.at(1);
    std::map<std::uint32_t, std::vector<Eigen::Vector3f>> by_id;
    for (std::size_t i = 0; i < label.size(); ++i)
      if (label[i] != 0) by_id[label[i]].emplace_back(xyz[i * cols], xyz[i * cols + 1], xyz[i * cols + 2]);
    for (auto& [id, pts] : by_id) {
      s.ids.push_back(id);
      s.points += pts.size();
      s.objects.push_back(std::move(pts));
    }
    s.real = true;
    return s;
  }
  // Generated: 60 box surfaces of assorted sizes, 3 cm point spacing, in a 7 m room.
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> pos(0.0f, 6.0f), size(0.1f, 1.5f);
  for (std::uint32_t id = 1; id <= 60; ++id) {
    const Eigen::Vector3f lo(pos(rng), pos(rng), 0.5f * pos(rng) / 3.0f);
    const Eigen::Vector3f hi = lo + Eigen::Vector3f(size(rng), size(rng), size(rng));
    std::vector<Eigen::Vector3f> pts;
    for (float x = lo.x(); x <= hi.x(); x += 0.03f)
      for (float y = lo.y(); y <= hi.y(); y += 0.03f) {
        pts.emplace_back(x, y, lo.z());
        pts.emplace_back(x, y, hi.z());
      }
    for (float z = lo.z(); z <= hi.z(); z += 0.03f)
      for (float t = 0; t <= 1.0f; t += 0.02f) {
        pts.emplace_back(lo.x() + t * (hi.x() - lo.x()), lo.y(), z);
        pts.emplace_back(lo.x() + t * (hi.x() - lo.x()), hi.y(), z);
        pts.emplace_back(lo.x(), lo.y() + t * (hi.y() - lo.y()), z);
        pts.emplace_back(hi.x(), lo.y() + t * (hi.y() - lo.y()), z);
      }
    s.points += pts.size();
    s.ids.push_back(id);
    s.objects.push_back(std::move(pts));
  }
  return s;
}

const Scene& scene() {
  static const Scene s = loadScene();
  return s;
}

std::vector<og::Octree> buildAll(int depth, bool cubic) {
  std::vector<og::Octree> trees;
  for (const auto& pts : scene().objects)
    trees.push_back(cubic ? og::buildCubicOctree(pts, depth) : og::buildAdaptiveOctree(pts, depth));
  return trees;
}

void label(benchmark::State& state) {
  state.SetLabel(scene().real ? "scene0000_00 GT instances" : "generated boxes (no shared data)");
}

// Build throughput (points/s) and encoded size per L_max.
void BM_Build(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  const bool cubic = state.range(1) != 0;
  std::size_t bytes = 0, leaves = 0;
  for (auto _ : state) {
    bytes = leaves = 0;
    for (const auto& pts : scene().objects) {
      const og::Octree t = cubic ? og::buildCubicOctree(pts, depth) : og::buildAdaptiveOctree(pts, depth);
      bytes += t.encodedSize();
      leaves += t.leafCount();
      benchmark::DoNotOptimize(t);
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * scene().points));
  state.counters["scene_bytes"] = static_cast<double>(bytes);
  state.counters["bytes_per_object"] = static_cast<double>(bytes) / scene().objects.size();
  state.counters["leaves"] = static_cast<double>(leaves);
  label(state);
}
BENCHMARK(BM_Build)->ArgsProduct({{1, 2, 3, 4, 5, 6}, {0, 1}})->ArgNames({"L", "cubic"})
    ->Unit(benchmark::kMillisecond);

// Point occupancy per object: uniform points in each root box (hits and misses).
void BM_PointQuery(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  const auto trees = buildAll(depth, false);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<std::pair<std::uint32_t, Eigen::Vector3f>> queries;
  for (int q = 0; q < 1 << 16; ++q) {
    const auto k = static_cast<std::uint32_t>(rng() % trees.size());
    const og::Box3f& b = trees[k].rootBox();
    queries.emplace_back(k, b.min() + (b.max() - b.min()).cwiseProduct(Eigen::Vector3f(u(rng), u(rng), u(rng))));
  }
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (const auto& [k, p] : queries) hits += trees[k].occupied(p);
    benchmark::DoNotOptimize(hits);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * queries.size()));
  state.counters["hit_ratio"] = double(hits) / queries.size();
  label(state);
}
BENCHMARK(BM_PointQuery)->DenseRange(1, 6)->ArgName("L");

og::OctreeGraph sceneGraph(int depth) {
  std::vector<og::NodeInput> in;
  for (std::size_t i = 0; i < scene().objects.size(); ++i) {
    og::NodeInput n;
    n.id = scene().ids[i];
    n.label = "object";
    n.points = scene().objects[i];
    n.visual_feature.assign(512, 0.044f);
    n.caption_feature.assign(512, 0.044f);
    in.push_back(std::move(n));
  }
  og::GraphConfig config;
  config.octree.max_depth = depth;
  return og::buildOctreeGraph(std::move(in), config);
}

// Whole-graph build (octrees + edges with surface distances and relations).
void BM_BuildGraph(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(sceneGraph(4));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * scene().points));
  state.counters["edges"] = static_cast<double>(sceneGraph(4).edges.size());
  label(state);
}
BENCHMARK(BM_BuildGraph)->Unit(benchmark::kMillisecond);

// Scene occupancy: uniform points in the scene bounds (arg 0) or the scene's own points (arg 1).
void BM_SceneOccupancy(benchmark::State& state) {
  const og::OctreeGraph graph = sceneGraph(4);
  const og::SceneOccupancy occ(graph);
  std::vector<Eigen::Vector3f> queries;
  std::mt19937 rng(3);
  if (state.range(0) == 0) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const og::Box3f b = occ.bounds();
    for (int q = 0; q < 1 << 16; ++q)
      queries.push_back(b.min() + (b.max() - b.min()).cwiseProduct(Eigen::Vector3f(u(rng), u(rng), u(rng))));
  } else {
    for (const auto& pts : scene().objects) queries.insert(queries.end(), pts.begin(), pts.end());
  }
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    for (const auto& p : queries) hits += occ.occupied(p);
    benchmark::DoNotOptimize(hits);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * queries.size()));
  state.counters["hit_ratio"] = double(hits) / queries.size();
  state.SetLabel(state.range(0) == 0 ? "uniform in bounds" : "scene points");
}
BENCHMARK(BM_SceneOccupancy)->Arg(0)->Arg(1)->ArgName("on_points");

void BM_OgxSerialize(benchmark::State& state) {
  const og::OctreeGraph graph = sceneGraph(4);
  std::size_t size = 0;
  for (auto _ : state) size = og::serializeOgx(graph).size();
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * size));
  state.counters["file_bytes"] = static_cast<double>(size);
}
BENCHMARK(BM_OgxSerialize)->Unit(benchmark::kMicrosecond);

void BM_OgxParse(benchmark::State& state) {
  const auto bytes = og::serializeOgx(sceneGraph(4));
  for (auto _ : state) benchmark::DoNotOptimize(og::parseOgx(bytes, "scene.ogx"));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK(BM_OgxParse)->Unit(benchmark::kMicrosecond);

// Storage and mEOR per L_max, adaptive vs cubic (docs/algorithm.md §4; dilation 0.005 m, standard
// error < 2 % or 4 M samples per object).
void BM_StorageEor(benchmark::State& state) {
  const int depth = static_cast<int>(state.range(0));
  const bool cubic = state.range(1) != 0;
  double eor_sum = 0, se_sq_sum = 0, worst_rel = 0;
  std::size_t bytes = 0, unconverged = 0;
  std::int64_t samples = 0;
  for (auto _ : state) {
    const auto trees = buildAll(depth, cubic);
    eor_sum = se_sq_sum = worst_rel = 0;
    bytes = unconverged = 0;
    samples = 0;
    for (std::size_t i = 0; i < trees.size(); ++i) {
      const og::EorEstimate e = og::effectiveOccupancyRatio(trees[i], scene().objects[i]);
      eor_sum += e.eor;
      se_sq_sum += e.standard_error * e.standard_error;
      worst_rel = std::max(worst_rel, e.eor > 0 ? e.standard_error / e.eor : 1.0);
      unconverged += !e.converged;
      samples += e.samples;
      bytes += trees[i].encodedSize();
    }
  }
  const double n = static_cast<double>(scene().objects.size());
  state.counters["objects"] = n;
  state.counters["octree_bytes"] = static_cast<double>(bytes);
  state.counters["cloud_bytes"] = static_cast<double>(scene().points * 12);  // xyz float32
  state.counters["mEOR"] = eor_sum / n;
  state.counters["mEOR_se"] = std::sqrt(se_sq_sum) / n;
  state.counters["worst_rel_se"] = worst_rel;
  state.counters["unconverged"] = static_cast<double>(unconverged);
  state.counters["samples"] = static_cast<double>(samples);
  label(state);
}
BENCHMARK(BM_StorageEor)->ArgsProduct({{1, 2, 3, 4, 5, 6}, {0, 1}})->ArgNames({"L", "cubic"})
    ->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
