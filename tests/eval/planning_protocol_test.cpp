#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "og/core/error.hpp"
#include "og/eval/planning_protocol.hpp"
#include "../planning/planning_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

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

/// The drone's ground truth of plantest::roomInputs(): the room 4 x 3 x 2.5 m at 0.1 m minus
/// the box, run-length encoded as `synth` writes it.
nlohmann::json roomFreeVolume() {
  const int nx = 40, ny = 30, nz = 25;
  std::vector<int> runs;
  int current = 0, length = 0;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const double cx = 0.1 * (x + 0.5), cy = 0.1 * (y + 0.5), cz = 0.1 * (z + 0.5);
        const int free = (cx > 1.5 && cx < 2.5 && cy > 1.0 && cy < 2.0 && cz < 0.8) ? 0 : 1;
        if (free != current) runs.push_back(length), current = free, length = 0;
        ++length;
      }
  runs.push_back(length);
  return {{"origin", {0.0, 0.0, 0.0}}, {"resolution", 0.1}, {"size", {nx, ny, nz}}, {"runs", runs}};
}

TEST(GroundTruthSpace, ReadsTheFreeVolume) {
  const nlohmann::json j = {{"origin", {1.0, -2.0, 0.5}}, {"resolution", 0.5}, {"size", {2, 2, 3}},
                            {"runs", {0, 3, 2, 7}}};
  const OccupancyGrid v = freeVolumeFromJson(j, "fv.json");
  EXPECT_FALSE(v.planar);
  EXPECT_EQ(v.size, Eigen::Vector3i(2, 2, 3));
  EXPECT_EQ(v.freeCount(), 10u);
  EXPECT_TRUE(v.free({0, 0, 0}));
  EXPECT_FALSE(v.free({1, 1, 0}));  // cells 3 and 4 are the blocked run
  EXPECT_FALSE(v.free({0, 0, 1}));
  EXPECT_TRUE(v.free(v.cellOf({1.9, -1.1, 1.9})));  // cell (1, 1, 2), the last

  auto bad = j;
  bad["runs"] = {0, 3, 2};
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { freeVolumeFromJson(bad, "fv.json"); }), "fv.json: free-volume runs cover 5 of 12 voxels"));
  bad["runs"] = {0, 3, 20};
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { freeVolumeFromJson(bad, "fv.json"); }), "adding up to 12 voxels"));
  bad["runs"] = {0, -3};
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { freeVolumeFromJson(bad, "fv.json"); }), "adding up to 12 voxels"));
  bad = j;
  bad["size"] = {2, 2};
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { freeVolumeFromJson(bad, "fv.json"); }), "'size' must be [nx, ny, nz]"));
  bad = j;
  bad.erase("origin");
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { freeVolumeFromJson(bad, "fv.json"); }), "has no 'origin'"));

  // Read beside the floor grid when the scan has one; a malformed one names its file.
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "gt");
  testing::writeFileBytes(dir / "gt" / "free_space.json", roomFreeSpace().dump());
  EXPECT_FALSE(loadGroundTruthSpace(dir.path()).hasVolume());
  testing::writeFileBytes(dir / "gt" / "free_volume.json", "{\"origin\": [0, 0, 0], ");
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { loadGroundTruthSpace(dir.path()); }), "free_volume.json"));
  testing::writeFileBytes(dir / "gt" / "free_volume.json", roomFreeVolume().dump());
  const GroundTruthSpace gt = loadGroundTruthSpace(dir.path());
  ASSERT_TRUE(gt.hasVolume());
  EXPECT_EQ(gt.volume.cellCount(), 40u * 30u * 25u);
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
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { groundTruthSpaceFromJson(bad, "fs.json"); }), "fs.json: free-space grid has no 'cells'"));
  bad = j;
  bad["cells"] = {1, 1};
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { groundTruthSpaceFromJson(bad, "fs.json"); }), "width x height = 6 values (has 2)"));
  bad = j;
  bad["cells"][2] = 2;
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { groundTruthSpaceFromJson(bad, "fs.json"); }), "cell 2 must be 0 or 1"));
  bad = j;
  bad["resolution"] = -1;
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { groundTruthSpaceFromJson(bad, "fs.json"); }), "resolution"));

  testing::TempDir dir;
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { loadGroundTruthSpace(dir.path()); }), "gt/free_space.json"));
  std::filesystem::create_directories(dir / "gt");
  testing::writeFileBytes(dir / "gt" / "free_space.json", "{\"origin\": [0, 0], ");
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { loadGroundTruthSpace(dir.path()); }), "free_space.json"));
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
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { samplePlanningPairs(gt, cfg); }), "clearance of 5 m"));
  cfg.sample_clearance = -1;
  cfg.min_pair_distance = 50;
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { samplePlanningPairs(gt, cfg); }), "min_pair_distance = 50 m"));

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
  ASSERT_EQ(ev.scores.size(), 6u);  // A*, JPS, multi-resolution A* on each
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
  // JPS and the multi-resolution search expand fewer nodes than A* on each grid.
  EXPECT_EQ(ev.scores[2].algorithm, "multires");
  EXPECT_LT(ev.scores[1].mean_expanded, ev.scores[0].mean_expanded);
  EXPECT_LT(ev.scores[2].mean_expanded, ev.scores[0].mean_expanded);
  EXPECT_LT(ev.scores[4].mean_expanded, ev.scores[3].mean_expanded);
  EXPECT_LT(ev.scores[5].mean_expanded, ev.scores[3].mean_expanded);
  // Without a point cloud only the graph is scored.
  cfg.pairs = 3;
  EXPECT_EQ(evaluatePlanning(graph, gt, {}, cfg).scores.size(), 3u);

  const nlohmann::json j = ev.toJson();
  EXPECT_EQ(j["kind"], "planning");
  EXPECT_EQ(j["scores"].size(), 6u);
  EXPECT_EQ(j["thresholds"][2], 0.25);
  EXPECT_TRUE(contains(ev.text(), "SR@0.25"));

  cfg.planner.agent = "drone";
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { evaluatePlanning(graph, gt, cloud, cfg); }), "no ground-truth free volume"));
  cfg.planner.agent = "ground";
  cfg.pairs = 0;
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { evaluatePlanning(graph, gt, cloud, cfg); }), "pairs"));
}

// The drone protocol: pairs in the free volume with 3D clearance, 3D paths checked voxel by
// voxel, the end within s of the goal in 3D.
TEST(PlanningProtocol, DroneInTheRoomsFreeVolume) {
  const auto inputs = plantest::roomInputs();
  const OctreeGraph graph = buildOctreeGraph(inputs);
  GroundTruthSpace gt = groundTruthSpaceFromJson(roomFreeSpace(), "room");
  gt.volume = freeVolumeFromJson(roomFreeVolume(), "room volume");
  PlanningProtocolConfig cfg;
  cfg.pairs = 20;
  cfg.planner.agent = "drone";
  cfg.planner.resolution = 0.1;
  const auto pairs = samplePlanningPairs(gt, cfg);
  ASSERT_EQ(pairs.size(), 20u);
  bool any_high = false;
  for (const auto& p : pairs) {
    EXPECT_GE((p.start - p.goal).norm(), 1.0);
    for (const auto& q : {p.start, p.goal}) {
      EXPECT_TRUE(gt.volume.free(gt.volume.cellOf(q)));
      // 0.25 m from the floor, the ceiling and the walls (voxel centres).
      EXPECT_GE(std::min({q.x(), q.y(), q.z(), 4.0 - q.x(), 3.0 - q.y(), 2.5 - q.z()}), 0.25 - 0.05 - 1e-9);
      any_high = any_high || q.z() > 1.0;
    }
  }
  EXPECT_TRUE(any_high);  // pairs fill the volume, not one layer
  // A straight flight over the box is free, through it is not.
  EXPECT_TRUE(collisionFreeInGroundTruthVolume(gt, {{1.0, 1.5, 1.2}, {3.0, 1.5, 1.2}}));
  EXPECT_FALSE(collisionFreeInGroundTruthVolume(gt, {{1.0, 1.5, 0.4}, {3.0, 1.5, 0.4}}));
  EXPECT_FALSE(collisionFreeInGroundTruthVolume(gt, {{1.0, 1.5, 1.2}, {1.0, 1.5, 3.0}}));  // through the ceiling

  const PlanningEvaluation ev = evaluatePlanning(graph, gt, {}, cfg);
  ASSERT_EQ(ev.scores.size(), 3u);
  for (const PlanningScore& s : ev.scores) {
    SCOPED_TRACE(s.algorithm);
    EXPECT_EQ(s.planned, 20u);
    EXPECT_EQ(s.collision_free, 20u);
    for (double r : s.success_rate) EXPECT_DOUBLE_EQ(r, 1.0);
  }
  EXPECT_TRUE(contains(ev.text(), "ground-truth free volume, drone agent"));
  // Without a volume the drone has no ground truth.
  gt.volume = OccupancyGrid{};
  EXPECT_TRUE(contains(testing::inputErrorOf([&] { samplePlanningPairs(gt, cfg); }), "gt/free_volume.json"));
}

}  // namespace
}  // namespace og
