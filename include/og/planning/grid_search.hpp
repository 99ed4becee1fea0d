#pragma once
// Shortest paths between two cells of an occupancy grid: A* and Jump Point Search.
#include <Eigen/Core>
#include <cstddef>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "og/planning/occupancy_grid.hpp"
#include "og/planning/planner_config.hpp"

namespace og {

/// A path of face-, edge- or corner-adjacent cells (every step passes moveAllowed) and its cost
/// in cell units (steps of 1, √2 or √3).
struct GridPath {
  std::vector<Eigen::Vector3i> cells;
  double cost = 0.0;
  std::size_t expanded = 0;  ///< nodes taken from the open list and expanded
};

/// Octile distance between cells in cell units: the cost of a shortest path on an empty grid
/// (d1 + (√2−1)·d2 + (√3−√2)·d3 with d1 ≥ d2 ≥ d3 the sorted |Δ|); a consistent heuristic.
double octileDistance(const Eigen::Vector3i& a, const Eigen::Vector3i& b);

/// Reusable search memory for one grid size (stamped, so a search does not clear it). Not
/// thread-safe: one per thread.
class SearchWorkspace {
 public:
  void prepare(std::size_t cells);

 private:
  friend struct SearchAccess;
  std::vector<double> g_;
  std::vector<std::uint32_t> parent_;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::uint8_t> closed_;
  std::uint32_t generation_ = 0;
  // Jump Point Search on 3D grids: per straight direction (±x, ±y, ±z) and cell, where a
  // straight scan from the cell ends (v > 0: a forced cell v steps on; v ≤ 0: blocked after −v
  // free steps; −32767: 32767 free steps without either, look again from there), for the grid
  // whose fingerprint is straight_key_ (built once per grid, 12 bytes per cell).
  std::array<std::vector<std::int16_t>, 6> straight_;
  std::uint64_t straight_key_ = 0;
};

/// A* with the octile heuristic (ties: larger g first), 8-connected on planar grids and
/// 26-connected on 3D grids under moveAllowed. Optimal on the grid. nullopt when start or goal
/// is not free or no path exists.
std::optional<GridPath> searchAStar(const OccupancyGrid& grid, const Eigen::Vector3i& start,
                                    const Eigen::Vector3i& goal, SearchWorkspace& workspace);

/// Jump Point Search (Harabor & Grastien) for the same moves, generalised to 3D: straight and
/// diagonal scans skip cells whose neighbours the parent reaches as cheaply; a scan stops at the
/// goal, at a cell with a forced neighbour (a neighbour reachable from the cell but not from its
/// predecessor in one allowed move) or, for diagonal scans, where a scan along one of its
/// component directions finds a jump point. Same path cost as searchAStar; `expanded` counts
/// jump points. The returned cells are the full path (jumps filled in).
/// On 3D grids the workspace keeps per-grid scan tables, found by `grid_key`
/// (gridFingerprint(grid)); 0 computes it here (a pass over the grid), so a caller planning many
/// times on one grid passes the key it computed once.
std::optional<GridPath> searchJps(const OccupancyGrid& grid, const Eigen::Vector3i& start,
                                  const Eigen::Vector3i& goal, SearchWorkspace& workspace,
                                  std::uint64_t grid_key = 0);

/// The chosen search (`grid_key` as for searchJps). MultiRes builds the grid's FreeBlocks on
/// each call and returns waypoint cells (searchFreeBlocks); GridPlanner keeps the blocks.
std::optional<GridPath> searchGrid(SearchAlgorithm algorithm, const OccupancyGrid& grid,
                                   const Eigen::Vector3i& start, const Eigen::Vector3i& goal,
                                   SearchWorkspace& workspace, std::uint64_t grid_key = 0);

/// A hash of the grid's size and cells (never 0): what identifies its JPS tables.
std::uint64_t gridFingerprint(const OccupancyGrid& grid);

/// Cost (cell units) of a cell path: the sum of its step lengths.
double gridPathCost(const std::vector<Eigen::Vector3i>& cells);

}  // namespace og
