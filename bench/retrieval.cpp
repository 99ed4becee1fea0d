// Retrieval latency on generated 100- and 1000-node graphs (hash-512 features = label
// embedding + noise; 19 classes, one door per 100 nodes): text encoding alone, a target query
// and relational queries with pre-encoded text, a place in the room (on the same graphs with four
// walls around them), and parse + encode + execute end to end.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "og/graph/octree_graph.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "og/query/retrieval.hpp"

namespace {

constexpr std::array<const char*, 19> kClasses{
    "chair", "table", "lamp", "bed",   "nightstand", "couch",  "cabinet", "shelf", "desk", "box",
    "book",  "pillow", "plant", "tv",  "monitor",    "sink",   "towel",   "cup",   "trash can"};

std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
float uniform(std::uint64_t& s) { return float(mix(s++) >> 40) / float(1ull << 24); }

// Points on the faces of a box, ~10 cm apart.
std::vector<Eigen::Vector3f> boxPoints(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  std::vector<Eigen::Vector3f> pts;
  const Eigen::Vector3f ext = hi - lo;
  int n[3];
  for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::ceil(ext[a] / 0.1f)));
  for (int a = 0; a < 3; ++a)
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i <= n[(a + 1) % 3]; ++i)
        for (int j = 0; j <= n[(a + 2) % 3]; ++j) {
          Eigen::Vector3f p;
          p[a] = side ? hi[a] : lo[a];
          p[(a + 1) % 3] = lo[(a + 1) % 3] + ext[(a + 1) % 3] * float(i) / float(n[(a + 1) % 3]);
          p[(a + 2) % 3] = lo[(a + 2) % 3] + ext[(a + 2) % 3] * float(j) / float(n[(a + 2) % 3]);
          pts.push_back(p);
        }
  return pts;
}

struct Scene {
  og::HashTextEncoder encoder;
  og::OctreeGraph graph;
  std::unique_ptr<og::Retriever> retriever;
};

// Objects on a grid of 1.5 m cells (one per cell, random size and height, z up); with
// `walls`, four more nodes: walls 2.5 m tall around the grid.
const Scene& scene(int n, bool walls = false) {
  static std::map<int, std::unique_ptr<Scene>> cache;
  auto& s = cache[2 * n + (walls ? 1 : 0)];
  if (s) return *s;
  s = std::make_unique<Scene>();
  std::uint64_t seed = 7;
  const int side = static_cast<int>(std::ceil(std::sqrt(double(n))));
  std::vector<og::NodeInput> inputs;
  for (int i = 0; i < n; ++i) {
    og::NodeInput in;
    in.label = i % 100 == 50 ? "door" : kClasses[static_cast<std::size_t>(i) % kClasses.size()];
    const Eigen::Vector3f base(1.5f * float(i % side), 1.5f * float(i / side), 0.8f * uniform(seed));
    const Eigen::Vector3f size(0.2f + 0.8f * uniform(seed), 0.2f + 0.8f * uniform(seed),
                               0.1f + 1.0f * uniform(seed));
    in.points = boxPoints(base, base + size);
    const og::FeatureMatrix f = s->encoder.encode({in.label});
    in.visual_feature.assign(f.row(0).begin(), f.row(0).end());
    in.caption_feature = in.visual_feature;
    for (auto& x : in.visual_feature) x += 0.02f * (uniform(seed) - 0.5f);
    inputs.push_back(std::move(in));
  }
  const float far = 1.5f * float(side) + 0.5f;
  const std::array<std::pair<Eigen::Vector3f, Eigen::Vector3f>, 4> sides{{
      {{-0.6f, -0.6f, 0}, {far, -0.5f, 2.5f}},
      {{-0.6f, far, 0}, {far, far + 0.1f, 2.5f}},
      {{-0.6f, -0.5f, 0}, {-0.5f, far, 2.5f}},
      {{far, -0.5f, 0}, {far + 0.1f, far, 2.5f}},
  }};
  for (std::size_t k = 0; walls && k < sides.size(); ++k) {
    og::NodeInput in;
    in.label = "wall";
    in.points = boxPoints(sides[k].first, sides[k].second);
    const og::FeatureMatrix f = s->encoder.encode({in.label});
    in.visual_feature.assign(f.row(0).begin(), f.row(0).end());
    in.caption_feature = in.visual_feature;
    inputs.push_back(std::move(in));
  }
  s->graph = og::buildOctreeGraph(std::move(inputs));
  s->retriever = std::make_unique<og::Retriever>(s->graph, s->encoder);
  return *s;
}

void BM_EncodeText(benchmark::State& state) {
  const og::HashTextEncoder encoder;
  for (auto _ : state) benchmark::DoNotOptimize(encoder.encode({"office chair"}));
}
BENCHMARK(BM_EncodeText)->Unit(benchmark::kMicrosecond);

void runPlan(benchmark::State& state, const std::string& utterance, bool walls = false) {
  const Scene& s = scene(static_cast<int>(state.range(0)), walls);
  const og::QueryPlan plan = s.retriever->parser().parse(utterance).plan();
  const og::TextFeatures features = s.retriever->encodeNouns(plan);
  std::size_t answers = 0;
  for (auto _ : state) {
    const og::Answer a = s.retriever->execute(plan, features);
    answers = a.ranked.size();
    benchmark::DoNotOptimize(a.ranked.data());
  }
  state.counters["nodes"] = double(s.graph.nodes.size());
  state.counters["answers"] = double(answers);
}

// Query(target): score every node, rank candidates then the rest.
void BM_TargetQuery(benchmark::State& state) { runPlan(state, "the chair"); }
BENCHMARK(BM_TargetQuery)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

// Query(reference, relation, target) on centre distances.
void BM_RelationalClosest(benchmark::State& state) {
  runPlan(state, "the chair closest to the door");
}
BENCHMARK(BM_RelationalClosest)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

// A support relation (stored edges, or computed like one where the graph has none).
void BM_RelationalOn(benchmark::State& state) { runPlan(state, "the lamp on the table"); }
BENCHMARK(BM_RelationalOn)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

// Two levels: the lamp on the nightstand closest to the bed.
void BM_RelationalChain(benchmark::State& state) {
  runPlan(state, "the lamp on the nightstand closest to the bed");
}
BENCHMARK(BM_RelationalChain)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

// Two conditions on one target: a predicate, then closest among the chairs it holds for.
void BM_RelationalConditions(benchmark::State& state) {
  runPlan(state, "the chair next to the table and closest to the door");
}
BENCHMARK(BM_RelationalConditions)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

// A place in the room: the walls' leaves seen from above (gathered per query), then the corner
// distance of every chair.
void BM_RoomCorner(benchmark::State& state) { runPlan(state, "the chair in the corner", true); }
BENCHMARK(BM_RoomCorner)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

// Parse + encode + execute.
void BM_QueryEndToEnd(benchmark::State& state) {
  const Scene& s = scene(static_cast<int>(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(s.retriever->query("the chair closest to the door").ok());
}
BENCHMARK(BM_QueryEndToEnd)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
