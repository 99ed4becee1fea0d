#include <gtest/gtest.h>

#include <cmath>

#include "og/core/error.hpp"
#include "og/graph/scene_occupancy.hpp"
#include "og/graph/volume_layer.hpp"
#include "og/planning/map_grids.hpp"
#include "og/planning/planner.hpp"
#include "planning_fixtures.hpp"

namespace og {
namespace {

using plantest::boxNode;
using plantest::roomInputs;

bool blockedAt(const OccupancyGrid& g, double x, double y, double z = 0) {
  return !g.free(g.cellOf({x, y, z}));
}

std::vector<Eigen::Vector3f> allPoints(const std::vector<NodeInput>& inputs) {
  std::vector<Eigen::Vector3f> pts;
  for (const auto& in : inputs) pts.insert(pts.end(), in.points.begin(), in.points.end());
  return pts;
}

// Plans at the 0.1 m cells of the hand-drawn layers, with a point agent and no margin.
PlannerConfig layerCellConfig() {
  PlannerConfig c;
  c.resolution = 0.1;
  c.agent_radius = 0;
  c.margin = 0;
  return c;
}

PlannerConfig groundConfig() {
  PlannerConfig c;
  c.agent_radius = 0.2;
  return c;
}

TEST(GraphGrid, GroundObstaclesBandSupportAndInflation) {
  auto inputs = roomInputs();
  inputs.push_back(boxNode("ceiling light", {3.0f, 2.0f, 2.2f}, {3.4f, 2.4f, 2.3f}));
  inputs.push_back(boxNode("book", {0.8f, 2.0f, 0}, {1.0f, 2.2f, 0.03f}));
  const OctreeGraph graph = buildOctreeGraph(inputs);
  const MapGrid m = graphGrid(graph, groundConfig());
  EXPECT_TRUE(m.grid.planar);
  EXPECT_NEAR(m.floor_z, 0.0, 1e-3);
  EXPECT_DOUBLE_EQ(m.grid.plane_z, m.floor_z);
  EXPECT_DOUBLE_EQ(m.grid.resolution, 0.05);
  // The grid spans the bounds (walls: −0.1 .. 4.1, −0.1 .. 3.1) plus the 0.1 m margin.
  EXPECT_NEAR(m.grid.origin.x(), -0.2, 1e-6);
  EXPECT_NEAR(m.grid.size.x(), 88, 1);
  EXPECT_NEAR(m.grid.size.y(), 68, 1);

  EXPECT_TRUE(blockedAt(m.obstacles, 2.0, 1.5));    // the box
  EXPECT_TRUE(blockedAt(m.obstacles, -0.05, 1.5));  // a wall
  EXPECT_FALSE(blockedAt(m.obstacles, 1.0, 0.5));
  EXPECT_FALSE(blockedAt(m.obstacles, 3.2, 2.2));   // the light is above the band
  EXPECT_FALSE(blockedAt(m.obstacles, 0.9, 2.1));   // the book is below it
  EXPECT_FALSE(blockedAt(m.grid, 0.9, 2.1));
  // Inflation by 0.2 m around the box (x from 1.5) and the wall (x up to 0).
  EXPECT_TRUE(blockedAt(m.grid, 1.42, 1.5));
  EXPECT_FALSE(blockedAt(m.grid, 1.22, 1.5));
  EXPECT_TRUE(blockedAt(m.grid, 0.12, 1.5));
  EXPECT_FALSE(blockedAt(m.grid, 0.32, 1.5));
  // Outside the floor: no support (the margin beyond the wall is not an obstacle itself).
  EXPECT_FALSE(blockedAt(m.obstacles, -0.17, 1.5));
  EXPECT_TRUE(blockedAt(m.grid, -0.17, 1.5));
}

TEST(GraphGrid, WithoutAFloorNodeTheBoundsFootprintIsSupport) {
  auto inputs = roomInputs();
  inputs.erase(inputs.begin());  // no floor
  PlannerConfig cfg = groundConfig();
  cfg.agent_radius = 0;
  const MapGrid m = graphGrid(buildOctreeGraph(inputs), cfg);
  EXPECT_NEAR(m.floor_z, 0.0, 1e-6);  // bottom of the bounds
  EXPECT_FALSE(blockedAt(m.grid, 1.0, 0.5));
  EXPECT_TRUE(blockedAt(m.grid, -0.17, 1.5));  // margin, outside the bounds
  cfg.floor_support = false;
  EXPECT_FALSE(blockedAt(graphGrid(buildOctreeGraph(inputs), cfg).grid, -0.17, 1.5));
}

TEST(GraphGrid, MatchesSceneOccupancyCellByCell) {
  auto inputs = roomInputs();
  inputs.push_back(boxNode("chair", {0.61f, 2.13f, 0}, {1.07f, 2.58f, 0.93f}));
  const OctreeGraph graph = buildOctreeGraph(inputs);
  PlannerConfig cfg;
  cfg.agent = "drone";
  cfg.resolution = 0.1;
  const MapGrid m = graphGrid(graph, cfg);
  ASSERT_FALSE(m.obstacles.planar);
  const SceneOccupancy occ(graph);
  plantest::TestRng rng{3};
  int blocked = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3i c(rng.below(m.obstacles.size.x()), rng.below(m.obstacles.size.y()),
                            rng.below(m.obstacles.size.z()));
    const Eigen::Vector3d lo = m.obstacles.origin + 0.1 * c.cast<double>();
    const Eigen::Vector3f shrink = Eigen::Vector3f::Constant(2e-6f);
    const Box3f cell(lo.cast<float>() + shrink, (lo + Eigen::Vector3d::Constant(0.1)).cast<float>() - shrink);
    const bool want = occ.overlaps(cell);
    blocked += want;
    ASSERT_EQ(m.obstacles.blocked[m.obstacles.index(c)] != 0, want) << c.transpose();
  }
  EXPECT_GT(blocked, 50);
}

TEST(GraphGrid, PlansAroundTheBoxAndToANode) {
  const OctreeGraph graph = buildOctreeGraph(roomInputs());
  for (const char* algo : {"astar", "jps"}) {
    PlannerConfig cfg = groundConfig();
    cfg.algorithm = algo;
    GridPlanner planner = GridPlanner::fromGraph(graph, cfg);
    const PlanResult r = planner.plan({0.6, 1.5, 0.7}, {3.4, 1.5, 0.0});
    ASSERT_TRUE(r.success) << r.reason;
    EXPECT_TRUE(pathFree(planner.grid(), r.waypoints));
    EXPECT_GT(r.length, 3.0);  // the straight line crosses the box
    EXPECT_LT(r.length, 4.2);
    for (std::size_t i = 1; i < r.waypoints.size(); ++i)  // sample the segments against the box
      for (double t = 0; t <= 1.0; t += 0.01) {
        const Eigen::Vector3d p = r.waypoints[i - 1] + t * (r.waypoints[i] - r.waypoints[i - 1]);
        const double dx = std::max({1.5 - p.x(), 0.0, p.x() - 2.5}), dy = std::max({1.0 - p.y(), 0.0, p.y() - 2.0});
        EXPECT_GT(std::hypot(dx, dy), 0.2 - 0.05 * std::sqrt(2.0));
      }

    const std::uint32_t box = 5;
    ASSERT_EQ(graph.nodes[box].label, "box");
    const auto goal = goalNearNode(planner, graph, box, Eigen::Vector3d(0.6, 1.5, 0));
    ASSERT_TRUE(goal);
    EXPECT_TRUE(planner.grid().free(planner.grid().cellOf(*goal)));
    const double dx = std::max({1.5 - goal->x(), 0.0, goal->x() - 2.5});
    const double dy = std::max({1.0 - goal->y(), 0.0, goal->y() - 2.0});
    // Inflation measures between cell centres: clearance >= radius - half a cell diagonal.
    EXPECT_GT(std::hypot(dx, dy), 0.2 - 0.05 * std::sqrt(0.5));
    EXPECT_LT(std::hypot(dx, dy), 0.2 + 0.05);
    const PlanResult to = planToNode(planner, graph, {0.6, 0.4, 0}, box);
    ASSERT_TRUE(to.success) << to.reason;
    EXPECT_TRUE(to.waypoints.back().isApprox(*goal));
    EXPECT_THROW(planToNode(planner, graph, {0.6, 0.4, 0}, 99), std::out_of_range);
  }
}

/// The empty room under a ceiling, as a graph, and its nodes' points (the scan's cloud).
struct EmptyRoom {
  OctreeGraph graph;
  std::vector<Eigen::Vector3f> scene;
};
EmptyRoom emptyRoom() {
  auto inputs = roomInputs();
  inputs.pop_back();  // no box
  inputs.push_back(boxNode("ceiling", {0, 0, 2.5f}, {4, 3, 2.5f}, 0.05f));
  EmptyRoom room;
  for (const auto& in : inputs) room.scene.insert(room.scene.end(), in.points.begin(), in.points.end());
  room.graph = buildOctreeGraph(inputs);
  return room;
}

// A wall the merge dropped (in the scan's points, in no node): the volume layer still blocks it
// for the drone, which flies over it; without the layer the drone flies straight through.
TEST(GraphGrid, DroneAvoidsWhatOnlyTheVolumeLayerHolds) {
  auto [graph, scene] = emptyRoom();
  for (float y = 0.0f; y <= 3.0f; y += 0.05f)
    for (float z = 0.0f; z <= 1.0f; z += 0.05f) scene.emplace_back(2.0f, y, z);  // the dropped wall
  graph.volume_layer = buildVolumeLayer(scene);

  PlannerConfig cfg;
  cfg.agent = "drone";
  cfg.resolution = 0.1;
  cfg.agent_radius = 0.2;
  GridPlanner drone = GridPlanner::fromGraph(graph, cfg);
  const PlanResult r = drone.plan({0.5, 1.5, 0.6}, {3.5, 1.5, 0.6});
  ASSERT_TRUE(r.success) << r.reason;
  double top = 0;
  for (const auto& w : r.waypoints) top = std::max(top, w.z());
  EXPECT_GT(top, 1.0 + 0.2);
  cfg.use_volume_layer = false;
  GridPlanner blind = GridPlanner::fromGraph(graph, cfg);
  const PlanResult straight = blind.plan({0.5, 1.5, 0.6}, {3.5, 1.5, 0.6});
  ASSERT_TRUE(straight.success) << straight.reason;
  EXPECT_NEAR(straight.length, 3.0, 1e-6);
}

// With a carved volume layer and unknown_volume "blocked", the drone keeps to space the scan
// saw free: a block of unobserved space across the room is flown over, where "free" (the
// default) flies straight through it.
TEST(GraphGrid, DroneKeepsToObservedFreeSpaceWhenAsked) {
  auto [graph, scene] = emptyRoom();
  VolumeLayer layer = buildVolumeLayer(scene);
  layer.observed_free.assign(layer.occupied.size(), 0);
  for (int z = 0; z < layer.size.z(); ++z)
    for (int y = 0; y < layer.size.y(); ++y)
      for (int x = 0; x < layer.size.x(); ++x) {
        const Eigen::Vector3d c = layer.origin + layer.resolution * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
        const bool unseen = c.x() > 1.7 && c.x() < 2.3 && c.z() < 1.5;
        layer.observed_free[layer.index(x, y, z)] = !unseen && !layer.at(x, y, z);
      }
  graph.volume_layer = layer;

  PlannerConfig cfg;
  cfg.agent = "drone";
  cfg.resolution = 0.1;
  cfg.agent_radius = 0.2;
  const PlanResult free = GridPlanner::fromGraph(graph, cfg).plan({0.5, 1.5, 0.6}, {3.5, 1.5, 0.6});
  ASSERT_TRUE(free.success) << free.reason;
  EXPECT_NEAR(free.length, 3.0, 1e-6);
  cfg.unknown_volume = "blocked";
  GridPlanner safe = GridPlanner::fromGraph(graph, cfg);
  const PlanResult over = safe.plan({0.5, 1.5, 0.6}, {3.5, 1.5, 0.6});
  ASSERT_TRUE(over.success) << over.reason;
  double top = 0;
  for (const auto& w : over.waypoints) top = std::max(top, w.z());
  EXPECT_GT(top, 1.5 + 0.2 - 0.05);
  EXPECT_GT(over.length, 3.5);
  cfg.unknown_volume = "maybe";
  EXPECT_THROW(cfg.validate(), ConfigError);
}

// A leaf box over-approximates its points; where the depth rays saw the space free, the drone
// may fly through it. A wall node across the room whose voxels the rays crossed (its points are
// not in the layer's scene) is flown through with seen_free_clears_leaves; off, it is flown
// over. Where its points are in the layer (occupied voxels) it blocks either way.
TEST(GraphGrid, SeenFreeSpaceClearsOctreeLeavesForTheDrone) {
  auto [graph, scene] = emptyRoom();
  const std::vector<Eigen::Vector3f> room_scene = scene;
  auto inputs = roomInputs();
  inputs.pop_back();
  inputs.push_back(boxNode("ceiling", {0, 0, 2.5f}, {4, 3, 2.5f}, 0.05f));
  inputs.push_back(boxNode("wall", {1.95f, 0, 0}, {2.05f, 3, 1.2f}, 0.05f));
  graph = buildOctreeGraph(inputs);
  const auto carvedAll = [](VolumeLayer layer) {
    layer.observed_free.assign(layer.occupied.size(), 0);
    for (std::size_t i = 0; i < layer.occupied.size(); ++i) layer.observed_free[i] = !layer.occupied[i];
    return layer;
  };
  PlannerConfig cfg;
  cfg.agent = "drone";
  cfg.resolution = 0.1;
  cfg.agent_radius = 0.2;
  const auto top = [](const PlanResult& r) {
    double z = 0;
    for (const auto& w : r.waypoints) z = std::max(z, w.z());
    return z;
  };
  graph.volume_layer = carvedAll(buildVolumeLayer(room_scene));  // rays crossed the wall's place
  const PlanResult through = GridPlanner::fromGraph(graph, cfg).plan({0.5, 1.5, 0.6}, {3.5, 1.5, 0.6});
  ASSERT_TRUE(through.success) << through.reason;
  EXPECT_NEAR(through.length, 3.0, 1e-6);
  cfg.seen_free_clears_leaves = false;
  const PlanResult leaves = GridPlanner::fromGraph(graph, cfg).plan({0.5, 1.5, 0.6}, {3.5, 1.5, 0.6});
  ASSERT_TRUE(leaves.success) << leaves.reason;
  EXPECT_GT(top(leaves), 1.2 + 0.2 - 0.05);

  cfg.seen_free_clears_leaves = true;
  std::vector<Eigen::Vector3f> with_wall = room_scene;
  for (const auto& p : inputs.back().points) with_wall.push_back(p);
  graph.volume_layer = carvedAll(buildVolumeLayer(with_wall));
  const PlanResult over = GridPlanner::fromGraph(graph, cfg).plan({0.5, 1.5, 0.6}, {3.5, 1.5, 0.6});
  ASSERT_TRUE(over.success) << over.reason;
  EXPECT_GT(top(over), 1.2 + 0.2 - 0.05);
}

TEST(GraphGrid, DroneFliesOverAWallTheGroundRobotCannotPass) {
  auto inputs = roomInputs();
  inputs.pop_back();  // no box
  inputs.push_back(boxNode("ceiling", {0, 0, 2.5f}, {4, 3, 2.5f}, 0.05f));
  inputs.push_back(boxNode("wall", {1.9f, 0, 0}, {2.1f, 3, 1.0f}));
  const OctreeGraph graph = buildOctreeGraph(inputs);

  GridPlanner ground = GridPlanner::fromGraph(graph, groundConfig());
  const PlanResult g = ground.plan({0.5, 1.5, 0}, {3.5, 1.5, 0});
  EXPECT_FALSE(g.success);
  EXPECT_NE(g.reason.find("not reachable"), std::string::npos) << g.reason;

  for (const char* algo : {"astar", "jps"}) {
    PlannerConfig cfg;
    cfg.agent = "drone";
    cfg.algorithm = algo;
    cfg.resolution = 0.1;
    cfg.agent_radius = 0.2;
    GridPlanner drone = GridPlanner::fromGraph(graph, cfg);
    EXPECT_FALSE(drone.grid().planar);
    const PlanResult r = drone.plan({0.5, 1.5, 0.6}, {3.5, 1.5, 0.6});
    ASSERT_TRUE(r.success) << r.reason;
    EXPECT_TRUE(pathFree(drone.grid(), r.waypoints));
    double top = 0;
    for (const auto& w : r.waypoints) top = std::max(top, w.z());
    EXPECT_GT(top, 1.0 + 0.2);
    EXPECT_LT(top, 2.5 - 0.2);
    EXPECT_GT(r.length, 2 * std::hypot(1.5, 0.6));
  }
}

TEST(CloudGrid, DenseBaselineFromPoints) {
  const auto inputs = roomInputs();
  const auto points = allPoints(inputs);
  const MapGrid m = cloudGrid(points, groundConfig(), 0.02);
  EXPECT_DOUBLE_EQ(m.grid.resolution, 0.02);
  EXPECT_NEAR(m.floor_z, 0.0, 1e-6);
  EXPECT_TRUE(blockedAt(m.obstacles, 2.0, 1.5));
  EXPECT_TRUE(blockedAt(m.obstacles, 1.53, 1.5));
  EXPECT_FALSE(blockedAt(m.grid, 1.0, 0.5));
  EXPECT_TRUE(blockedAt(m.grid, 1.35, 1.5));
  EXPECT_FALSE(blockedAt(m.grid, 1.25, 1.5));
  EXPECT_TRUE(blockedAt(m.grid, -0.15, 1.5));
  GridPlanner dense = GridPlanner::fromCloud(points, groundConfig(), 0.02);
  const PlanResult r = dense.plan({0.6, 1.5, 0}, {3.4, 1.5, 0});
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_TRUE(pathFree(dense.grid(), r.waypoints));
  const std::size_t graph_cells = graphGrid(buildOctreeGraph(inputs), groundConfig()).grid.cellCount();
  EXPECT_GT(dense.grid().cellCount(), 5 * graph_cells);

  PlannerConfig drone;
  drone.agent = "drone";
  drone.agent_radius = 0;
  const MapGrid v = cloudGrid(points, drone, 0.1);
  EXPECT_FALSE(v.grid.planar);
  EXPECT_TRUE(blockedAt(v.grid, 2.0, 1.5, 0.81));
  EXPECT_FALSE(blockedAt(v.grid, 2.0, 1.5, 0.4));
}

/// A hand-made floor layer from rows (row k = y k): '.' observed floor, 'T' traversed, '#'
/// occupied, '?' unknown; cells of `r` metres from the origin, floor at z = 0.
FloorLayer layerFromRows(const std::vector<std::string>& rows, double r) {
  FloorLayer l;
  l.resolution = r;
  l.height = static_cast<int>(rows.size());
  l.width = static_cast<int>(rows[0].size());
  for (const auto& row : rows)
    for (char c : row)
      l.cells.push_back(c == '.' ? FloorCell::Observed
                        : c == 'T' ? FloorCell::Traversed
                        : c == '#' ? FloorCell::Occupied
                                   : FloorCell::Unknown);
  return l;
}

// The layer gives floor and obstacles; its unknown cells follow the policy; an octree whose leaf
// boxes cover observed floor does not block it (the layer holds the same points, cell by cell).
TEST(GraphGrid, FloorLayerGivesFloorObstaclesAndTheUnknownPolicy) {
  OctreeGraph graph = buildOctreeGraph({boxNode("cabinet", {0.8f, 0.0f, 0}, {1.0f, 0.2f, 1.0f})});
  graph.floor_layer = layerFromRows({"..............",
                                     "..##.......???",
                                     "..##.......???",
                                     "....?????..???",
                                     "....?????..???",
                                     "....?????..???",
                                     "TT.........???",
                                     "TT.........???"},
                                    0.1);
  PlannerConfig c = layerCellConfig();
  const MapGrid m = graphGrid(graph, c);
  EXPECT_EQ(m.grid.size.x(), 14);
  EXPECT_EQ(m.grid.size.y(), 8);
  EXPECT_TRUE(blockedAt(m.grid, 0.25, 0.15));   // occupied
  EXPECT_FALSE(blockedAt(m.grid, 0.55, 0.05));  // observed floor
  EXPECT_FALSE(blockedAt(m.grid, 0.05, 0.65));  // traversed
  EXPECT_FALSE(blockedAt(m.grid, 0.85, 0.05));  // the cabinet's leaves, but the scan saw floor
  EXPECT_FALSE(blockedAt(m.grid, 0.65, 0.45));  // unknown, enclosed by known cells
  EXPECT_TRUE(blockedAt(m.grid, 1.35, 0.45));   // unknown, open to the map's edge
  c.unknown_floor = "blocked";
  EXPECT_TRUE(blockedAt(graphGrid(graph, c).grid, 0.65, 0.45));
  c.unknown_floor = "free";
  EXPECT_FALSE(blockedAt(graphGrid(graph, c).grid, 1.35, 0.45));
  // Without the layer: the octrees alone, the cabinet blocks.
  c.unknown_floor = "enclosed";
  c.use_floor_layer = false;
  EXPECT_TRUE(blockedAt(graphGrid(graph, c).obstacles, 0.85, 0.05));
  c.unknown_floor = "sometimes";
  EXPECT_THROW(c.validate(), ConfigError);
}

// Paths keep to known floor where it joins start and goal: the straight line crosses an unknown
// block (walkable: enclosed), the path goes round it; where only unknown floor joins two rooms,
// the path crosses it.
TEST(GridPlanner, PrefersKnownFloorAndCrossesUnknownOnlyWhenItMust) {
  OctreeGraph graph = buildOctreeGraph({boxNode("cabinet", {0.0f, 0.0f, 0}, {0.1f, 0.1f, 0.5f})});
  graph.floor_layer = layerFromRows({"..............",
                                     "..............",
                                     "....??????....",
                                     "....??????....",
                                     "....??????....",
                                     "....??????....",
                                     "....??????....",
                                     "..............",
                                     ".............."},
                                    0.1);
  PlannerConfig c = layerCellConfig();
  const Eigen::Vector3d from(0.15, 0.45, 0), to(1.25, 0.45, 0);
  GridPlanner known_first = GridPlanner::fromGraph(graph, c);
  ASSERT_TRUE(known_first.knownGrid());
  const OccupancyGrid& known = *known_first.knownGrid();
  EXPECT_TRUE(blockedAt(known, 0.65, 0.45));              // unknown beyond the support's dilation
  EXPECT_FALSE(blockedAt(known_first.grid(), 0.65, 0.45));  // but enclosed: walkable
  const PlanResult round = known_first.plan(from, to);
  ASSERT_TRUE(round.success) << round.reason;
  EXPECT_TRUE(pathFree(known, round.waypoints));
  EXPECT_GT(round.length, 1.15);  // round the block: ≈ 1.22
  c.prefer_known_floor = false;
  GridPlanner straight = GridPlanner::fromGraph(graph, c);
  EXPECT_FALSE(straight.knownGrid());
  const PlanResult across = straight.plan(from, to);
  ASSERT_TRUE(across.success) << across.reason;
  EXPECT_NEAR(across.length, 1.1, 1e-9);
  EXPECT_FALSE(pathFree(known, across.waypoints));

  // Two rooms joined only through a doorway the scan did not see the floor of.
  graph.floor_layer = layerFromRows({"......###.....",
                                     "......###.....",
                                     "......###.....",
                                     "......???.....",
                                     "......???.....",
                                     "......???.....",
                                     "......###.....",
                                     "......###.....",
                                     "......###....."},
                                    0.1);
  c.prefer_known_floor = true;
  GridPlanner rooms = GridPlanner::fromGraph(graph, c);
  EXPECT_TRUE(blockedAt(*rooms.knownGrid(), 0.75, 0.45));
  const PlanResult through = rooms.plan(from, to);
  ASSERT_TRUE(through.success) << through.reason;
  EXPECT_NEAR(through.length, 1.1, 1e-9);
  c.unknown_floor = "blocked";  // nothing to prefer: no second grid
  EXPECT_FALSE(GridPlanner::fromGraph(graph, c).knownGrid());
}

// An endpoint in a pocket of unknown floor (enclosed: walkable) joins the known floor by the
// shortest stretch and keeps to it from there, so the path does not cut across the pocket; the
// known grid closes one-cell seams but does not grow into the pocket.
TEST(GridPlanner, EndpointsOffKnownFloorTakeTheShortestStretchToIt) {
  OctreeGraph graph = buildOctreeGraph({boxNode("cabinet", {0.0f, 0.0f, 0}, {0.1f, 0.1f, 0.5f})});
  graph.floor_layer = layerFromRows({"..............",
                                     "..............",
                                     ".???????......",
                                     ".???????......",
                                     ".???????...?..",
                                     ".???????......",
                                     ".???????......",
                                     "..............",
                                     ".............."},
                                    0.1);
  const PlannerConfig c = layerCellConfig();
  GridPlanner planner = GridPlanner::fromGraph(graph, c);
  ASSERT_TRUE(planner.knownGrid());
  const OccupancyGrid& known = *planner.knownGrid();
  EXPECT_TRUE(blockedAt(known, 0.15, 0.45));            // the pocket's edge: not grown into
  EXPECT_FALSE(blockedAt(known, 1.15, 0.45));           // a one-cell seam: closed
  EXPECT_FALSE(blockedAt(planner.grid(), 0.45, 0.45));  // the pocket is enclosed: walkable

  const Eigen::Vector3d from(0.15, 0.45, 0), to(1.25, 0.45, 0);
  const PlanResult r = planner.plan(from, to);
  ASSERT_TRUE(r.success) << r.reason;
  ASSERT_GE(r.waypoints.size(), 3u);
  EXPECT_TRUE(pathFree(planner.grid(), r.waypoints));
  EXPECT_NEAR((r.waypoints[1] - r.waypoints[0]).norm(), 0.1, 1e-9);  // one cell to known floor
  EXPECT_TRUE(pathFree(known, {r.waypoints.begin() + 1, r.waypoints.end()}));
  EXPECT_GT(r.length, 1.5);  // round the pocket, not the 1.1 m across it

  // Both endpoints off known floor: each takes its shortest stretch.
  const PlanResult both = planner.plan(from, {0.65, 0.45, 0});
  ASSERT_TRUE(both.success) << both.reason;
  ASSERT_GE(both.waypoints.size(), 4u);
  EXPECT_TRUE(pathFree(known, {both.waypoints.begin() + 1, both.waypoints.end() - 1}));
  EXPECT_NEAR((both.waypoints.back() - both.waypoints[both.waypoints.size() - 2]).norm(), 0.2, 1e-9);
  EXPECT_EQ(both.goal_snapped, false);
}

// "enclosed" asks whether the agent could leave unknown floor for the map's edge: a gap in a
// wall narrower than the agent (a sampling hole) keeps the pocket behind it enclosed, a
// doorway does not.
TEST(GraphGrid, GapsNarrowerThanTheAgentKeepUnknownFloorEnclosed) {
  OctreeGraph graph = buildOctreeGraph({boxNode("cabinet", {0.0f, 0.0f, 0}, {0.1f, 0.1f, 0.5f})});
  const auto ring = [](const char* gap) {
    return std::vector<std::string>{"...............", ".#######.......", ".#?????#.......",
                                    std::string(".#?????") + gap[0] + "???????",
                                    std::string(".#?????") + gap[1] + "???????",
                                    std::string(".#?????") + gap[2] + "???????",
                                    ".#?????#.......", ".#######.......", "..............."};
  };
  PlannerConfig c = layerCellConfig();
  graph.floor_layer = layerFromRows(ring("#?#"), 0.1);
  EXPECT_TRUE(blockedAt(graphGrid(graph, c).grid, 0.45, 0.45));  // a point agent gets out
  c.agent_radius = 0.1;
  const MapGrid hole = graphGrid(graph, c);
  EXPECT_FALSE(blockedAt(hole.grid, 0.45, 0.45));  // this agent does not: enclosed
  EXPECT_TRUE(blockedAt(hole.grid, 1.15, 0.45));   // the unknown strip reaching the edge
  graph.floor_layer = layerFromRows(ring("???"), 0.1);
  const MapGrid door = graphGrid(graph, c);
  EXPECT_TRUE(blockedAt(door.grid, 0.45, 0.45));  // through a doorway it reaches the edge
  ASSERT_TRUE(door.open);
  EXPECT_FALSE(blockedAt(*door.open, 0.45, 0.45));  // but nothing blocks it
}

// A start on floor the scan never saw (unsupported, open to the map's edge) but clear of
// obstacles is where the agent stands: the path leaves it by the shortest stretch over open
// cells to the supported floor, instead of snapping or failing.
TEST(GridPlanner, EndpointsOnUnseenFloorReachTheMappedFloor) {
  OctreeGraph graph = buildOctreeGraph({boxNode("cabinet", {0.0f, 0.0f, 0}, {0.1f, 0.1f, 0.5f})});
  graph.floor_layer = layerFromRows({".................", ".................", "..#######........",
                                     "..#?????#........", "..#??????????????", "..#??????????????",
                                     "..#??????????????", "..#?????#........", "..#######........",
                                     ".................", "................."},
                                    0.1);
  PlannerConfig c = layerCellConfig();
  c.agent_radius = 0.1;
  c.snap_limit = 0.2;
  GridPlanner planner = GridPlanner::fromGraph(graph, c);
  ASSERT_TRUE(planner.openGrid());
  const Eigen::Vector3d from(0.55, 0.55, 0), to(0.05, 0.05, 0);
  ASSERT_TRUE(blockedAt(planner.grid(), from.x(), from.y()));
  const PlanResult r = planner.plan(from, to);
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_FALSE(r.start_snapped);
  EXPECT_EQ(r.waypoints.front(), from);
  EXPECT_TRUE(pathFree(*planner.openGrid(), r.waypoints));
  EXPECT_TRUE(pathFree(planner.grid(), {r.waypoints.begin() + 2, r.waypoints.end()}));
  EXPECT_GT(r.length, 1.6);  // out through the doorway and round the ring
  const PlanResult back = planner.plan(to, from);  // the same for a goal
  ASSERT_TRUE(back.success) << back.reason;
  EXPECT_EQ(back.waypoints.back(), from);

  c.reach_unseen_endpoints = false;
  const PlanResult refused = GridPlanner::fromGraph(graph, c).plan(from, to);
  EXPECT_FALSE(refused.success);
  EXPECT_NE(refused.reason.find("no free cell lies within snap_limit"), std::string::npos) << refused.reason;

  // Unseen floor walled off from the mapped floor: named, not planned.
  graph.floor_layer = layerFromRows({"......#????", "......#????", "......#????"}, 0.1);
  c = layerCellConfig();
  const PlanResult walled = GridPlanner::fromGraph(graph, c).plan({0.15, 0.15, 0}, {0.95, 0.15, 0});
  EXPECT_FALSE(walled.success);
  EXPECT_EQ(walled.reason,
            "the goal lies off the mapped floor and no free path leads from it to floor that reaches the start");
  // Both ends there: the path keeps to the unseen floor between them; in two walled-off parts it fails.
  graph.floor_layer = layerFromRows({"......#??#??", "......#??#??", "......#??#??"}, 0.1);
  GridPlanner pockets = GridPlanner::fromGraph(graph, c);
  const PlanResult inside = pockets.plan({0.75, 0.05, 0}, {0.85, 0.25, 0});
  ASSERT_TRUE(inside.success) << inside.reason;
  EXPECT_TRUE(pathFree(*pockets.openGrid(), inside.waypoints));
  const PlanResult apart = pockets.plan({0.75, 0.15, 0}, {1.05, 0.15, 0});
  EXPECT_FALSE(apart.success);
  EXPECT_EQ(apart.reason, "the start and the goal lie off the mapped floor and no free path joins them");
}

// The dense baseline takes the same unknown policy: a hole in its floor points enclosed by floor
// is walkable, unless unknown floor is blocked.
TEST(CloudGrid, EnclosedHolesInTheFloorAreWalkable) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i <= 50; ++i)
    for (int j = 0; j <= 50; ++j) {
      const float x = 0.02f * i, y = 0.02f * j;
      if (std::abs(x - 0.5f) < 0.1f && std::abs(y - 0.5f) < 0.1f) continue;
      pts.emplace_back(x, y, 0.0f);
    }
  PlannerConfig c;
  c.agent_radius = 0;
  EXPECT_FALSE(blockedAt(cloudGrid(pts, c, 0.02).grid, 0.5, 0.5));
  c.unknown_floor = "blocked";
  EXPECT_TRUE(blockedAt(cloudGrid(pts, c, 0.02).grid, 0.5, 0.5));
}

TEST(MapGrids, BadInput) {
  EXPECT_THROW(graphGrid(OctreeGraph{}, PlannerConfig{}), InputError);
  EXPECT_THROW(cloudGrid({}, PlannerConfig{}, 0.02), InputError);
  PlannerConfig tiny;
  tiny.max_cells = 100;
  try {
    graphGrid(buildOctreeGraph(roomInputs()), tiny);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_cells"), std::string::npos) << e.what();
  }
  EXPECT_THROW(cloudGrid(allPoints(roomInputs()), PlannerConfig{}, 0.0), InputError);
  EXPECT_EQ(graphOccupancyBytes(OctreeGraph{}), 0u);
  EXPECT_GT(graphOccupancyBytes(buildOctreeGraph(roomInputs())), 100u);
}

}  // namespace
}  // namespace og
