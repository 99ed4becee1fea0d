// The batch runner: scan lists, shards, config hashes, records, and runs of a stand-in program
// (a shell script that acts as `octree-graph build` / `eval`), so every rule is checked in
// milliseconds; tests/cli/batch_cli_test.cpp runs the real program.
#include "og/pipeline/batch.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <map>

#include "og/core/error.hpp"
#include "testing.hpp"

namespace fs = std::filesystem;
using og::testing::contains;
using og::testing::inputErrorOf;
using og::testing::readFileBytes;
using og::testing::writeFileBytes;

namespace og {
namespace {

/// A folder `octree-graph` recognises as a scan (ScanNet layout: depth/ and pose/).
fs::path makeScan(const fs::path& dir) {
  fs::create_directories(dir / "depth");
  fs::create_directories(dir / "pose");
  return dir;
}

nlohmann::json readJson(const fs::path& f) { return nlohmann::json::parse(readFileBytes(f)); }

TEST(BatchManifest, ReadsTextListsWithCommentsAndPerScanConfigs) {
  testing::TempDir t;
  makeScan(t / "scans/a");
  makeScan(t / "scans/b");
  writeFileBytes(t / "list.txt", "# two scans\nscans/a\n\n  scans/b  cfg/b.json  # its own config\n");
  const std::vector<std::string> sources{(t / "list.txt").string()};
  const BatchManifest m = readBatchManifest(sources);
  ASSERT_EQ(m.scans.size(), 2u);
  EXPECT_EQ(m.scans[0].name, "a");
  EXPECT_EQ(m.scans[0].path, fs::absolute(t / "scans/a").lexically_normal());
  EXPECT_TRUE(m.scans[0].options.empty());
  EXPECT_EQ(m.scans[1].name, "b");
  EXPECT_EQ(m.scans[1].options["config"], (t.path() / "cfg/b.json").lexically_normal().string());
}

TEST(BatchManifest, ReadsJsonManifestsWithNamesGroundTruthAndOptions) {
  testing::TempDir t;
  makeScan(t / "s/x");
  writeFileBytes(t / "m.json", R"({"version": 1, "options": {"preset": "improved", "perception": "oracle"},
    "scans": ["s/x", {"path": "s/x", "name": "x2", "gt": "gt/x", "stride": 2,
                      "config": {"mapping": {"preset": "scannet"}}, "perception": "percep"}]})");
  const std::vector<std::string> sources{(t / "m.json").string()};
  const BatchManifest m = readBatchManifest(sources);
  ASSERT_EQ(m.scans.size(), 2u);
  EXPECT_EQ(m.options["preset"], "improved");
  EXPECT_EQ(m.options["perception"], "oracle");  // a keyword, not a path
  EXPECT_EQ(m.scans[1].name, "x2");
  EXPECT_EQ(m.scans[1].gt, (t.path() / "gt/x").lexically_normal());
  EXPECT_EQ(m.scans[1].options["stride"], 2);
  EXPECT_TRUE(m.scans[1].options["config"].is_object());
  EXPECT_EQ(m.scans[1].options["perception"], (t.path() / "percep").lexically_normal().string());
}

TEST(BatchManifest, ReadsFoldersOfScansScanFoldersAndGlobs) {
  testing::TempDir t;
  makeScan(t / "all/scene2");
  makeScan(t / "all/scene1");
  fs::create_directories(t / "all/notes");  // not a scan: left out
  const std::vector<std::string> folder{(t / "all").string()};
  const BatchManifest m = readBatchManifest(folder);
  ASSERT_EQ(m.scans.size(), 2u);
  EXPECT_EQ(m.scans[0].name, "scene1");  // sorted
  EXPECT_EQ(m.scans[1].name, "scene2");
  const std::vector<std::string> one{(t / "all/scene2").string()};
  EXPECT_EQ(readBatchManifest(one).scans.size(), 1u);
  const std::vector<std::string> pattern{(t / "all/scene*").string()};
  EXPECT_EQ(readBatchManifest(pattern).scans.size(), 2u);
}

TEST(BatchManifest, BadListsGiveOneErrorNamingTheSourceAndProblem) {
  testing::TempDir t;
  makeScan(t / "a");
  makeScan(t / "x/a");
  const auto error = [](const std::vector<std::string>& sources) {
    return inputErrorOf([&] { readBatchManifest(sources); });
  };
  writeFileBytes(t / "missing.txt", "a\nnope\n");
  EXPECT_TRUE(contains(error({(t / "missing.txt").string()}), "missing.txt:2")) << error({(t / "missing.txt").string()});
  EXPECT_TRUE(contains(error({(t / "missing.txt").string()}), "does not exist"));
  writeFileBytes(t / "three.txt", "a b.json c\n");
  EXPECT_TRUE(contains(error({(t / "three.txt").string()}), "expected 'PATH [CONFIG.json]'"));
  writeFileBytes(t / "empty.txt", "# nothing\n");
  EXPECT_TRUE(contains(error({(t / "empty.txt").string()}), "lists no scan"));
  writeFileBytes(t / "key.json", R"({"scans": [{"path": "a", "presset": "improved"}]})");
  EXPECT_TRUE(contains(error({(t / "key.json").string()}), "unknown build option 'presset'"));
  writeFileBytes(t / "type.json", R"({"scans": [{"path": "a", "stride": "two"}]})");
  EXPECT_TRUE(contains(error({(t / "type.json").string()}), "'stride' has the wrong type"));
  writeFileBytes(t / "zero.json", R"({"scans": [{"path": "a", "stride": 0}]})");
  EXPECT_TRUE(contains(error({(t / "zero.json").string()}), "'stride' has the wrong type"));
  EXPECT_EQ(batchStride("auto"), "auto");
  EXPECT_EQ(batchStride("4"), 4);
  EXPECT_TRUE(contains(testing::inputErrorOf([] { batchStride("0"); }), "positive integer or \"auto\""));
  writeFileBytes(t / "top.json", R"({"scans": ["a"], "extra": 1})");
  EXPECT_TRUE(contains(error({(t / "top.json").string()}), "unknown key 'extra'"));
  writeFileBytes(t / "dataset.json", R"({"version": 1, "frames": []})");
  EXPECT_TRUE(contains(error({(t / "dataset.json").string()}), "is a dataset manifest"));
  EXPECT_TRUE(contains(error({(t / "a").string(), (t / "x/a").string()}), "two scans are named 'a'"));
  EXPECT_TRUE(contains(error({(t / "nothing*").string()}), "matches no scan folder"));
  EXPECT_TRUE(contains(error({}), "at least one"));
}

TEST(BatchShard, ParsesKOfNAndRejectsTheRest) {
  const Shard s = parseShard("2/4");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 4);
  EXPECT_FALSE(s.contains(0));
  EXPECT_TRUE(s.contains(2));
  EXPECT_TRUE(s.contains(6));
  for (const char* bad : {"4/4", "-1/4", "1/0", "a/b", "1", "1/2/3", "1/2x"})
    EXPECT_TRUE(contains(inputErrorOf([&] { parseShard(bad); }), "--shard")) << bad;
}

TEST(BatchShard, FollowsSlurmArrayVariables) {
  std::map<std::string, std::string> env;
  const auto get = [&](const char* name) -> const char* {
    const auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  };
  EXPECT_FALSE(shardFromSlurm(get).has_value());
  env = {{"SLURM_ARRAY_TASK_ID", "5"}, {"SLURM_ARRAY_TASK_MIN", "3"}, {"SLURM_ARRAY_TASK_MAX", "6"},
         {"SLURM_ARRAY_TASK_COUNT", "4"}};
  auto s = shardFromSlurm(get);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 2);
  EXPECT_EQ(s->count, 4);
  env = {{"SLURM_ARRAY_TASK_ID", "7"}, {"SLURM_ARRAY_TASK_MIN", "3"}, {"SLURM_ARRAY_TASK_STEP", "2"},
         {"SLURM_ARRAY_TASK_MAX", "7"}, {"SLURM_ARRAY_TASK_COUNT", "3"}};
  s = shardFromSlurm(get);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, 2);
  EXPECT_EQ(s->count, 3);
  env = {{"SLURM_ARRAY_TASK_ID", "0"}, {"SLURM_ARRAY_TASK_MAX", "2"}};  // count from min/max
  s = shardFromSlurm(get);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->count, 3);
  env = {{"SLURM_ARRAY_TASK_ID", "x"}};
  EXPECT_TRUE(contains(inputErrorOf([&] { shardFromSlurm(get); }), "not an integer"));
  env = {{"SLURM_ARRAY_TASK_ID", "9"}, {"SLURM_ARRAY_TASK_COUNT", "2"}};
  EXPECT_TRUE(contains(inputErrorOf([&] { shardFromSlurm(get); }), "is not one of 2 tasks"));
}

TEST(BatchArguments, ScanOptionsBeatTheBatchsWhichBeatTheManifests) {
  testing::TempDir t;
  BatchScan scan;
  scan.name = "a";
  scan.path = "/scans/a";
  scan.options = {{"stride", 3}, {"config", {{"mapping", {{"preset", "improved"}}}}}};
  BatchOptions o;
  o.build_options = {{"preset", "scannet"}, {"stride", 5}};
  const nlohmann::json manifest{{"preset", "replica"}, {"perception", "oracle"}, {"oracle_config", "perfect"}};
  const auto args = scanBuildArguments(scan, manifest, o, t / "a.config.json");
  const std::vector<std::string> expected{"build", "/scans/a", "--config", (t / "a.config.json").string(),
                                          "--perception", "oracle", "--preset", "scannet", "--stride", "3",
                                          "--oracle-config", "perfect"};
  EXPECT_EQ(args, expected);
  EXPECT_EQ(readJson(t / "a.config.json")["mapping"]["preset"], "improved");
  scan.options["stride"] = "auto";
  EXPECT_EQ(scanBuildArguments(scan, manifest, o, t / "a.config.json")[9], "auto");
}

TEST(BatchArguments, TheConfigHashFollowsEverythingThatChangesOutputs) {
  testing::TempDir t;
  BatchScan scan;
  scan.name = "a";
  scan.path = "/scans/a";
  BatchOptions o;
  o.program_version = "1.0";
  writeFileBytes(t / "c.json", R"({"stride": 2})");
  const std::vector<std::string> args{"build", "/scans/a", "--config", (t / "c.json").string()};
  const std::string h = scanConfigHash(scan, args, o);
  EXPECT_EQ(h.size(), 16u);
  EXPECT_EQ(h, scanConfigHash(scan, args, o));
  writeFileBytes(t / "c.json", R"({"stride": 3})");  // same file name, other content
  const std::string h_content = scanConfigHash(scan, args, o);
  EXPECT_NE(h, h_content);
  o.eval = {"instance"};
  EXPECT_NE(h_content, scanConfigHash(scan, args, o));
  o.eval.clear();
  o.program_version = "1.1";
  EXPECT_NE(h_content, scanConfigHash(scan, args, o));
  o.program_version = "1.0";
  scan.gt = "/gt/a";
  EXPECT_NE(h_content, scanConfigHash(scan, args, o));
}

TEST(BatchRecord, RoundTripsThroughJsonAndTheSummaryCsvHasEveryMetric) {
  ScanRecord r;
  r.name = "s1";
  r.scan = "/scans/s1";
  r.gt = "/scans/s1";
  r.status = "ok";
  r.this_run = "built";
  r.config_hash = "00ff";
  r.build_arguments = {"build", "/scans/s1"};
  r.build_seconds = 1.5;
  r.peak_rss_bytes = 3 << 20;
  r.counts = {{"frames", 12}, {"instances", 7}};
  r.metrics = {{"ap50", 0.5}};
  const ScanRecord back = ScanRecord::fromJson(r.toJson());
  nlohmann::json a = r.toJson(), b = back.toJson();
  a.erase("finished");
  b.erase("finished");
  EXPECT_EQ(a, b);
  EXPECT_EQ(back.name, "s1");
  EXPECT_EQ(back.config_hash, "00ff");
  EXPECT_EQ(back.peak_rss_bytes, 3u << 20);
  EXPECT_EQ(back.counts["instances"], 7);
  EXPECT_EQ(back.metrics["ap50"], 0.5);

  ScanRecord f;
  f.name = "s,2";
  f.status = "failed";
  f.failed_step = "build";
  f.error = "error: \"x\" broken";
  f.metrics = {{"miou", 0.25}};
  BatchSummary s;
  s.scans = {r, f};
  const std::string csv = s.csv();
  EXPECT_TRUE(contains(csv, "scene,status,this_run,build_seconds,eval_seconds,peak_rss_mb,frames,vertices,"
                            "instances,graph_nodes,ap50,miou,failed_step,error,scan,log\n"))
      << csv;
  EXPECT_TRUE(contains(csv, "s1,ok,built,1.500,0.000,3.0,12,,7,,0.5000,,,,/scans/s1,")) << csv;
  EXPECT_TRUE(contains(csv, "\"s,2\",failed,")) << csv;
  EXPECT_TRUE(contains(csv, ",\"error: \"\"x\"\" broken\",")) << csv;
  s.shard = {0, 2};
  EXPECT_TRUE(s.shardSucceeded());  // the failed scan is in shard 1
  s.shard = {1, 2};
  EXPECT_FALSE(s.shardSucceeded());
}

// A stand-in for the octree-graph program: `build SCAN ... --out OUT` writes OUT/report.json
// (and fails for a scan named "broken*"); `eval KIND ... --json FILE` writes a result.
class BatchRun : public ::testing::Test {
 protected:
  void SetUp() override {
    program_ = t_ / "fake-octree-graph";
    writeFileBytes(program_, R"(#!/bin/sh
cmd=$1; shift
if [ "$cmd" = build ]; then
  scan=$1; out=""
  while [ $# -gt 0 ]; do [ "$1" = --out ] && out=$2; shift; done
  case "$scan" in *broken*) echo "error: $scan: no depth frames" >&2; exit 2 ;; esac
  echo "building $scan with OMP_NUM_THREADS=$OMP_NUM_THREADS"
  echo "$scan" >> ")" + (t_ / "built.txt").string() + R"("
  mkdir -p "$out.tmp-x" && printf '{"dataset": {"frames": 3, "vertices": 10}, "counts": {"instances": 2}}' > "$out.tmp-x/report.json"
  rm -rf "$out" && mv "$out.tmp-x" "$out"
  exit 0
fi
if [ "$cmd" = eval ]; then
  kind=$1; json=""
  while [ $# -gt 0 ]; do [ "$1" = --json ] && json=$2; shift; done
  printf '{"ap": 0.25, "ap50": 0.5, "ap25": 0.75}' > "$json"
  exit 0
fi
exit 3
)");
    ::chmod(program_.c_str(), 0755);
    for (const char* name : {"s0", "s1", "broken2", "s3"}) makeScan(t_ / "scans" / name);
  }
  BatchManifest manifest(std::vector<std::string> names = {"s0", "s1", "broken2", "s3"}) {
    BatchManifest m;
    for (const auto& n : names) {
      const std::vector<std::string> one{(t_ / "scans" / n).string()};
      m.scans.push_back(readBatchManifest(one).scans.front());
    }
    return m;
  }
  BatchOptions options() {
    BatchOptions o;
    o.program = program_;
    o.program_version = "test";
    o.out = t_ / "out";
    o.jobs = 2;
    o.threads_per_job = 3;
    return o;
  }
  std::vector<std::string> built() {
    std::vector<std::string> names;
    std::ifstream in(t_ / "built.txt");
    for (std::string line; std::getline(in, line);) names.push_back(fs::path(line).filename().string());
    std::sort(names.begin(), names.end());
    fs::remove(t_ / "built.txt");
    return names;
  }
  testing::TempDir t_;
  fs::path program_;
};

TEST_F(BatchRun, BuildsEveryScanRecordsFailuresAndGoesOn) {
  const testing::ScopedEnv threads("OMP_NUM_THREADS", std::nullopt);  // threads_per_job decides
  std::vector<std::string> finished;
  const BatchSummary s = runBatch(manifest(), options(), [&](const ScanRecord& r, std::size_t, std::size_t total) {
    EXPECT_EQ(total, 4u);
    finished.push_back(r.name);
  });
  EXPECT_EQ(finished.size(), 4u);
  EXPECT_EQ(s.ok, 3u);
  EXPECT_EQ(s.failed, 1u);
  EXPECT_EQ(s.built, 3u);
  EXPECT_FALSE(s.shardSucceeded());
  EXPECT_EQ(built(), (std::vector<std::string>{"s0", "s1", "s3"}));
  const ScanRecord& broken = s.scans[2];
  EXPECT_EQ(broken.status, "failed");
  EXPECT_EQ(broken.failed_step, "build");
  EXPECT_EQ(broken.exit_code, 2);
  EXPECT_TRUE(contains(broken.error, "no depth frames")) << broken.error;
  const fs::path out = t_ / "out";
  EXPECT_TRUE(contains(readFileBytes(out / "logs/s0.log"), "OMP_NUM_THREADS=3"));
  EXPECT_TRUE(contains(readFileBytes(out / "logs/s0.log"), "$ octree-graph build "));
  EXPECT_EQ(s.scans[0].counts["frames"], 3);
  EXPECT_EQ(s.scans[0].counts["instances"], 2);
  EXPECT_GT(s.scans[0].peak_rss_bytes, 0u);
  const nlohmann::json summary = readJson(out / "summary.json");
  EXPECT_EQ(summary["totals"]["ok"], 3);
  EXPECT_EQ(summary["totals"]["failed"], 1);
  EXPECT_EQ(summary["scans"][2]["error"], broken.error);
  EXPECT_TRUE(contains(readFileBytes(out / "summary.csv"), "broken2,failed,failed,"));
  EXPECT_EQ(readJson(out / "logs/s1.json")["status"], "ok");
}

TEST_F(BatchRun, AnOmpNumThreadsInTheEnvironmentWinsOverThreadsPerJob) {
  const testing::ScopedEnv threads("OMP_NUM_THREADS", "5");
  const BatchSummary s = runBatch(manifest({"s0"}), options());
  EXPECT_EQ(s.ok, 1u);
  const std::string log = readFileBytes(t_ / "out" / "logs/s0.log");
  EXPECT_TRUE(contains(log, "OMP_NUM_THREADS=5")) << log;
}

TEST_F(BatchRun, ARerunSkipsCompleteScansAndRetriesTheRest) {
  runBatch(manifest(), options());
  built();
  fs::remove_all(t_ / "out/s1");             // outputs gone: rebuilt
  fs::create_directories(t_ / "out/s3.tmp-999999999-0");  // left by a killed build: removed
  const BatchSummary s = runBatch(manifest(), options());
  EXPECT_EQ(built(), (std::vector<std::string>{"s1"}));  // the failed scan is retried and fails again
  EXPECT_EQ(s.skipped, 2u);
  EXPECT_EQ(s.scans[0].this_run, "skipped");
  EXPECT_EQ(s.scans[1].this_run, "built");
  EXPECT_EQ(s.scans[2].this_run, "failed");
  BatchOptions o = options();
  o.build_options = {{"preset", "improved"}};  // another config: everything again
  runBatch(manifest(), o);
  EXPECT_EQ(built(), (std::vector<std::string>{"s0", "s1", "s3"}));
  o.force = true;
  runBatch(manifest({"s0"}), o);
  EXPECT_EQ(built(), (std::vector<std::string>{"s0"}));
}

TEST_F(BatchRun, ShardsSplitTheScansAndTheReportCoversThemAll) {
  BatchOptions o = options();
  o.shard = {1, 2};
  const BatchSummary s = runBatch(manifest(), o);
  EXPECT_EQ(built(), (std::vector<std::string>{"s1", "s3"}));
  EXPECT_TRUE(s.shardSucceeded());
  EXPECT_EQ(s.scans[0].status, "pending");
  EXPECT_EQ(s.scans[0].this_run, "other shard");
  o.shard = {0, 2};
  EXPECT_FALSE(runBatch(manifest(), o).shardSucceeded());  // broken2 is in shard 0
  built();
  o = options();
  o.report_only = true;
  const BatchSummary r = runBatch(manifest(), o);
  EXPECT_TRUE(built().empty());
  EXPECT_EQ(r.ok, 3u);
  EXPECT_EQ(r.failed, 1u);
  EXPECT_EQ(r.pending, 0u);
  EXPECT_EQ(readJson(t_ / "out/summary.json")["totals"]["ok"], 3);
}

TEST_F(BatchRun, EvaluationsRunAfterTheBuildAndTheirFiguresReachTheRecord) {
  BatchOptions o = options();
  o.eval = {"instance", "agnostic"};
  const BatchSummary s = runBatch(manifest({"s0"}), o);
  ASSERT_EQ(s.ok, 1u);
  EXPECT_EQ(s.scans[0].metrics["ap50"], 0.5);
  EXPECT_EQ(s.scans[0].metrics["agnostic_ap25"], 0.75);
  EXPECT_TRUE(fs::exists(t_ / "out/s0/eval/instance.json"));
  EXPECT_TRUE(contains(readFileBytes(t_ / "out/logs/s0.log"), "$ octree-graph eval instance --pred"));
  o.eval = {"nonsense"};
  EXPECT_TRUE(contains(inputErrorOf([&] { runBatch(manifest({"s0"}), o); }), "unknown evaluation"));
  o.eval.clear();
  o.jobs = 0;
  EXPECT_TRUE(contains(inputErrorOf([&] { runBatch(manifest({"s0"}), o); }), "--jobs 0"));
}

TEST_F(BatchRun, SceneOutputsAndTheirGroundTruthAreFoundFromTheRecords) {
  BatchManifest m = manifest({"s0", "s1"});
  m.scans[1].gt = t_ / "truth/s1";
  runBatch(m, options());
  fs::create_directories(t_ / "out/s0.tmp-1-0");
  writeFileBytes(t_ / "out/s0.tmp-1-0/report.json", "{}");  // a killed build's folder: not a scene
  ASSERT_TRUE(isSceneOutputsFolder(t_ / "out"));
  EXPECT_FALSE(isSceneOutputsFolder(t_ / "scans"));
  const auto scenes = sceneOutputs(t_ / "out");
  ASSERT_EQ(scenes.size(), 2u);
  EXPECT_EQ(scenes[0].name, "s0");
  EXPECT_EQ(scenes[0].gt, fs::absolute(t_ / "scans/s0").lexically_normal());
  EXPECT_EQ(scenes[1].gt, t_ / "truth/s1");
  const GroundTruthLocation own = sceneGroundTruth(scenes[0], {});
  EXPECT_EQ(own.path, scenes[0].gt);
  EXPECT_EQ(own.scene, "");  // a scan folder: read whole
  fs::create_directories(t_ / "gts");
  EXPECT_EQ(sceneGroundTruth(scenes[0], t_ / "gts").scene, "s0");  // a multi-scene folder
  makeScan(t_ / "gts/s0");
  EXPECT_EQ(sceneGroundTruth(scenes[0], t_ / "gts").path, t_ / "gts/s0");
  writeFileBytes(t_ / "list.txt", (t_ / "scans/s1").string() + "\n");
  EXPECT_TRUE(contains(inputErrorOf([&] { sceneGroundTruth(scenes[0], t_ / "list.txt"); }),
                       "lists no scan named 's0'"));
  EXPECT_EQ(sceneGroundTruth(scenes[1], t_ / "list.txt").path, fs::absolute(t_ / "scans/s1").lexically_normal());
}


TEST(BatchShard, TheStartLineCountsTheShardsScans) {
  BatchManifest m;
  m.scans.resize(5);
  BatchOptions o;
  o.shard = parseShard("1/2");
  o.jobs = 3;
  EXPECT_EQ(batchStartLine(m, o), "batch: 5 scans, shard 1/2 (2 scans), 3 job(s) at a time\n");
  o.report_only = true;
  o.shard = {};
  EXPECT_EQ(batchStartLine(m, o), "batch: 5 scans, shard 0/1 (5 scans), report only, 3 job(s) at a time\n");
}

}  // namespace
}  // namespace og
