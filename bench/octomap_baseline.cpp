// Our octrees against OctoMap (Debian liboctomap, octomap::OcTree) on the same points: build
// throughput (points/s), point-query rate and storage. Two clouds (argument `cloud`): 0 = the
// ground-truth instances of ScanNet scene0000_00 (../shared/data or $OG_DATA_DIR), 1 = a
// synthetic room of 48 box and sphere surfaces. Two matched pairs (argument `kind`):
//   0 ours-objects  per-instance adaptive octrees at L_max 4 + SceneOccupancy (the paper's map)
//   1 ours-cube     one cubic octree over the whole cloud at depth 8 (leaf = side / 256)
//   2 octomap-obj   OcTree at resolution cbrt(occupied volume / leaves) of kind 0
//   3 octomap-cube  OcTree at the leaf size of kind 1
// OctoMap is fed each point as an occupied endpoint (updateNode, lazy, then
// updateInnerOccupancy + prune): no free-space ray casting, as our octrees have none. BM_RayInsert
// is OctoMap's usual insertPointCloud from the room centre, for reference. BM_Storage (one
// iteration) reports bytes: our encodings vs OcTree::memoryUsage() and its .bt / .ot streams.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdlib>
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>

#include "og/graph/scene_occupancy.hpp"
#include "og/io/npy.hpp"
#include "og/octree/octree.hpp"

namespace fs = std::filesystem;
using V = Eigen::Vector3f;

namespace {

constexpr int kObjectDepth = 4, kCubeDepth = 8;

struct Cloud {
  std::vector<std::vector<V>> objects;  // points per instance
  std::vector<V> all;                   // every instance point
  std::string name;
};

fs::path dataDir() {
  if (const char* env = std::getenv("OG_DATA_DIR")) return env;
  return OG_DATA_DIR;
}

Cloud scanNet() {
  Cloud c;
  const fs::path dir = dataDir() / "scannet-scene0000";
  const fs::path verts = dir / "scene0000_00_vert_all.npy";
  const fs::path ins = dir / "scene0000_00_ins_label_all.npy";
  if (!fs::exists(verts) || !fs::exists(ins)) return c;
  const og::NpyArray v = og::readNpy(verts);
  const auto label = og::readNpy(ins).as<std::uint32_t>();
  const auto xyz = v.as<float>();
  const std::size_t cols = v.shape.at(1);
  std::map<std::uint32_t, std::vector<V>> by_id;
  for (std::size_t i = 0; i < label.size(); ++i)
    if (label[i] != 0)
      by_id[label[i]].emplace_back(xyz[i * cols], xyz[i * cols + 1], xyz[i * cols + 2]);
  for (auto& [id, pts] : by_id) c.objects.push_back(std::move(pts));
  c.name = "scene0000_00 GT instances";
  return c;
}

// 48 objects in an 8 × 8 × 3 m room: box and sphere surfaces, uniform random points at about
// 1 point per 4 cm² (2.2 cm mean spacing, like a ScanNet mesh).
Cloud synthetic() {
  Cloud c;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int k = 0; k < 48; ++k) {
    const V size(0.15f + 1.6f * u(rng), 0.15f + 1.6f * u(rng), 0.1f + 1.2f * u(rng));
    const V lo(u(rng) * (8 - size.x()), u(rng) * (8 - size.y()), u(rng) * (3 - size.z()));
    std::vector<V> pts;
    if (k % 3 == 2) {  // sphere of the box's smallest half-extent
      const float r = 0.5f * size.minCoeff();
      const V centre = lo + 0.5f * size;
      const auto n = static_cast<int>(4 * std::numbers::pi_v<float> * r * r * 2500);
      std::normal_distribution<float> g;
      for (int i = 0; i < n; ++i)
        pts.push_back(centre + r * V(g(rng), g(rng), g(rng)).normalized());
    } else {
      const V hi = lo + size;
      const float area[3] = {size.y() * size.z(), size.x() * size.z(), size.x() * size.y()};
      for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side) {
          const auto n = static_cast<int>(area[a] * 2500);
          for (int i = 0; i < n; ++i) {
            V p = lo + size.cwiseProduct(V(u(rng), u(rng), u(rng)));
            p[a] = side ? hi[a] : lo[a];
            pts.push_back(p);
          }
        }
    }
    c.objects.push_back(std::move(pts));
  }
  c.name = "synthetic boxes + spheres";
  return c;
}

const Cloud& cloud(int which) {
  static const Cloud clouds[2] = {
      [] {
        Cloud c = scanNet();
        for (const auto& o : c.objects) c.all.insert(c.all.end(), o.begin(), o.end());
        return c;
      }(),
      [] {
        Cloud c = synthetic();
        for (const auto& o : c.objects) c.all.insert(c.all.end(), o.begin(), o.end());
        return c;
      }()};
  return clouds[which];
}

// ---- the four structures

struct Ours {
  og::OctreeGraph graph;  // nodes only (kind 0)
  og::SceneOccupancy occupancy;
  og::Octree cube;  // kind 1
};

og::OctreeGraph objectNodes(const Cloud& c) {
  og::OctreeGraph g;
  for (std::size_t i = 0; i < c.objects.size(); ++i) {
    og::GraphNode n;
    n.id = static_cast<std::uint32_t>(i + 1);
    n.octree = og::buildAdaptiveOctree(c.objects[i], kObjectDepth);
    g.nodes.push_back(std::move(n));
  }
  return g;
}

og::Octree sceneCube(const Cloud& c) { return og::buildCubicOctree(c.all, kCubeDepth); }

std::unique_ptr<octomap::OcTree> octoMap(const Cloud& c, double resolution) {
  auto t = std::make_unique<octomap::OcTree>(resolution);
  for (const V& p : c.all) t->updateNode(octomap::point3d(p.x(), p.y(), p.z()), true, true);
  t->updateInnerOccupancy();
  t->prune();
  return t;
}

// Resolutions matched to our two structures.
double objectResolution(const Cloud& c) {
  double volume = 0, leaves = 0;
  for (const auto& o : c.objects) {
    const og::Octree t = og::buildAdaptiveOctree(o, kObjectDepth);
    volume += t.occupiedVolume();
    leaves += static_cast<double>(t.leafCount());
  }
  return std::cbrt(volume / leaves);
}
double cubeResolution(const Cloud& c) { return sceneCube(c).cellSize(kCubeDepth).x(); }

double resolution(const Cloud& c, int kind) {
  return kind == 2 ? objectResolution(c) : cubeResolution(c);
}

bool ready(benchmark::State& state, int which) {
  if (cloud(which).objects.empty()) {
    state.SkipWithError("shared data not found (scannet-scene0000)");
    return false;
  }
  return true;
}

const char* kKindName[4] = {"ours objects L4 + SceneOccupancy", "ours scene cube L8",
                            "OcTree, res matched to objects L4", "OcTree, res = cube L8 leaf"};

void label(benchmark::State& state, int which, int kind) {
  state.SetLabel(std::string(kKindName[kind]) + " | " + cloud(which).name);
}

std::size_t octoMapOccupiedLeaves(const octomap::OcTree& t) {
  std::size_t n = 0;
  for (auto it = t.begin_leafs(); it != t.end_leafs(); ++it) n += t.isNodeOccupied(*it);
  return n;
}

// ---- build throughput

void BM_Build(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0)), kind = static_cast<int>(state.range(1));
  if (!ready(state, which)) return;
  const Cloud& c = cloud(which);
  const double res = kind >= 2 ? resolution(c, kind) : 0;
  double leaves = 0;
  for (auto _ : state) {
    if (kind == 0) {
      const og::OctreeGraph g = objectNodes(c);
      const og::SceneOccupancy occ(g);
      benchmark::DoNotOptimize(occ);
      leaves = 0;
      for (const auto& n : g.nodes) leaves += static_cast<double>(n.octree.leafCount());
    } else if (kind == 1) {
      const og::Octree t = sceneCube(c);
      benchmark::DoNotOptimize(t);
      leaves = static_cast<double>(t.leafCount());
    } else {
      const auto t = octoMap(c, res);
      benchmark::DoNotOptimize(t.get());
      leaves = static_cast<double>(t->getNumLeafNodes());
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * c.all.size()));
  state.counters["points"] = static_cast<double>(c.all.size());
  state.counters["leaves"] = leaves;  // OctoMap: leaf nodes after pruning (occupied and merged)
  if (kind >= 2) state.counters["res_m"] = res;
  label(state, which, kind);
}
BENCHMARK(BM_Build)->ArgsProduct({{0, 1}, {0, 1, 2, 3}})->ArgNames({"cloud", "kind"})
    ->Unit(benchmark::kMillisecond);

// OctoMap's usual insertion (rays from the room centre clear free space), for reference.
void BM_RayInsert(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  if (!ready(state, which)) return;
  const Cloud& c = cloud(which);
  const double res = objectResolution(c);
  octomap::Pointcloud scan;
  og::Box3f box;
  for (const V& p : c.all) scan.push_back(p.x(), p.y(), p.z()), box.extend(p);
  const V o = box.center();
  for (auto _ : state) {
    octomap::OcTree t(res);
    t.insertPointCloud(scan, octomap::point3d(o.x(), o.y(), o.z()), -1, false, true);
    benchmark::DoNotOptimize(t.size());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * c.all.size()));
  state.counters["res_m"] = res;
  state.SetLabel("OcTree insertPointCloud, discretized, res matched to objects L4 | " + c.name);
}
BENCHMARK(BM_RayInsert)->Arg(0)->Arg(1)->ArgName("cloud")->Unit(benchmark::kMillisecond);

// ---- point queries: 2^16 uniform points in the cloud's bounds (on_points 0) or the cloud's
// own points (on_points 1: every answer must be "occupied")

std::vector<V> queries(const Cloud& c, bool on_points) {
  if (on_points) return c.all;
  og::Box3f box;
  for (const V& p : c.all) box.extend(p);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<V> q;
  for (int i = 0; i < 1 << 16; ++i)
    q.push_back(box.min() + box.sizes().cwiseProduct(V(u(rng), u(rng), u(rng))));
  return q;
}

void BM_PointQuery(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0)), kind = static_cast<int>(state.range(1));
  const bool on_points = state.range(2) != 0;
  if (!ready(state, which)) return;
  const Cloud& c = cloud(which);
  const std::vector<V> q = queries(c, on_points);
  Ours ours;
  std::unique_ptr<octomap::OcTree> om;
  if (kind == 0) {
    ours.graph = objectNodes(c);
    ours.occupancy = og::SceneOccupancy(ours.graph);
  } else if (kind == 1) {
    ours.cube = sceneCube(c);
  } else {
    om = octoMap(c, resolution(c, kind));
  }
  std::size_t hits = 0;
  for (auto _ : state) {
    hits = 0;
    if (kind == 0) {
      for (const V& p : q) hits += ours.occupancy.occupied(p);
    } else if (kind == 1) {
      for (const V& p : q) hits += ours.cube.occupied(p);
    } else {
      for (const V& p : q) {
        const octomap::OcTreeNode* n = om->search(p.x(), p.y(), p.z());
        hits += n != nullptr && om->isNodeOccupied(n);
      }
    }
    benchmark::DoNotOptimize(hits);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * q.size()));
  state.counters["hit_ratio"] = static_cast<double>(hits) / static_cast<double>(q.size());
  label(state, which, kind);
}
BENCHMARK(BM_PointQuery)->ArgsProduct({{0, 1}, {0, 1, 2, 3}, {0, 1}})
    ->ArgNames({"cloud", "kind", "on_points"});

// Silences stderr (file descriptor 2, as the library writes with fprintf) while alive.
class Quiet {
 public:
  Quiet() {
    std::cerr.flush();
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 2), ::close(null);
  }
  ~Quiet() {
    std::cerr.flush();
    std::fflush(stderr);
    if (saved_ >= 0) ::dup2(saved_, 2), ::close(saved_);
  }
  Quiet(const Quiet&) = delete;
  Quiet& operator=(const Quiet&) = delete;

 private:
  int saved_ = -1;
};

// ---- storage (bytes); one iteration, the numbers are the counters

// Our in-memory size: the masks plus the per-mask child and cell tables and the leaf cells.
double oursMemory(const og::Octree& t) {
  return static_cast<double>(sizeof(og::Octree) + t.childMasks().size() * (1 + 4 + 6) +
                             t.leafCount() * 6);
}

void BM_Storage(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0)), kind = static_cast<int>(state.range(1));
  if (!ready(state, which)) return;
  const Cloud& c = cloud(which);
  double encoded = 0, memory = 0, leaves = 0, ot = 0, volume = 0;
  for (auto _ : state) {
    encoded = memory = leaves = ot = volume = 0;
    if (kind == 0) {
      for (const auto& n : objectNodes(c).nodes) {
        encoded += static_cast<double>(n.octree.encodedSize());
        memory += oursMemory(n.octree);
        leaves += static_cast<double>(n.octree.leafCount());
        volume += n.octree.occupiedVolume();
      }
    } else if (kind == 1) {
      const og::Octree t = sceneCube(c);
      encoded = static_cast<double>(t.encodedSize());
      memory = oursMemory(t);
      leaves = static_cast<double>(t.leafCount());
      volume = t.occupiedVolume();
    } else {
      const auto t = octoMap(c, resolution(c, kind));
      std::ostringstream bt, full;
      {
        const Quiet quiet;        // the library logs " done." to stderr
        t->writeBinaryConst(bt);  // .bt: 2 bits per child, max-likelihood occupancy
        t->write(full);           // .ot: full log-odds
      }
      encoded = static_cast<double>(bt.str().size());
      ot = static_cast<double>(full.str().size());
      memory = static_cast<double>(t->memoryUsage());
      leaves = static_cast<double>(octoMapOccupiedLeaves(*t));
      double v = 0;
      for (auto it = t->begin_leafs(); it != t->end_leafs(); ++it)
        if (t->isNodeOccupied(*it)) v += std::pow(it.getSize(), 3);
      volume = v;
      state.counters["res_m"] = t->getResolution();
    }
  }
  state.counters["file_bytes"] = encoded;  // ours: codec encodings; OctoMap: .bt stream
  if (kind >= 2) state.counters["ot_bytes"] = ot;
  state.counters["memory_bytes"] = memory;
  state.counters["occupied_leaves"] = leaves;
  state.counters["occupied_m3"] = volume;
  state.counters["cloud_bytes"] = static_cast<double>(12 * c.all.size());
  label(state, which, kind);
}
BENCHMARK(BM_Storage)->ArgsProduct({{0, 1}, {0, 1, 2, 3}})->ArgNames({"cloud", "kind"})
    ->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
