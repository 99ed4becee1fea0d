#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <nlohmann/json.hpp>

#include "../query/fake_llm_server.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/eval/planning_protocol.hpp"
#include "testing.hpp"

namespace og {
namespace {

namespace fs = std::filesystem;
using testing::runCli;

using testing::contains;

/// One small synthetic scan (2 frames, no perception, the whole scene cloud) and the Octree-Graph of its ground-truth
/// instances (shared by the test processes of this file), plus a scratch folder.
struct SynthScene {
  testing::TempDir dir;
  fs::path scan, ogx;
  OctreeGraph graph;
  std::vector<PlanningPair> pairs;
  bool ok = false;
  std::string error;

  SynthScene() {
    try {
      // The whole scene cloud (observed_only off), so the map holds every object.
      const fs::path shared = testing::sharedFixture(
          "plan-synth-small-s3", "synth small seed 3, 2 frames, whole cloud; gt graph", [](const fs::path& folder) {
        testing::writeFileBytes(folder / "synth.json", R"({"observed_only": false, "write_mesh": false})");
        const auto r = runCli({"synth", "--preset", "small", "--seed", "3", "--frames", "2", "--no-perception",
                               "--quiet", "--config", (folder / "synth.json").string(), "--out",
                               (folder / "scan").string()});
        if (r.exit_code != 0) throw std::runtime_error("synth failed: " + r.err);
        groundTruthGraph(folder / "scan").save(folder / "scene.ogx");
      });
      scan = shared / "scan";
      ogx = shared / "scene.ogx";
      graph = OctreeGraph::load(ogx);
      PlanningProtocolConfig cfg;
      cfg.pairs = 6;
      cfg.seed = 9;
      pairs = samplePlanningPairs(loadGroundTruthSpace(scan), cfg);
      ok = true;
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
};

const SynthScene& scene() {
  static SynthScene s;
  return s;
}

std::string xyz(const Eigen::Vector3d& p) { return fmt::format("{},{},{}", p.x(), p.y(), p.z()); }

#define REQUIRE_SCENE() ASSERT_TRUE(scene().ok) << scene().error

TEST(PlanCli, HelpAndBadInput) {
  const auto help = runCli({"plan", "--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_TRUE(contains(help.out, "--to-node")) << help.out;
  EXPECT_TRUE(contains(help.out, "Exit status")) << help.out;
  EXPECT_TRUE(contains(runCli({"eval", "--help"}).out, "planning"));

  REQUIRE_SCENE();
  const std::string ogx = scene().ogx.string();
  auto r = runCli({"plan", (scene().dir / "missing.ogx").string(), "--from", "0,0,0", "--to", "1,1,0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "missing.ogx")) << r.err;
  r = runCli({"plan", ogx, "--from", "1,2", "--to", "1,1,0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "--from must be X,Y,Z in metres (got '1,2')")) << r.err;
  r = runCli({"plan", ogx, "--from", "1,2,x", "--to", "1,1,0"});
  EXPECT_EQ(r.exit_code, 2);
  r = runCli({"plan", ogx, "--from", "1,2,0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "needs a goal")) << r.err;
  r = runCli({"plan", ogx, "--from", "1,2,0", "--to", "1,1,0", "--to-node", "3"});
  EXPECT_EQ(r.exit_code, 2);
  r = runCli({"plan", ogx, "--from", "1,2,0", "--to-node", "9999"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "no node with id 9999")) << r.err;
  r = runCli({"plan", ogx, "--from", "1,2,0", "--to", "1,1,0", "--agent", "boat"});
  EXPECT_EQ(r.exit_code, 2);
  r = runCli({"plan", ogx, "--from", "1,2,0", "--to", "1,1,0", "--resolution", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "resolution")) << r.err;
  testing::writeFileBytes(scene().dir / "bad.json", R"({"radius": 0.3})");
  r = runCli({"plan", ogx, "--from", "1,2,0", "--to", "1,1,0", "--config", (scene().dir / "bad.json").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "unknown key 'radius'")) << r.err;
}

TEST(PlanCli, JsonPathAndPlyPolyline) {
  REQUIRE_SCENE();
  const PlanningPair& pair = scene().pairs[0];
  for (const char* algo : {"astar", "jps", "multires"}) {
    const fs::path ply = scene().dir / (std::string(algo) + ".ply");
    const auto r = runCli({"plan", scene().ogx.string(), "--from", xyz(pair.start), "--to", xyz(pair.goal), "--algo",
                           algo, "--json", "--ply", ply.string()});
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["found"].get<bool>());
    EXPECT_EQ(j["reason"], "");
    EXPECT_EQ(j["goal_node"], nullptr);
    EXPECT_EQ(j["algorithm"], algo);
    EXPECT_EQ(j["agent"], "ground");
    EXPECT_GT(j["nodes_expanded"].get<int>(), 0);
    const auto& w = j["path"];
    ASSERT_GE(w.size(), 2u);
    EXPECT_LT(std::hypot(w[0][0].get<double>() - pair.start.x(), w[0][1].get<double>() - pair.start.y()), 0.5);
    const auto& last = w[w.size() - 1];
    EXPECT_LT(std::hypot(last[0].get<double>() - pair.goal.x(), last[1].get<double>() - pair.goal.y()), 0.5);
    EXPECT_GE(j["length_m"].get<double>() + 1e-9, (pair.goal - pair.start).head<2>().norm() - 1.0);
    EXPECT_TRUE(contains(j["message"].get<std::string>(), std::to_string(w.size()) + " waypoints"));
    const std::string text = testing::readFileBytes(ply);
    EXPECT_TRUE(contains(text, "element vertex " + std::to_string(w.size()))) << text;
    EXPECT_TRUE(contains(text, "element edge " + std::to_string(w.size() - 1))) << text;
  }
  const auto text = runCli({"plan", scene().ogx.string(), "--from", xyz(pair.start), "--to", xyz(pair.goal)});
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_TRUE(contains(text.out, "path: ")) << text.out;
  EXPECT_TRUE(contains(text.out, "A* expanded")) << text.out;
}

TEST(PlanCli, ToANodeAndFailures) {
  REQUIRE_SCENE();
  const OctreeGraph& g = scene().graph;
  std::optional<std::uint32_t> id;
  std::string label;
  for (const auto& n : g.nodes)
    if (n.label == "couch" || n.label == "table" || n.label == "bed") {
      id = n.id;
      label = n.label;
      break;
    }
  ASSERT_TRUE(id) << "no couch/table/bed in the scene";
  const PlanningPair& pair = scene().pairs[1];
  const auto r = runCli({"plan", scene().ogx.string(), "--from", xyz(pair.start), "--to-node", std::to_string(*id), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["goal_node"], *id);
  EXPECT_EQ(j["goal_label"], label);
  const auto& bbox = g.nodes[*g.findNode(*id)].bbox;
  const auto& w = j["path"][j["path"].size() - 1];
  const double dx = std::max({double(bbox.min().x()) - w[0].get<double>(), 0.0, w[0].get<double>() - bbox.max().x()});
  const double dy = std::max({double(bbox.min().y()) - w[1].get<double>(), 0.0, w[1].get<double>() - bbox.max().y()});
  EXPECT_LT(std::hypot(dx, dy), 0.25 + 0.1);  // next to the object, outside its inflation

  // Start far outside the map: no path, exit 3 with the reason, no PLY written.
  const fs::path ply = scene().dir / "none.ply";
  const auto out = runCli({"plan", scene().ogx.string(), "--from", "100,100,0", "--to", xyz(pair.goal), "--ply", ply.string()});
  EXPECT_EQ(out.exit_code, 3) << out.err;
  EXPECT_TRUE(contains(out.out, "no path: the start (100.000, 100.000, 0.000)")) << out.out;
  EXPECT_FALSE(fs::exists(ply));

  const auto drone = runCli({"plan", scene().ogx.string(), "--from", xyz(pair.start + Eigen::Vector3d(0, 0, 1.2)),
                             "--to", xyz(pair.goal + Eigen::Vector3d(0, 0, 1.2)), "--agent", "drone", "--resolution",
                             "0.1", "--algo", "jps", "--json"});
  ASSERT_EQ(drone.exit_code, 0) << drone.out << drone.err;
  EXPECT_EQ(nlohmann::json::parse(drone.out)["grid"]["size"][2].get<int>() > 1, true);
}

TEST(EvalPlanningCli, SuccessRatesOnASyntheticScan) {
  REQUIRE_SCENE();
  const fs::path json = scene().dir / "planning.json";
  const auto r = runCli({"eval", "planning", scene().ogx.string(), "--gt", scene().scan.string(), "--pairs", "30",
                         "--seed", "4", "--json", json.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "SR@0.25")) << r.out;
  EXPECT_TRUE(contains(r.out, "point cloud / octree-graph")) << r.out;
  EXPECT_TRUE(contains(r.out, "multi-resolution A*: time x")) << r.out;
  const auto j = nlohmann::json::parse(testing::readFileBytes(json));
  EXPECT_EQ(j["pairs"], 30);
  ASSERT_EQ(j["scores"].size(), 6u);
  for (const auto& s : j["scores"]) {
    SCOPED_TRACE(s.dump());
    // Measured: 100 / 100 / 100 % on both maps with both searches (30 pairs, seed 4).
    for (int t = 0; t < 3; ++t) EXPECT_GE(s["success_rate"][t].get<double>(), 0.93);
  }
  const auto& reps = j["representations"];
  EXPECT_EQ(reps[0]["name"], "octree-graph");
  EXPECT_LT(reps[0]["storage_bytes"].get<double>() * 20, reps[1]["storage_bytes"].get<double>());
  EXPECT_GT(j["ratios"]["storage"].get<double>(), 20.0);
  EXPECT_GT(j["ratios"]["multires_time"].get<double>(), 0.0);
  EXPECT_GT(j["ogx_bytes"].get<double>(), 0.0);

  const auto only = runCli({"eval", "planning", scene().ogx.string(), "--gt", scene().scan.string(), "--pairs", "3",
                            "--no-cloud"});
  EXPECT_EQ(only.exit_code, 0) << only.err;
  EXPECT_TRUE(contains(only.out, "the point-cloud baseline was not run")) << only.out;

  const auto bad = runCli({"eval", "planning", scene().ogx.string(), "--gt", (scene().dir / "nowhere").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(contains(bad.err, "free_space.json")) << bad.err;
  const auto zero = runCli({"eval", "planning", scene().ogx.string(), "--gt", scene().scan.string(), "--pairs", "0"});
  EXPECT_EQ(zero.exit_code, 2);
  EXPECT_TRUE(contains(zero.err, "pairs")) << zero.err;
}

// --config fills the config as it is parsed; the options beside it override the file wherever
// they stand, and --help shows the struct's defaults.
TEST(EvalPlanningCli, OptionsOverrideTheConfigFileInAnyOrder) {
  REQUIRE_SCENE();
  const fs::path config = scene().dir / "protocol.json";
  testing::writeFileBytes(config, R"({"pairs": 7, "seed": 5, "planner": {"agent_radius": 0.2, "resolution": 0.1}})");
  const fs::path json = scene().dir / "override.json";
  const auto r = runCli({"eval", "planning", scene().ogx.string(), "--gt", scene().scan.string(), "--pairs", "4",
                         "--config", config.string(), "--radius", "0.3", "--no-cloud", "--json", json.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(testing::readFileBytes(json))["config"];
  EXPECT_EQ(j["pairs"], 4);                   // the option, given before --config
  EXPECT_EQ(j["planner"]["agent_radius"], 0.3);  // the option, given after it
  EXPECT_EQ(j["seed"], 5);                    // the file
  EXPECT_EQ(j["planner"]["resolution"], 0.1);    // the file
  testing::writeFileBytes(config, R"({"pairs": 7, "colour": "red"})");
  const auto bad = runCli({"eval", "planning", scene().ogx.string(), "--gt", scene().scan.string(), "--config",
                           config.string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_TRUE(contains(bad.err, "protocol.json")) << bad.err;
  EXPECT_TRUE(contains(bad.err, "unknown key 'colour'")) << bad.err;
  const auto help = runCli({"eval", "planning", "--help"});
  EXPECT_TRUE(contains(help.out, "--pairs INT=100")) << help.out;
  EXPECT_TRUE(contains(help.out, "--radius FLOAT=0.25")) << help.out;
}

// --to-query answers with the same policy as `query`: the parser, then the LLM planner.
TEST(PlanCli, ToAQueryWithTheLlmFallback) {
  REQUIRE_SCENE();
  const std::string ogx = scene().ogx.string();
  const auto parsed = runCli({"plan", ogx, "--from", "1.0,1.0,0", "--to-query", "the door"});
  ASSERT_EQ(parsed.exit_code, 0) << parsed.err;
  EXPECT_TRUE(contains(parsed.out, "goal: next to node 7 (door)")) << parsed.out;

  const char* odd = "the door with the handle";
  const auto alone = runCli({"plan", ogx, "--from", "1.0,1.0,0", "--to-query", odd});
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_TRUE(contains(alone.err, "not understood: 'handle' is a part or a look of 'door'")) << alone.err;
  EXPECT_TRUE(contains(alone.err, "(no LLM configured)")) << alone.err;
  EXPECT_FALSE(contains(alone.err, "not understood: not understood")) << alone.err;

  llm_test::FakeLlmServer server(llm_test::always(R"({"target": "door"})"));
  const fs::path config = scene().dir / "llm.json";
  testing::writeFileBytes(config, nlohmann::json{{"endpoint", server.endpoint()}, {"model", "test-model"}}.dump());
  const auto planned = runCli({"plan", ogx, "--from", "1.0,1.0,0", "--to-query", odd, "--llm-config", config.string()});
  ASSERT_EQ(planned.exit_code, 0) << planned.err;
  EXPECT_TRUE(contains(planned.out, "--to-query: planned by the LLM planner")) << planned.out;
  EXPECT_TRUE(contains(planned.out, "goal: next to node 7 (door)")) << planned.out;
  EXPECT_EQ(server.requests().size(), 1u);
}

// The drone protocol: pairs in synth's free volume, 3D paths on the graph's volumetric grid.
TEST(EvalPlanningCli, DroneInTheFreeVolume) {
  REQUIRE_SCENE();
  ASSERT_TRUE(fs::exists(scene().scan / "gt" / "free_volume.json"));
  const fs::path json = scene().dir / "drone.json";
  const auto r = runCli({"eval", "planning", scene().ogx.string(), "--gt", scene().scan.string(), "--agent", "drone",
                         "--pairs", "12", "--no-cloud", "--json", json.string()});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "ground-truth free volume, drone agent")) << r.out;
  const auto j = nlohmann::json::parse(testing::readFileBytes(json));
  EXPECT_EQ(j["config"]["planner"]["agent"], "drone");
  ASSERT_EQ(j["scores"].size(), 3u);
  for (const auto& s : j["scores"]) {
    SCOPED_TRACE(s.dump());
    for (int t = 0; t < 3; ++t) EXPECT_GE(s["success_rate"][t].get<double>(), 0.9);
  }
  // A scan without a free volume (made before it existed) says what is missing.
  const fs::path old_scan = scene().dir / "old_scan";
  fs::create_directories(old_scan / "gt");
  fs::copy_file(scene().scan / "gt" / "free_space.json", old_scan / "gt" / "free_space.json",
                fs::copy_options::overwrite_existing);
  const auto old = runCli({"eval", "planning", scene().ogx.string(), "--gt", old_scan.string(), "--agent", "drone",
                           "--no-cloud"});
  EXPECT_EQ(old.exit_code, 2);
  EXPECT_TRUE(contains(old.err, "gt/free_volume.json")) << old.err;
  const auto bad = runCli({"eval", "planning", scene().ogx.string(), "--gt", scene().scan.string(), "--agent", "bird"});
  EXPECT_EQ(bad.exit_code, 2);
}

}  // namespace
}  // namespace og
