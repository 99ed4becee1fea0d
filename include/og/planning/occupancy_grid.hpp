#pragma once
// A planar (2D) or volumetric (3D) grid of blocked / free cells, and the geometry on it.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace og {

/// Grid cells are cubes (squares when planar) of side `resolution`: cell (x, y, z) covers
/// origin + [x, x+1) × [y, y+1) × [z, z+1) · resolution, stored at (z·ny + y)·nx + x.
/// A planar grid has size.z() == 1; its cells are columns, and its points lie at z = plane_z.
/// Outside the grid counts as blocked.
struct OccupancyGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double resolution = 0.05;
  Eigen::Vector3i size = Eigen::Vector3i::Zero();
  bool planar = true;
  double plane_z = 0.0;  ///< height of the points of a planar grid (the floor)
  std::vector<std::uint8_t> blocked;  ///< 1 = not traversable

  /// An all-free grid.
  static OccupancyGrid make(const Eigen::Vector3d& origin, double resolution,
                            const Eigen::Vector3i& size, bool planar, double plane_z = 0.0);

  std::size_t cellCount() const noexcept { return blocked.size(); }
  bool inside(const Eigen::Vector3i& c) const noexcept {
    return c.x() >= 0 && c.y() >= 0 && c.z() >= 0 && c.x() < size.x() && c.y() < size.y() &&
           c.z() < size.z();
  }
  std::size_t index(const Eigen::Vector3i& c) const noexcept {
    return (static_cast<std::size_t>(c.z()) * static_cast<std::size_t>(size.y()) +
            static_cast<std::size_t>(c.y())) *
               static_cast<std::size_t>(size.x()) +
           static_cast<std::size_t>(c.x());
  }
  Eigen::Vector3i cell(std::size_t index) const noexcept;
  /// Inside and not blocked.
  bool free(const Eigen::Vector3i& c) const noexcept { return inside(c) && !blocked[index(c)]; }
  /// The cell containing a world point (may be outside); planar grids ignore z.
  Eigen::Vector3i cellOf(const Eigen::Vector3d& p) const;
  /// Centre of a cell in world coordinates (z = plane_z on a planar grid).
  Eigen::Vector3d centre(const Eigen::Vector3i& c) const;
  std::size_t freeCount() const;
  /// Memory of the cell array (one byte per cell).
  std::size_t bytes() const noexcept { return blocked.size(); }
};

/// Cells whose centre lies within `radius` metres of a blocked cell's centre become blocked
/// (exact Euclidean distance transform).
OccupancyGrid inflate(const OccupancyGrid& grid, double radius);

/// Distance (metres) from each cell centre to the nearest blocked cell centre (+inf when the
/// grid has no blocked cell).
std::vector<float> clearanceMap(const OccupancyGrid& grid);

/// A move by (dx, dy, dz) ∈ {−1, 0, 1}³ from a free cell is allowed when every cell obtained by
/// applying a non-empty subset of its non-zero components is free: no corner cutting, in 2D and
/// in 3D. Hence every allowed move can be split into face-adjacent steps through free cells.
bool moveAllowed(const OccupancyGrid& grid, const Eigen::Vector3i& from, const Eigen::Vector3i& step);

/// Connected parts of the free cells by face adjacency (4-neighbours in 2D, 6 in 3D), which is
/// exactly reachability under moveAllowed: a label per cell (−1 = blocked) and the count.
struct GridComponents {
  std::vector<std::int32_t> label;
  std::int32_t count = 0;
};
GridComponents freeComponents(const OccupancyGrid& grid);

/// True when every cell the segment a → b passes through is free; where it crosses a cell
/// corner or edge exactly, every cell sharing it must be free. Planar grids ignore z.
bool segmentFree(const OccupancyGrid& grid, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// True when every segment of the polyline is free (a single point: its cell is free).
bool pathFree(const OccupancyGrid& grid, const std::vector<Eigen::Vector3d>& path);
/// Where the polyline first enters a cell that is not free, by the same walk as segmentFree
/// (so it is set exactly when pathFree is false for a non-empty path); nullopt when it is free.
std::optional<Eigen::Vector3d> firstBlockedPoint(const OccupancyGrid& grid, const std::vector<Eigen::Vector3d>& path);

}  // namespace og
