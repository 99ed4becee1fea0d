#pragma once
// Planning grids from the maps: the Octree-Graph's occupancy and, as the dense baseline, a
// scene point cloud.
#include <Eigen/Core>
#include <optional>
#include <span>

#include "og/graph/octree_graph.hpp"
#include "og/planning/occupancy_grid.hpp"
#include "og/planning/planner_config.hpp"

namespace og {

/// True when a node label is one of config.floor_labels (case-insensitive).
bool isFloorLabel(const std::string& label, const PlannerConfig& config);

/// The floor height of a graph: config.floor_z when set; else its floor layer's (with
/// use_floor_layer); else the median height of the floor-like nodes' occupied-leaf centres;
/// else the bottom of the graph bounds.
double graphFloorHeight(const OctreeGraph& graph, const PlannerConfig& config);

/// Blocked cells of the Octree-Graph before inflation, over graph.bounds() grown by
/// config.margin, at config.resolution. A cell is occupied when its open box overlaps an
/// occupied octree leaf of some node (SceneOccupancy's occupancy).
/// - ground (planar): a column is an obstacle when a non-floor node's leaf overlaps it between
///   floor + min_height and floor + max_height; with floor_support, a column is walkable only
///   over known floor: a floor-like node's leaf or a known cell of the graph's floor layer
///   (use_floor_layer), dilated by one cell to close seams, then the unknown_floor policy; when
///   the graph has neither, inside the footprint of the graph bounds. The grid also spans the
///   floor layer.
/// - drone (3D): a cell is an obstacle when any node's leaf overlaps it.
/// Also returns the obstacle cells alone (without the unsupported ones) in `obstacles`, which
/// is what inflation grows. Throws InputError for an empty graph or a grid over max_cells.
struct MapGrid {
  OccupancyGrid grid;       ///< obstacles and unsupported cells, inflated: what is planned on
  OccupancyGrid obstacles;  ///< obstacle cells only, not inflated
  /// With config.prefer_known_floor (ground, floor support, unknown floor not "blocked"): the
  /// grid with only known floor supported, planned on first. Its seams are closed (dilation,
  /// then erosion) rather than dilated, so its outline is the scan's and does not reach one
  /// cell into an unseen patch.
  std::optional<OccupancyGrid> known;
  /// With config.reach_unseen_endpoints (ground, floor support): the inflated obstacles alone,
  /// no support required; an endpoint off the supported floor reaches it over this grid.
  std::optional<OccupancyGrid> open;
  double floor_z = 0.0;
  double build_seconds = 0.0;
};
MapGrid graphGrid(const OctreeGraph& graph, const PlannerConfig& config);

/// The dense baseline ("Point Cloud" row of the paper): the same grid built straight from
/// scene points at `voxel` metres (config.resolution is not used) over the points' bounds grown
/// by config.margin. Ground: a column is an obstacle when a point lies in the height band and is
/// walkable when a point lies within cloud_floor_tolerance below to min_height above the floor
/// (the floor: config.floor_z, else estimateFloorHeight, as the floor layer of a build), then the
/// same unknown_floor policy as the graph; drone: a voxel is an obstacle when
/// it holds a point. Throws InputError for an empty cloud or a grid over max_cells.
MapGrid cloudGrid(std::span<const Eigen::Vector3f> points, const PlannerConfig& config,
                  double voxel);

/// Bytes of the graph's occupancy: the encoded octrees of all nodes (codec.hpp).
std::size_t graphOccupancyBytes(const OctreeGraph& graph);

}  // namespace og
