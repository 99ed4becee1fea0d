// Natural-language parser throughput: 1000 generated Sr3D-style utterances (every template,
// synonyms, chains, facing clauses, plurals, multi-word names) parsed per iteration, without
// and with a vocabulary. items_per_second = parses per second; "understood" counts the
// utterances that parsed (all of them should).
#include <benchmark/benchmark.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "og/query/parser.hpp"

namespace {

constexpr std::array<const char*, 24> kClasses{
    "chair",        "office chair", "table",      "coffee table", "lamp",         "bed",
    "nightstand",   "sofa",         "door",       "window",       "kitchen cabinet", "trash can",
    "bookshelf",    "pillow",       "desk",       "monitor",      "tv",           "plant",
    "box",          "towel",        "sink",       "mirror",       "shelf",        "radiator"};

constexpr std::array<const char*, 8> kPlurals{"chairs", "shelves", "boxes", "pillows",
                                              "kitchen cabinets", "lamps", "beds", "couches"};

// {X} target, {Y} and {Z} anchors, {P} a plural.
constexpr std::array<const char*, 24> kTemplates{
    "the {X} that is closest to the {Y}",
    "find the {X} that is far from the {Y}",
    "choose the {X} between the {Y} and the {Z}",
    "the {X} in the middle of the {Y} and the {Z}",
    "select the {X} on the {Y}",
    "the {X} under the {Y}",
    "facing the front of the {Y}, pick the {X} to its left",
    "the {X} that is next to the {Y}",
    "the {X} above the {Y}",
    "the {X} supported by the {Y}",
    "the {X} supporting the {Y}",
    "the {X} on top of the {Y}",
    "the {X} beneath the {Y}",
    "show me the {X} that is nearest to the {Y}",
    "where is the {X} which is the farthest away from the {Y}?",
    "the {X} to the right of the {Y} when facing it",
    "the {X} in front of the {Y}",
    "the {X} behind the {Y}",
    "the closest {X} to the {Y}",
    "the {P} near the {Y}",
    "the {X} between the two {P}",
    "the {X} on the {Y} closest to the {Z}",
    "pick the {X} that is located inside the {Y}",
    "the {X}"};

// Several relations of one target ("and" conditions).
constexpr std::array<const char*, 6> kConditionTemplates{
    "the {X} next to the {Y} and closest to the {Z}",
    "the {X} on the {Y}, nearest the {Z}",
    "the {X} on the {Y} is next to the {Z}",
    "this is a {X}. it is next to the {Y}. it is in front of the {Z}.",
    "the {X} between the two {P} and near the {Y}",
    "facing the {Y}, the {X} under the {Z} and to the left of the {Y}"};

std::string fill(std::string text, const std::string& key, const std::string& value) {
  for (auto at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size()))
    text.replace(at, key.size(), value);
  return text;
}

template <std::size_t N>
std::vector<std::string> utterances(const std::array<const char*, N>& templates) {
  std::vector<std::string> out;
  std::uint32_t state = 12345;
  auto next = [&state](std::size_t n) {
    state = state * 1664525u + 1013904223u;  // fixed LCG: the same list every run
    return static_cast<std::size_t>(state >> 8) % n;
  };
  for (std::size_t i = 0; out.size() < 1000; ++i) {
    std::string u = templates[i % templates.size()];
    u = fill(u, "{X}", kClasses[next(kClasses.size())]);
    u = fill(u, "{Y}", kClasses[next(kClasses.size())]);
    u = fill(u, "{Z}", kClasses[next(kClasses.size())]);
    u = fill(u, "{P}", kPlurals[next(kPlurals.size())]);
    out.push_back(std::move(u));
  }
  return out;
}

void run(benchmark::State& state, const og::QueryParser& parser,
         const std::vector<std::string>& list = utterances(kTemplates)) {
  std::size_t understood = 0;
  for (auto _ : state) {
    understood = 0;
    for (const auto& u : list) {
      og::ParseResult result = parser.parse(u);
      understood += result.ok();
      benchmark::DoNotOptimize(result);
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * list.size()));
  state.counters["utterances"] = static_cast<double>(list.size());
  state.counters["understood"] = static_cast<double>(understood);
}

void BM_ParseNoVocabulary(benchmark::State& state) { run(state, og::QueryParser{}); }
BENCHMARK(BM_ParseNoVocabulary)->Unit(benchmark::kMillisecond);

void BM_ParseWithVocabulary(benchmark::State& state) {
  const std::vector<std::string> vocabulary(kClasses.begin(), kClasses.end());
  run(state, og::QueryParser(vocabulary));
}
BENCHMARK(BM_ParseWithVocabulary)->Unit(benchmark::kMillisecond);

void BM_ParseConditions(benchmark::State& state) {
  run(state, og::QueryParser{}, utterances(kConditionTemplates));
}
BENCHMARK(BM_ParseConditions)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
