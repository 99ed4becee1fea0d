// octree-graph batch and the dataset-level evaluations end to end on three small synthetic
// scans: same outputs as `build`, resumable, a failed scan does not stop the others, a killed
// batch finishes only the missing scans, per-scene rows equal the single-scene evaluations.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "testing.hpp"

extern char** environ;

namespace og {
namespace {

namespace fs = std::filesystem;
using testing::contains;
using testing::readFileBytes;
using testing::runCli;

nlohmann::json readBatchJson(const fs::path& file) { return nlohmann::json::parse(readFileBytes(file)); }

class BatchCli : public ::testing::Test {
 protected:
  // Three small scans (the small preset, seeds 1–3, 24 frames) shared by the suite's processes.
  static void SetUpTestSuite() {
    const std::string config = R"({"cloud_spacing": 0.05, "write_mesh": false, "max_frames": 24})";
    scans_ = new fs::path(testing::sharedFixture("batch_scans", config, [&](const fs::path& folder) {
      testing::writeFileBytes(folder / "synth.json", config);
      for (const char* seed : {"1", "2", "3"}) {
        const auto r = runCli({"synth", "--preset", "small", "--seed", seed, "--config",
                               (folder / "synth.json").string(), "--data", testing::dataDir().string(),
                               "--out", (folder / "scans" / (std::string("seed") + seed)).string(), "-q"});
        if (r.exit_code != 0) throw std::runtime_error("synth failed: " + r.err);
      }
    }) / "scans");
  }
  static void TearDownTestSuite() {
    delete scans_;
    scans_ = nullptr;
  }
  static const fs::path& scans() { return *scans_; }
  std::vector<std::string> batchArgs(const fs::path& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{"batch", scans().string(), "--out", out.string(), "--data",
                                  testing::dataDir().string(), "--stride", "2"};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  testing::TempDir t_;

 private:
  static fs::path* scans_;
};
fs::path* BatchCli::scans_ = nullptr;

TEST_F(BatchCli, BuildsEveryScanAsBuildDoesAndARerunSkipsThem) {
  const fs::path out = t_ / "out";
  const auto r = runCli(batchArgs(out, {"--jobs", "2", "--eval", "instance,agnostic"}));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "3 ok, 0 failed, 0 pending of 3 scans")) << r.out;
  // The same bytes as a `build` of the scan with the same options.
  const auto b = runCli({"build", (scans() / "seed2").string(), "--data", testing::dataDir().string(),
                         "--stride", "2", "--out", (t_ / "direct").string(), "-q"});
  ASSERT_EQ(b.exit_code, 0) << b.err;
  for (const char* file : {"scene.ogx", "vertex_labels.npy", "pred/seed2.txt", "pred_agnostic/seed2.txt"})
    EXPECT_EQ(readFileBytes(out / "seed2" / file), readFileBytes(t_ / "direct" / file)) << file;
  const nlohmann::json summary = readBatchJson(out / "summary.json");
  ASSERT_EQ(summary["scans"].size(), 3u);
  for (const auto& s : summary["scans"]) {
    EXPECT_EQ(s["status"], "ok");
    EXPECT_GT(s["peak_rss_bytes"].get<double>(), 1e6);
    EXPECT_GT(s["counts"]["instances"].get<int>(), 0);
    EXPECT_TRUE(s["metrics"]["ap50"].is_number());
    EXPECT_TRUE(s["metrics"]["agnostic_ap50"].is_number());
  }
  // The record's figures are the evaluation's own.
  const nlohmann::json eval = readBatchJson(out / "seed1/eval/agnostic.json");
  EXPECT_EQ(summary["scans"][0]["metrics"]["agnostic_ap50"], eval["ap50"]);

  const auto stamp = fs::last_write_time(out / "seed1/scene.ogx");
  const auto again = runCli(batchArgs(out, {"--jobs", "2", "--eval", "instance,agnostic"}));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_TRUE(contains(again.out, "this run: 0 built, 3 skipped")) << again.out;
  EXPECT_EQ(fs::last_write_time(out / "seed1/scene.ogx"), stamp);

  fs::remove_all(out / "seed3");
  const auto missing = runCli(batchArgs(out, {"--jobs", "2", "--eval", "instance,agnostic"}));
  EXPECT_TRUE(contains(missing.out, "this run: 1 built, 2 skipped")) << missing.out;
  const auto other = runCli(batchArgs(out, {"--preset", "improved"}));  // another config
  EXPECT_TRUE(contains(other.out, "this run: 3 built, 0 skipped")) << other.out;
}

TEST_F(BatchCli, AFailedScanIsReportedAndTheOthersFinish) {
  const fs::path list = t_ / "scans.txt";
  fs::create_directories(t_ / "broken/depth");
  fs::create_directories(t_ / "broken/pose");  // a ScanNet layout with no intrinsics
  testing::writeFileBytes(list, (scans() / "seed1").string() + "\n" + (t_ / "broken").string() + "\n");
  const auto r = runCli({"batch", list.string(), "--out", (t_ / "out").string(), "--data",
                         testing::dataDir().string(), "--stride", "2"});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "broken")) << r.out;
  EXPECT_TRUE(contains(r.out, "FAILED  at build (exit 2)")) << r.out;
  EXPECT_TRUE(contains(r.out, "1 ok, 1 failed")) << r.out;
  EXPECT_TRUE(fs::exists(t_ / "out/seed1/scene.ogx"));
  EXPECT_FALSE(fs::exists(t_ / "out/broken"));
  EXPECT_TRUE(contains(readFileBytes(t_ / "out/logs/broken.log"), "error: ")) << readFileBytes(t_ / "out/logs/broken.log");
  const auto report = runCli({"batch", list.string(), "--out", (t_ / "out").string(), "--report-only"});
  EXPECT_EQ(report.exit_code, 1);
  EXPECT_TRUE(contains(readFileBytes(t_ / "out/summary.csv"), "broken,failed,"));
  // Bad input to batch itself: exit 2 and nothing written.
  const auto bad = runCli({"batch", (t_ / "nowhere").string(), "--out", (t_ / "bad").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(contains(bad.err, "nowhere: does not exist")) << bad.err;
  EXPECT_FALSE(fs::exists(t_ / "bad"));
  const auto shard = runCli({"batch", list.string(), "--out", (t_ / "bad").string(), "--shard", "2/2"});
  EXPECT_EQ(shard.exit_code, 2);
  EXPECT_TRUE(contains(shard.err, "K must be in 0")) << shard.err;
}

TEST_F(BatchCli, AKilledBatchRerunFinishesOnlyTheMissingScans) {
  const fs::path out = t_ / "out";
  std::vector<std::string> args = batchArgs(out, {"--jobs", "1", "-q"});
  const std::string program = testing::cliPath().string();
  std::vector<char*> argv{const_cast<char*>(program.c_str())};
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, program.c_str(), nullptr, nullptr, argv.data(), environ), 0);
  // Kill it once the first scan is recorded, while the second builds.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (!fs::exists(out / "logs/seed1.json") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(fs::exists(out / "logs/seed1.json"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the orphaned step ends (SIGTERM)
  const auto r = runCli(batchArgs(out, {"--jobs", "1"}));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json summary = readBatchJson(out / "summary.json");
  EXPECT_EQ(summary["scans"][0]["this_run"], "skipped");
  EXPECT_EQ(summary["run"]["skipped"].get<int>() + summary["run"]["built"].get<int>(), 3);
  EXPECT_GE(summary["run"]["built"].get<int>(), 1);
  for (const auto& e : fs::directory_iterator(out))  // no temporary folder of the killed build
    EXPECT_FALSE(contains(e.path().filename().string(), ".tmp-")) << e.path();
}

TEST_F(BatchCli, DatasetEvaluationsGivePerSceneRowsAndThePooledRow) {
  const fs::path out = t_ / "out";
  ASSERT_EQ(runCli(batchArgs(out, {"--jobs", "2", "-q"})).exit_code, 0);
  const auto r = runCli({"eval", "instance", "--class-agnostic", "--pred", out.string(), "--json",
                         (t_ / "ag.json").string(), "--csv", (t_ / "ag.csv").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "dataset row: pooled")) << r.out;
  const nlohmann::json j = readBatchJson(t_ / "ag.json");
  ASSERT_EQ(j["dataset"]["scenes"].size(), 3u);
  // Each scene's row is that scene's own evaluation.
  const auto one = runCli({"eval", "instance", "--class-agnostic", "--pred", (out / "seed2/pred_agnostic").string(),
                           "--gt", (scans() / "seed2").string(), "--json", (t_ / "one.json").string()});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  EXPECT_NEAR(j["dataset"]["scenes"][1]["AP50"].get<double>(), readBatchJson(t_ / "one.json")["ap50"].get<double>(), 1e-12);
  // The dataset row is the pooled AP of the JSON's top level (not the mean of the rows).
  EXPECT_EQ(j["dataset"]["dataset"]["AP50"], j["ap50"]);
  const std::string csv = readFileBytes(t_ / "ag.csv");
  EXPECT_TRUE(contains(csv, "scene,AP,AP50,AP25\nseed1,")) << csv;
  EXPECT_TRUE(contains(csv, "\ndataset,")) << csv;
  // Ground truth from a folder of scans gives the same as each scene's own.
  const auto via_folder = runCli({"eval", "instance", "--class-agnostic", "--pred", out.string(), "--gt",
                                  scans().string(), "--json", (t_ / "ag2.json").string()});
  ASSERT_EQ(via_folder.exit_code, 0) << via_folder.err;
  EXPECT_EQ(readBatchJson(t_ / "ag2.json")["dataset"], j["dataset"]);

  const auto sem = runCli({"eval", "semantic", "--pred", out.string(), "--json", (t_ / "sem.json").string()});
  ASSERT_EQ(sem.exit_code, 0) << sem.err;
  const nlohmann::json s = readBatchJson(t_ / "sem.json");
  double mean = 0;
  for (const auto& row : s["dataset"]["scenes"]) mean += row["mIoU"].get<double>() / 3.0;
  EXPECT_NEAR(s["dataset"]["dataset"]["mIoU"].get<double>(), mean, 1e-12);  // HOV-SG: per-scene mean

  const auto ret = runCli({"eval", "retrieval", out.string(), "--data", testing::dataDir().string(), "--json",
                           (t_ / "ret.json").string()});
  ASSERT_EQ(ret.exit_code, 0) << ret.err;
  const nlohmann::json rj = readBatchJson(t_ / "ret.json");
  double hits = 0, queries = 0;
  for (const auto& row : rj["scenes"]) {
    hits += row["overall"]["hits_025"].get<double>();
    queries += row["overall"]["queries"].get<double>();
  }
  EXPECT_NEAR(rj["dataset"]["dataset"]["Acc@0.25"].get<double>(), hits / queries, 1e-12);  // pooled

  const auto plan = runCli({"eval", "planning", out.string(), "--pairs", "10", "--no-cloud", "--json",
                            (t_ / "plan.json").string()});
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  const nlohmann::json pj = readBatchJson(t_ / "plan.json");
  EXPECT_EQ(pj["dataset"]["scenes"].size(), 3u);
  // One column group per search, each pooled from its own scores (equal pairs: the mean).
  EXPECT_EQ(pj["dataset"]["columns"].size(), 3u * 4u);
  for (const std::string algo : {"astar", "jps", "multires"}) {
    double sum = 0;
    for (const auto& scene : pj["scenes"])
      for (const auto& score : scene["scores"])
        if (score["algorithm"] == algo) sum += score["success_rate"][2].get<double>();
    const std::string key = algo == "astar" ? "OG-A*" : algo == "jps" ? "OG-JPS" : "OG-multires";
    EXPECT_NEAR(pj["dataset"]["dataset"][key + " SR@0.25"].get<double>(), sum / 3.0, 1e-12) << key;
  }
}

}  // namespace
}  // namespace og
