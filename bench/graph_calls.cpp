// The calls the Python module wraps, timed in C++ on one graph, so that bench/python_report.py
// can put the Python figures beside them: occupancy over a batch of points (one core) and a text
// query through og::ask. The graph: $OG_BENCH_GRAPH (an .ogx, e.g. a synth medium build).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <random>

#include "og/graph/octree_graph.hpp"
#include "og/graph/scene_occupancy.hpp"
#include "og/query/ask.hpp"
#include "og/query/graph_encoder.hpp"

namespace {

const og::OctreeGraph* graph() {
  static std::unique_ptr<og::OctreeGraph> g = [] {
    const char* file = std::getenv("OG_BENCH_GRAPH");
    return file ? std::make_unique<og::OctreeGraph>(og::OctreeGraph::load(file)) : nullptr;
  }();
  return g.get();
}

void BM_OccupiedPoints(benchmark::State& state) {
  if (!graph()) return state.SkipWithError("set OG_BENCH_GRAPH to an .ogx");
  const og::SceneOccupancy occupancy(*graph());
  const og::Box3f b = graph()->bounds();
  std::mt19937 rng(0);
  std::vector<Eigen::Vector3f> points(static_cast<std::size_t>(state.range(0)));
  for (auto& p : points)
    for (int k = 0; k < 3; ++k) p[k] = std::uniform_real_distribution<float>(b.min()[k], b.max()[k])(rng);
  std::vector<char> out(points.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < points.size(); ++i) out[i] = occupancy.occupied(points[i]);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_OccupiedPoints)->Arg(1'000'000)->Unit(benchmark::kMillisecond);

void ask(benchmark::State& state, const char* text) {
  if (!graph()) return state.SkipWithError("set OG_BENCH_GRAPH to an .ogx");
  const char* data = std::getenv("OG_DATA_DIR");
  const og::GraphEncoder encoder = og::textEncoderForGraph(*graph(), og::TextEncoderKind::Auto, data ? data : "");
  const og::Retriever retriever(*graph(), *encoder.encoder);
  for (auto _ : state) benchmark::DoNotOptimize(og::ask(retriever, text));
}
void BM_AskTarget(benchmark::State& state) { ask(state, "the chair"); }
void BM_AskRelation(benchmark::State& state) { ask(state, "the chair closest to the door"); }
BENCHMARK(BM_AskTarget)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AskRelation)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
