#pragma once
// The free cells of an occupancy grid as aligned power-of-two blocks (a quadtree on planar
// grids, an octree in 3D) and A* over them: the multi-resolution search.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "og/planning/grid_search.hpp"
#include "og/planning/occupancy_grid.hpp"

namespace og {

/// Free blocks of a grid and their face adjacency. A block is an aligned square (planar grids)
/// or cube of 2^k cells, all free and inside the grid: the grid's bounding power-of-two cell
/// is split until every part is free, blocked or outside, so open floor is a few large blocks
/// and cells near obstacles stay small.
struct FreeBlocks {
  static constexpr std::uint32_t kNone = 0xffffffffu;
  /// A way from one block into a face-adjacent one: `exit` in this block and `entry` in `to`
  /// are face-adjacent cells, the pair nearest the middle of the face the two blocks share.
  struct Link {
    std::uint32_t to = kNone;
    Eigen::Vector3i exit, entry;
  };

  bool planar = true;
  Eigen::Vector3i grid_size = Eigen::Vector3i::Zero();
  std::vector<Eigen::Vector3i> lo;      ///< each block's lowest cell
  std::vector<int> side;                ///< each block's side in cells
  std::vector<std::uint32_t> block_of;  ///< per grid cell: its block, kNone when blocked
  std::vector<std::uint32_t> first;     ///< block b's links are links[first[b] .. first[b + 1])
  std::vector<Link> links;

  std::size_t size() const noexcept { return side.size(); }
  /// The cell at the middle of block b (its own lowest cell for a single cell).
  Eigen::Vector3i middle(std::uint32_t b) const;
  /// The block holding a cell, kNone when it is blocked or outside.
  std::uint32_t blockAt(const Eigen::Vector3i& c) const;
};

/// The free blocks of `grid`.
FreeBlocks buildFreeBlocks(const OccupancyGrid& grid);

/// Search memory of searchFreeBlocks (stamped, so a search does not clear it); one per thread.
struct FreeBlockWorkspace {
  std::vector<double> g;
  std::vector<std::uint32_t> parent, stamp;
  std::vector<std::uint8_t> closed;
  std::uint32_t generation = 0;
};

/// A* over the blocks from the block of `start` to that of `goal`. A block is entered at its
/// link's entry cell and left from its middle (the start's block from the start), so the cost
/// of a step is |from − exit| + 1 + |entry − middle| in cells, and the Euclidean distance to
/// the goal is a consistent heuristic. The path's cells are waypoints whose straight segments
/// are free (each lies in one block, which is convex and free, or is one face step): start, then
/// per block crossed its link's exit and entry cells and, but for the goal's block, its middle,
/// then goal. Not the grid's shortest path: line-of-sight shortening (shortenPath) brings it
/// close. `expanded` counts blocks. nullopt when start or goal is not free or no path joins them.
std::optional<GridPath> searchFreeBlocks(const FreeBlocks& blocks, const Eigen::Vector3i& start,
                                         const Eigen::Vector3i& goal, FreeBlockWorkspace& workspace);

}  // namespace og
