// CLIP tokenizer throughput on class names and Sr3D-style utterances. items_per_second = texts
// per second; bytes_per_second = input text bytes per second.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "og/perception/clip_tokenizer.hpp"

namespace {

const og::ClipTokenizer& tokenizer() {
  static const og::ClipTokenizer t(std::filesystem::path(OG_DATA_DIR) /
                                   "clip/bpe_simple_vocab_16e6.txt.gz");
  return t;
}

const std::vector<std::string>& texts() {
  static const std::vector<std::string> t = [] {
    const char* objects[] = {"office chair", "coffee table", "kitchen cabinet", "bookshelf",
                             "trash can", "nightstand", "refrigerator", "shower curtain"};
    const char* forms[] = {"a photo of a {}", "the {} that is closest to the door",
                           "find the {} between the sofa and the window", "{}"};
    std::vector<std::string> out;
    for (const char* f : forms)
      for (const char* o : objects) {
        std::string s = f;
        s.replace(s.find("{}"), 2, o);
        out.push_back(s);
      }
    return out;
  }();
  return t;
}

void BM_ClipTokenize(benchmark::State& state) {
  const auto& t = tokenizer();
  std::int64_t bytes = 0;
  for (const auto& s : texts()) bytes += static_cast<std::int64_t>(s.size());
  for (auto _ : state)
    for (const auto& s : texts()) benchmark::DoNotOptimize(t.tokenize(s));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(texts().size()));
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_ClipTokenize)->Unit(benchmark::kMicrosecond);

void BM_ClipTokenizerLoad(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(
        og::ClipTokenizer(std::filesystem::path(OG_DATA_DIR) / "clip/bpe_simple_vocab_16e6.txt.gz"));
}
BENCHMARK(BM_ClipTokenizerLoad)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
