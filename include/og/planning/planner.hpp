#pragma once
// Planning between world points on a grid: snapping, reachability, search, shortening.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "og/graph/octree_graph.hpp"
#include "og/planning/free_blocks.hpp"
#include "og/planning/grid_search.hpp"
#include "og/planning/map_grids.hpp"
#include "og/planning/occupancy_grid.hpp"
#include "og/planning/planner_config.hpp"

namespace og {

/// The outcome of one plan.
struct PlanResult {
  bool success = false;
  std::string reason;  ///< why it failed (empty on success)
  std::string algorithm;
  /// World points from start to goal (z = floor height for a ground agent); every segment is
  /// free on the grid that was planned on.
  std::vector<Eigen::Vector3d> waypoints;
  double length = 0.0;          ///< metres along the waypoints
  double grid_cost = 0.0;       ///< metres along the grid path before shortening
  std::size_t nodes_expanded = 0;
  double seconds = 0.0;         ///< snapping, search and shortening (not building the grid)
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), goal = Eigen::Vector3d::Zero();  ///< as asked
  bool start_snapped = false, goal_snapped = false;  ///< moved to the nearest free cell
};

/// A planner over one grid. plan() reuses search memory, so one GridPlanner serves one thread.
class GridPlanner {
 public:
  /// `grid` is planned on as is (already inflated); config gives the algorithm, snapping and
  /// shortening. `known` (same shape, at least as blocked) is tried first when start and goal
  /// are free and joined on it (MapGrid::known); `open` (same shape, at most as blocked) takes
  /// an endpoint that is blocked on `grid` but free on it to `grid` (MapGrid::open). Throws
  /// ConfigError for an invalid config.
  GridPlanner(OccupancyGrid grid, PlannerConfig config, std::optional<OccupancyGrid> known = {},
              std::optional<OccupancyGrid> open = {});
  /// The planner of a MapGrid: its grid, known-floor and open grids.
  GridPlanner(MapGrid map, PlannerConfig config);
  /// The Octree-Graph grid (graphGrid) for config.
  static GridPlanner fromGraph(const OctreeGraph& graph, const PlannerConfig& config);
  /// The dense point-cloud grid (cloudGrid) at `voxel` metres.
  static GridPlanner fromCloud(std::span<const Eigen::Vector3f> points,
                               const PlannerConfig& config, double voxel);

  /// Plans from `from` to `to` with config().searchAlgorithm() or `algorithm`. Start or goal in
  /// a blocked cell snap to the nearest free cell within snap_limit; different free components
  /// fail at once with the reason. With a known-floor grid whose free cells join the snapped
  /// start and goal, the path keeps to it; with an endpoint off the known floor, the path takes
  /// the shortest stretch (fewest cells, then the nearest) from it to the known floor that
  /// reaches the other endpoint and keeps to known floor from there, so it crosses as little
  /// unknown floor as it can. Otherwise it plans on the whole grid. With an open grid, a start
  /// or goal with no free cell of the grid within snap_limit but free on the open grid first
  /// takes the shortest stretch over it to the grid (in the other endpoint's component).
  PlanResult plan(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                  std::optional<SearchAlgorithm> algorithm = std::nullopt);

  /// The free cell nearest to p (its own when free) within `limit` metres; ties: lowest index.
  std::optional<Eigen::Vector3i> snap(const Eigen::Vector3d& p, double limit) const;
  /// Free component of a cell (−1 when blocked or outside).
  std::int32_t component(const Eigen::Vector3i& cell) const;

  const OccupancyGrid& grid() const noexcept { return grid_; }
  /// The known-floor grid tried first, if any.
  const std::optional<OccupancyGrid>& knownGrid() const noexcept { return known_; }
  /// The grid an endpoint off the supported floor crosses to reach it, if any.
  const std::optional<OccupancyGrid>& openGrid() const noexcept { return open_; }
  const PlannerConfig& config() const noexcept { return config_; }
  double floorZ() const noexcept { return grid_.plane_z; }
  double buildSeconds() const noexcept { return build_seconds_; }

 private:
  /// The grids a leg can be searched on.
  enum Layer : std::size_t { kGrid = 0, kKnown = 1, kOpen = 2 };
  OccupancyGrid grid_;
  PlannerConfig config_;
  GridComponents components_;
  std::optional<OccupancyGrid> known_, open_;
  GridComponents known_components_;
  SearchWorkspace workspace_;
  std::uint64_t keys_[3] = {0, 0, 0};  ///< gridFingerprint of 3D grids, by the first JPS plan
  std::optional<FreeBlocks> blocks_[3];  ///< built by the first multires plan on each grid
  FreeBlockWorkspace block_workspace_;
  std::vector<std::uint32_t> seen_;  ///< nearestCell's visit stamps
  std::uint32_t stamp_ = 0;
  std::vector<std::size_t> queue_;

  /// A stretch of a path, searched on one grid.
  struct Leg {
    Layer on;
    Eigen::Vector3i from, to;
  };

  const OccupancyGrid& layer(Layer l) const { return l == kKnown ? *known_ : l == kOpen ? *open_ : grid_; }
  /// The free cell of `over` nearest to `from` (fewest cells over its free cells, then the
  /// nearest) that is free on `target` (kGrid or kKnown) and, when part >= 0, in that component.
  std::optional<Eigen::Vector3i> nearestCell(Layer over, Layer target, const Eigen::Vector3i& from,
                                             std::int32_t part);
  /// Appends the legs from s to g, both free on the grid and in one component: on known floor
  /// when it joins them, else from an endpoint off it by the shortest stretch to the known floor
  /// that reaches the other, else on the whole grid.
  void floorLegs(const Eigen::Vector3i& s, const Eigen::Vector3i& g, std::vector<Leg>& legs);
  double build_seconds_ = 0.0;
};

/// Greedy line-of-sight shortening: from each kept waypoint, the farthest following one it
/// sees along free segments. Endpoints are kept; the result is free whenever the input is.
std::vector<Eigen::Vector3d> shortenPath(const OccupancyGrid& grid,
                                         const std::vector<Eigen::Vector3d>& path);

/// Length of a polyline.
double polylineLength(const std::vector<Eigen::Vector3d>& path);

/// A goal next to graph node `node_index`: the centre of the free cell nearest to the node's
/// box (horizontal distance for a planar grid; ties: nearer the node centre, then lowest index).
/// With `from`, only cells reachable from it (after snapping) count. nullopt when none is.
std::optional<Eigen::Vector3d> goalNearNode(const GridPlanner& planner, const OctreeGraph& graph,
                                            std::uint32_t node_index,
                                            const std::optional<Eigen::Vector3d>& from = {});

/// Plans from `from` to goalNearNode(planner, graph, node_index, from) (fails with a reason
/// when there is no reachable free cell near the node). Throws std::out_of_range for a bad
/// index.
PlanResult planToNode(GridPlanner& planner, const OctreeGraph& graph,
                      const Eigen::Vector3d& from, std::uint32_t node_index,
                      std::optional<SearchAlgorithm> algorithm = std::nullopt);

}  // namespace og
