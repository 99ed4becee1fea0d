#pragma once
// Settings of the path planner on an occupancy grid (docs/algorithm.md §7).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "og/core/config.hpp"

namespace og {

/// Which agent the grid is built for.
enum class AgentKind {
  Ground,  ///< plans on the floor plane: obstacles from a height band, floor support required
  Drone    ///< plans in 3D: every occupied cell is an obstacle
};

/// Which search runs on the grid.
enum class SearchAlgorithm {
  AStar,    ///< A*, 8-connected (2D) / 26-connected (3D), octile heuristic
  Jps,      ///< Jump Point Search: same path cost as A* on the same grid
  MultiRes  ///< A* over the grid's free blocks (quadtree / octree, og/planning/free_blocks.hpp)
};

/// Planner settings. Defaults: a ground robot of radius 0.25 m on a 5 cm grid (the resolution
/// of the ground-truth free-space grids), obstacles 0.05–1.9 m above the floor.
struct PlannerConfig {
  std::string agent = "ground";     ///< "ground" or "drone"
  std::string algorithm = "astar";  ///< "astar", "jps" or "multires"
  double resolution = 0.05;         ///< grid cell size, metres
  double agent_radius = 0.25;       ///< obstacles are inflated by this, metres
  double min_height = 0.05;         ///< ground: parts entirely below floor + this are walkable
  double max_height = 1.9;          ///< ground: parts entirely above floor + this do not block
  double margin = 0.1;              ///< the grid spans the scene bounds grown by this, metres
  double snap_limit = 0.5;  ///< start/goal in an obstacle move to the nearest free cell this near
  bool shorten = true;      ///< line-of-sight shortening of the grid path (stays collision-free)
  std::optional<double> floor_z;  ///< floor height; default: estimated from the map
  bool floor_support = true;      ///< ground: a cell must lie over the floor to be walkable
  /// Ground: use the graph's floor layer (floor seen by the scan, ground the camera crossed) as
  /// floor support and its floor height, besides floor-labelled nodes.
  bool use_floor_layer = true;
  /// Drone: the graph's volume layer (voxels where the scan saw surfaces) blocks as well as the
  /// nodes' leaves, so what the merge dropped is still avoided.
  bool use_volume_layer = true;
  /// Drone, with a carved volume layer: voxels no depth ray crossed and no point lies in.
  /// "free" (default): the drone flies through any space not seen occupied, as the paper's
  /// planner; "blocked": only through space the scan saw free (safe, but it reaches less).
  std::string unknown_volume = "free";
  /// Drone, with a carved volume layer: an octree leaf's box blocks only the cells whose voxel
  /// the depth rays did not see free. A leaf over-approximates its points (a leaf at a doorway's
  /// edge reaches into the opening); the points themselves lie in occupied voxels, which block.
  bool seen_free_clears_leaves = true;
  /// Ground, with floor_support: cells neither known floor nor obstacle. "enclosed" (default):
  /// walkable when surrounded by known floor and obstacles (not connected to the map's edge
  /// through other such cells); "blocked": never; "free": always.
  std::string unknown_floor = "enclosed";
  /// Ground, with floor_support and unknown_floor other than "blocked": plan over known floor
  /// first (unknown cells unsupported); an endpoint off it reaches it by the shortest stretch
  /// of unknown floor, and the whole grid is used only when known floor does not join the two,
  /// so paths keep to what the scan saw wherever they can.
  bool prefer_known_floor = true;
  /// Ground, with floor_support: a start or goal on no supported floor but clear of obstacles
  /// (floor the scan never saw, beyond what unknown_floor allows) reaches the supported floor
  /// by the shortest stretch over obstacle-free cells instead of failing: the agent stands at
  /// its start, and the paper's planner goes to any empty area. A start or goal in an obstacle
  /// still snaps first.
  bool reach_unseen_endpoints = true;
  /// Node labels (lower case) that count as floor: walkable, and the floor support of the grid.
  std::vector<std::string> floor_labels = {"floor", "carpet", "rug", "mat", "floor mat"};
  double cloud_floor_tolerance = 0.1;  ///< point clouds: floor points lie within this below floor
  std::size_t max_cells = 20'000'000;  ///< refuse grids larger than this (search memory: 17 B per cell)

  AgentKind agentKind() const { return agent == "drone" ? AgentKind::Drone : AgentKind::Ground; }
  SearchAlgorithm searchAlgorithm() const;

  template <class V>
  void fields(V& v) {
    v("agent", agent);
    v("algorithm", algorithm);
    v("resolution", resolution);
    v("agent_radius", agent_radius);
    v("min_height", min_height);
    v("max_height", max_height);
    v("margin", margin);
    v("snap_limit", snap_limit);
    v("shorten", shorten);
    v("floor_z", floor_z);
    v("floor_support", floor_support);
    v("use_floor_layer", use_floor_layer);
    v("use_volume_layer", use_volume_layer);
    v("unknown_volume", unknown_volume);
    v("seen_free_clears_leaves", seen_free_clears_leaves);
    v("unknown_floor", unknown_floor);
    v("prefer_known_floor", prefer_known_floor);
    v("reach_unseen_endpoints", reach_unseen_endpoints);
    v("floor_labels", floor_labels);
    v("cloud_floor_tolerance", cloud_floor_tolerance);
    v("max_cells", max_cells);
  }
  void validate() const;
};

/// Name of an algorithm ("astar", "jps", "multires").
std::string algorithmName(SearchAlgorithm algorithm);
/// The algorithm of a name; nullopt for a name that is none of them.
std::optional<SearchAlgorithm> searchAlgorithmNamed(const std::string& name);
/// What a bad algorithm name is told: "algorithm must be \"astar\", \"jps\" or \"multires\"".
extern const char* const kAlgorithmNames;

}  // namespace og
