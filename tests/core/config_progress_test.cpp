#include <gtest/gtest.h>

#include <tuple>
#include <vector>

#include "og/core/config.hpp"
#include "og/core/progress.hpp"
#include "testing.hpp"

namespace og {
namespace {

struct Inner {
  double eps = 0.1;
  template <class V>
  void fields(V& v) {
    v("eps", eps);
  }
  void validate() const { configCheck(eps > 0, "inner.eps must be > 0"); }
};

struct Outer {
  int min_points = 25;
  bool enabled = true;
  std::string name = "scannet";
  std::vector<double> steps{0.7, 0.35};
  std::optional<int> limit;
  Inner inner;
  template <class V>
  void fields(V& v) {
    v("min_points", min_points);
    v("enabled", enabled);
    v("name", name);
    v("steps", steps);
    v("limit", limit);
    v("inner", inner);
  }
  void validate() const {
    configCheck(min_points >= 0, "min_points must be >= 0");
    inner.validate();
  }
};

TEST(Config, DefaultsThenOverrides) {
  const auto c = loadConfig<Outer>(nlohmann::json::parse(R"({"min_points": 10, "inner": {"eps": 0.5},
    "limit": 3})"), "c.json");
  EXPECT_EQ(c.min_points, 10);
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.name, "scannet");
  EXPECT_DOUBLE_EQ(c.inner.eps, 0.5);
  EXPECT_EQ(c.limit, 3);
}

TEST(Config, UnknownKeyNamesFileKeyAndKnownKeys) {
  try {
    loadConfig<Outer>(nlohmann::json::parse(R"({"inner": {"epsilon": 1}})"), "run.json");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("run.json"), std::string::npos) << msg;
    EXPECT_NE(msg.find("unknown key 'epsilon' in config.inner"), std::string::npos) << msg;
    EXPECT_NE(msg.find("known: eps"), std::string::npos) << msg;
  }
}

TEST(Config, WrongTypesAndValidationFail) {
  EXPECT_THROW(loadConfig<Outer>(nlohmann::json::parse(R"({"min_points": 1.5})"), "f"), InputError);
  EXPECT_THROW(loadConfig<Outer>(nlohmann::json::parse(R"({"enabled": 1})"), "f"), InputError);
  EXPECT_THROW(loadConfig<Outer>(nlohmann::json::parse(R"({"steps": [1, "x"]})"), "f"), InputError);
  EXPECT_THROW(loadConfig<Outer>(nlohmann::json::parse(R"({"inner": {"eps": -1}})"), "f"),
               InputError);
  EXPECT_THROW(loadConfig<Outer>(nlohmann::json::parse(R"([1])"), "f"), InputError);
}

TEST(Config, JsonRoundTrip) {
  Outer c;
  c.min_points = 7;
  c.inner.eps = 0.25;
  const auto j = toJson(c);
  EXPECT_EQ(j["min_points"], 7);
  EXPECT_TRUE(j["limit"].is_null());
  const auto back = loadConfig<Outer>(j, "roundtrip");
  EXPECT_EQ(back.min_points, 7);
  EXPECT_DOUBLE_EQ(back.inner.eps, 0.25);
  EXPECT_EQ(back.steps, c.steps);
}

TEST(Config, LoadJsonFileErrorsNameTheFile) {
  testing::TempDir dir;
  EXPECT_THROW(loadJsonFile(dir / "missing.json"), InputError);
  testing::writeFileBytes(dir / "bad.json", "{ nope");
  try {
    loadJsonFile(dir / "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: invalid JSON"), std::string::npos);
  }
}

TEST(Progress, FormatsRateAndEta) {
  EXPECT_EQ(Progress::formatLine("lift", 50, 100, 10.0), "lift         50/100 ( 50%)  5.0/s  ETA 0:10");
  EXPECT_EQ(Progress::formatLine("read", 3, 0, 2.0), "read         3  1.5/s  2.0 s");
}

TEST(Progress, SilentWhenNotTerminalOrQuiet) {
  std::FILE* f = std::tmpfile();
  Progress p(Progress::Options{.stream = f});
  EXPECT_FALSE(p.enabled());  // a file is not a terminal
  p.begin("x", 3);
  p.advance(3);
  p.finish();
  EXPECT_EQ(p.done(), 3u);
  EXPECT_EQ(std::ftell(f), 0);
  Progress forced(Progress::Options{.stream = f, .force = true});
  forced.begin("y", 2);
  forced.advance(2);
  forced.finish();
  EXPECT_GT(std::ftell(f), 0);
  std::fclose(f);
  EXPECT_FALSE(Progress(Progress::Options{.quiet = true, .force = true}).enabled());
}

TEST(Progress, ACallbackGetsTheLinesInsteadOfTheStream) {
  std::FILE* f = std::tmpfile();
  std::vector<std::tuple<std::string, std::size_t, std::size_t, bool>> calls;
  Progress p(Progress::Options{.stream = f, .callback = [&](const std::string& stage, std::size_t done,
                                                            std::size_t total, bool final) {
                                 calls.emplace_back(stage, done, total, final);
                               }});
  EXPECT_TRUE(p.enabled());  // a callback draws whatever the stream is
  p.begin("lift", 4);
  p.advance(2);  // within 100 ms of begin: not drawn
  p.advance(2);
  p.finish();
  p.begin("ifa", 0);
  p.finish();
  using Call = std::tuple<std::string, std::size_t, std::size_t, bool>;
  EXPECT_EQ(calls, (std::vector<Call>{{"lift", 0, 4, false}, {"lift", 4, 4, true}, {"ifa", 0, 0, false}, {"ifa", 0, 0, true}}));
  EXPECT_EQ(std::ftell(f), 0);
  std::fclose(f);
  EXPECT_FALSE(Progress(Progress::Options{.quiet = true, .callback = [](auto&&...) {}}).enabled());
}

}  // namespace
}  // namespace og
