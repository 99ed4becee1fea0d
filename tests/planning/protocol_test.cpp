#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "og/core/error.hpp"
#include "og/planning/protocol.hpp"
#include "planning_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

using testing::contains;

/// Ground truth of plantest::roomInputs(): the room interior at 5 cm minus the box footprint.
nlohmann::json roomFreeSpace() {
  const int w = 80, h = 60;
  std::vector<int> cells(static_cast<std::size_t>(w * h), 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double cx = 0.05 * (x + 0.5), cy = 0.05 * (y + 0.5);
      if (cx > 1.5 && cx < 2.5 && cy > 1.0 && cy < 2.0) cells[static_cast<std::size_t>(y * w + x)] = 0;
    }
  return {{"origin", {0.0, 0.0}}, {"resolution", 0.05}, {"width", w}, {"height", h}, {"floor_z", 0.0}, {"cells", cells}};
}

TEST(GroundTruthSpace, ReadsTheFreeSpaceGrid) {
  const nlohmann::json j = {{"origin", {1.0, -2.0}}, {"resolution", 0.5}, {"width", 3}, {"height", 2},
                            {"floor_z", 0.25},      {"cells", {1, 1, 0, 1, 1, 1}}};
  const GroundTruthSpace gt = groundTruthSpaceFromJson(j, "fs.json");
  EXPECT_TRUE(gt.floor.planar);
  EXPECT_EQ(gt.floor.size, Eigen::Vector3i(3, 2, 1));
  EXPECT_DOUBLE_EQ(gt.floor.plane_z, 0.25);
  EXPECT_TRUE(gt.floor.free({0, 0, 0}));
  EXPECT_FALSE(gt.floor.free({2, 0, 0}));
  EXPECT_TRUE(gt.floor.free(gt.floor.cellOf({2.4, -1.2, 0})));

  auto bad = j;
  bad.erase("cells");
  EXPECT_TRUE(contains(errorOf([&] { groundTruthSpaceFromJson(bad, "fs.json"); }), "fs.json: free-space grid has no 'cells'"));
  bad = j;
  bad["cells"] = {1, 1};
  EXPECT_TRUE(contains(errorOf([&] { groundTruthSpaceFromJson(bad, "fs.json"); }), "width x height = 6 values (has 2)"));
  bad = j;
  bad["cells"][2] = 2;
  EXPECT_TRUE(contains(errorOf([&] { groundTruthSpaceFromJson(bad, "fs.json"); }), "cell 2 must be 0 or 1"));
  bad = j;
  bad["resolution"] = -1;
  EXPECT_TRUE(contains(errorOf([&] { groundTruthSpaceFromJson(bad, "fs.json"); }), "resolution"));

  testing::TempDir dir;
  EXPECT_TRUE(contains(errorOf([&] { loadGroundTruthSpace(dir.path()); }), "gt/free_space.json"));
  std::filesystem::create_directories(dir / "gt");
  testing::writeFileBytes(dir / "gt" / "free_space.json", "{\"origin\": [0, 0], ");
  EXPECT_TRUE(contains(errorOf([&] { loadGroundTruthSpace(dir.path()); }), "free_space.json"));
  testing::writeFileBytes(dir / "gt" / "free_space.json", j.dump());
  EXPECT_EQ(loadGroundTruthSpace(dir.path()).floor.cellCount(), 6u);
}

TEST(PlanningProtocol, PairsAreSeededAndInClearFreeSpace) {
  const GroundTruthSpace gt = groundTruthSpaceFromJson(roomFreeSpace(), "room");
  PlanningProtocolConfig cfg;
  cfg.pairs = 40;
  const auto a = samplePlanningPairs(gt, cfg), b = samplePlanningPairs(gt, cfg);
  ASSERT_EQ(a.size(), 40u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].start, b[i].start);
    EXPECT_GE((a[i].start - a[i].goal).head<2>().norm(), 1.0);
    for (const auto& p : {a[i].start, a[i].goal}) {
      EXPECT_TRUE(gt.floor.free(gt.floor.cellOf(p)));
      // 0.25 m from the box and from the room's edge (cell centres).
      const double dx = std::max({1.5 - p.x(), 0.0, p.x() - 2.5}), dy = std::max({1.0 - p.y(), 0.0, p.y() - 2.0});
      EXPECT_GE(std::hypot(dx, dy), 0.25 - 0.036);
      EXPECT_GE(std::min({p.x(), p.y(), 4.0 - p.x(), 3.0 - p.y()}), 0.25 - 0.025 - 1e-9);
    }
  }
  cfg.seed = 2;
  EXPECT_NE(samplePlanningPairs(gt, cfg)[0].start, a[0].start);
  cfg.sample_clearance = 5.0;
  EXPECT_TRUE(contains(errorOf([&] { samplePlanningPairs(gt, cfg); }), "clearance of 5 m"));
  cfg.sample_clearance = -1;
  cfg.min_pair_distance = 50;
  EXPECT_TRUE(contains(errorOf([&] { samplePlanningPairs(gt, cfg); }), "min_pair_distance = 50 m"));

  EXPECT_FALSE(collisionFreeOnGroundTruth(gt, {{1.0, 1.5, 0}, {3.0, 1.5, 0}}));
  EXPECT_TRUE(collisionFreeOnGroundTruth(gt, {{1.0, 1.5, 0}, {1.2, 0.5, 0}, {2.8, 0.5, 0}, {3.0, 1.5, 0}}));
  EXPECT_FALSE(collisionFreeOnGroundTruth(gt, {{1.0, 1.5, 0}, {5.0, 1.5, 0}}));
  EXPECT_FALSE(collisionFreeOnGroundTruth(gt, {}));
}

TEST(PlanningProtocol, RoomSceneOnGraphAndPointCloud) {
  const auto inputs = plantest::roomInputs();
  std::vector<Eigen::Vector3f> cloud;
  for (const auto& in : inputs) cloud.insert(cloud.end(), in.points.begin(), in.points.end());
  const OctreeGraph graph = buildOctreeGraph(inputs);
  const GroundTruthSpace gt = groundTruthSpaceFromJson(roomFreeSpace(), "room");
  PlanningProtocolConfig cfg;
  cfg.pairs = 25;
  const PlanningEvaluation ev = evaluatePlanning(graph, gt, cloud, cfg);
  EXPECT_EQ(ev.pairs, 25u);
  ASSERT_EQ(ev.representations.size(), 2u);
  ASSERT_EQ(ev.scores.size(), 4u);
  EXPECT_EQ(ev.representations[0].name, "octree-graph");
  EXPECT_EQ(ev.representations[1].name, "point-cloud");
  EXPECT_EQ(ev.representations[1].storage_bytes, cloud.size() * 15);
  EXPECT_LT(ev.representations[0].storage_bytes, ev.representations[1].storage_bytes);
  EXPECT_GT(ev.representations[1].grid_cells, 5 * ev.representations[0].grid_cells);
  for (const PlanningScore& s : ev.scores) {
    SCOPED_TRACE(s.representation + " " + s.algorithm);
    EXPECT_EQ(s.plans, 25u);
    EXPECT_EQ(s.planned, 25u);
    EXPECT_EQ(s.collision_free, 25u);
    ASSERT_EQ(s.success_rate.size(), 3u);
    for (double r : s.success_rate) EXPECT_GE(r, 0.96);
    EXPECT_GT(s.mean_expanded, 0);
    EXPECT_GT(s.mean_length, 1.0);
  }
  // JPS expands fewer nodes than A* on each grid.
  EXPECT_LT(ev.scores[1].mean_expanded, ev.scores[0].mean_expanded);
  EXPECT_LT(ev.scores[3].mean_expanded, ev.scores[2].mean_expanded);
  // Without a point cloud only the graph is scored.
  cfg.pairs = 3;
  EXPECT_EQ(evaluatePlanning(graph, gt, {}, cfg).scores.size(), 2u);

  const nlohmann::json j = ev.toJson();
  EXPECT_EQ(j["kind"], "planning");
  EXPECT_EQ(j["scores"].size(), 4u);
  EXPECT_EQ(j["thresholds"][2], 0.25);
  EXPECT_TRUE(contains(ev.text(), "SR@0.25"));

  cfg.planner.agent = "drone";
  EXPECT_TRUE(contains(errorOf([&] { evaluatePlanning(graph, gt, cloud, cfg); }), "ground agent"));
  cfg.planner.agent = "ground";
  cfg.pairs = 0;
  EXPECT_TRUE(contains(errorOf([&] { evaluatePlanning(graph, gt, cloud, cfg); }), "pairs"));
}

}  // namespace
}  // namespace og
