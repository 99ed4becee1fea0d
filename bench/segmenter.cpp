// The built-in RGB-D segmenter on livingroom1-micro frames (640×480): frames and masks per
// second, at half resolution (the default) and at full resolution.
//   build/<dir>/bench/bench_segmenter [--benchmark_filter=...]
// Data: $OG_DATA_DIR or ../shared/data; skipped (exit 0) when livingroom1-micro is absent.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <vector>

#include "og/io/dataset.hpp"
#include "og/perception/rgbd_segmenter.hpp"

namespace {

std::filesystem::path sequence() {
  const char* env = std::getenv("OG_DATA_DIR");
  return std::filesystem::path(env ? env : OG_DATA_DIR) / "livingroom1-micro";
}

/// Eight frames spread over the sequence, loaded once.
const std::vector<og::Frame>& frames() {
  static const std::vector<og::Frame> f = [] {
    og::DatasetOptions options;
    options.stride = 27;
    const auto ds = og::openDataset(sequence(), options);
    std::vector<og::Frame> out;
    for (std::size_t i = 0; i < ds->frameCount(); ++i) out.push_back(ds->frame(i));
    return out;
  }();
  return f;
}

void run(benchmark::State& state, og::RgbdSegmenterConfig config) {
  og::RgbdSegmenter seg(config);
  const auto& f = frames();
  std::size_t i = 0, masks = 0;
  for (auto _ : state) {
    const og::SegmentedMasks s = seg.segment(f[i++ % f.size()]);
    masks += s.size();
    benchmark::DoNotOptimize(s.masks.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel("frames");
  state.counters["masks/s"] = benchmark::Counter(static_cast<double>(masks),
                                                 benchmark::Counter::kIsRate);
  state.counters["masks/frame"] =
      benchmark::Counter(static_cast<double>(masks) / static_cast<double>(state.iterations()));
}

/// The default: half resolution.
void BM_SegmentHalfResolution(benchmark::State& state) { run(state, {}); }

void BM_SegmentFullResolution(benchmark::State& state) {
  og::RgbdSegmenterConfig c;
  c.downsample = 1;
  run(state, c);
}

/// Region labels only (no per-mask images): the segmentation itself.
void BM_LabelHalfResolution(benchmark::State& state) {
  og::RgbdSegmenter seg;
  const auto& f = frames();
  std::size_t i = 0;
  for (auto _ : state) {
    const og::RegionLabels l = seg.label(f[i++ % f.size()]);
    benchmark::DoNotOptimize(l.labels.data());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.SetLabel("frames");
}

BENCHMARK(BM_SegmentHalfResolution)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SegmentFullResolution)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LabelHalfResolution)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  if (!std::filesystem::is_directory(sequence())) {
    std::cout << "livingroom1-micro not found at " << sequence() << ": skipped\n";
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
