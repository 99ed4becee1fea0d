#pragma once
// Walkable floor as a 2D occupancy grid, from a generated scene or from a labelled point cloud.
#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

#include "og/core/config.hpp"
#include "og/synth/labelled_cloud.hpp"
#include "og/synth/scene.hpp"

namespace og {

/// A floor grid: cell (ix, iy) covers [origin + (ix, iy)·resolution, … + resolution), row-major
/// at iy·width + ix; 1 = free floor (walkable), 0 = obstacle, wall or outside.
struct FloorGrid {
  Eigen::Vector2d origin{0.0, 0.0};
  double resolution = 0.05;
  int width = 0, height = 0;
  double floor_z = 0.0;  ///< height of the floor plane
  std::vector<std::uint8_t> cells;

  bool inside(int ix, int iy) const { return ix >= 0 && iy >= 0 && ix < width && iy < height; }
  bool free(int ix, int iy) const { return inside(ix, iy) && cells[index(ix, iy)] != 0; }
  std::size_t index(int ix, int iy) const {
    return static_cast<std::size_t>(iy) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(ix);
  }
  Eigen::Vector2d center(int ix, int iy) const {
    return origin + resolution * Eigen::Vector2d(ix + 0.5, iy + 0.5);
  }
  /// The cell containing a world point (may be outside the grid).
  std::pair<int, int> cellOf(const Eigen::Vector2d& p) const;
  std::size_t freeCount() const;
};

/// What counts as an obstacle for a ground agent, and the voxel size of the drone's ground truth.
struct FreeSpaceConfig {
  double resolution = 0.05;  ///< cell size, metres
  double min_height = 0.05;  ///< parts entirely below this height above the floor are walkable
  double max_height = 1.9;   ///< parts entirely above this height do not block
  double volume_resolution = 0.1;  ///< voxel size of the free volume (drone), metres

  template <class V>
  void fields(V& v) {
    v("resolution", resolution);
    v("min_height", min_height);
    v("max_height", max_height);
    v("volume_resolution", volume_resolution);
  }
  void validate() const {
    configCheck(resolution > 0.005 && resolution <= 1.0, "free_space.resolution must be in (0.005, 1]");
    configCheck(min_height >= 0 && max_height > min_height, "free_space heights must satisfy 0 <= min < max");
    configCheck(volume_resolution >= 0.02 && volume_resolution <= 1.0,
                "free_space.volume_resolution must be in [0.02, 1]");
  }
};

/// Free space for a flying agent: voxel (ix, iy, iz) covers origin + [ix, ix+1) × [iy, iy+1) ×
/// [iz, iz+1) · resolution, stored at (iz·ny + iy)·nx + ix; 1 = free (inside the rooms, no
/// surface in it), 0 = occupied or outside.
struct FreeVolume {
  Eigen::Vector3d origin{0.0, 0.0, 0.0};
  double resolution = 0.1;
  Eigen::Vector3i size{0, 0, 0};
  std::vector<std::uint8_t> cells;

  bool inside(int x, int y, int z) const {
    return x >= 0 && y >= 0 && z >= 0 && x < size.x() && y < size.y() && z < size.z();
  }
  std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(size.y()) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(size.x()) +
           static_cast<std::size_t>(x);
  }
  std::size_t freeCount() const;
};

/// Free volume of a scene: the rooms' interiors (and doorways between rooms) from the floor to
/// the ceiling, minus every voxel that a part of any object (walls, ceilings, lintels included)
/// overlaps.
FreeVolume sceneFreeVolume(const Scene& scene, const FreeSpaceConfig& config = {});

/// Free volume of a labelled cloud: the room's columns (all but those reached from the grid's
/// edge through columns holding no point) from min_height above the floor (`floor_z`:
/// cloudFreeSpace's) to the ceiling (median height of ceiling points, class 41, else the 99th
/// percentile of z), minus every voxel holding a point that is neither floor nor ceiling.
FreeVolume cloudFreeVolume(const LabelledCloud& cloud, double floor_z, const FreeSpaceConfig& config = {});

/// {"origin":[x,y,z], "resolution":r, "size":[nx,ny,nz], "runs":[…]}: the cells run-length
/// encoded, alternating runs of 0 and 1 starting with 0 (a first run may be empty).
nlohmann::json toJson(const FreeVolume& volume);

/// Free floor of a scene: room interiors and doorways minus every cell touched by a part of a
/// non-structure object that reaches into [min_height, max_height].
FloorGrid sceneFreeSpace(const Scene& scene, const FreeSpaceConfig& config = {});

/// Free floor of a labelled cloud (class 3 = floor): floor height = median floor-point height
/// (2nd percentile of z when no point is labelled floor); free = cells with a floor point and no
/// other point in the height band (both dilated by one cell), largest connected part only.
FloorGrid cloudFreeSpace(const LabelledCloud& cloud, const FreeSpaceConfig& config = {});

/// Euclidean distance (metres) from each cell centre to the nearest non-free cell centre.
std::vector<float> clearance(const FloorGrid& grid);

/// 4-connected components of the cells with clearance ≥ radius: a label per cell (−1 = not in
/// any) and the component count.
std::pair<std::vector<int>, int> freeComponents(const FloorGrid& grid,
                                                const std::vector<float>& clearance,
                                                double radius);

/// {"origin":[x,y], "resolution":r, "width":W, "height":H, "floor_z":z, "cells":[W·H 0/1]}.
nlohmann::json toJson(const FloorGrid& grid);

}  // namespace og
