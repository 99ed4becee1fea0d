#pragma once
// A planned path on disk, for viewers.
#include <Eigen/Core>
#include <filesystem>
#include <span>

#include "og/core/image.hpp"
#include "og/planning/occupancy_grid.hpp"

namespace og {

/// A top-down picture of a planar planning grid, one pixel per cell (`scale` × `scale`), north
/// (+y) up: free cells white, blocked grey, the path red, its start green and its end blue.
/// Throws InputError for a 3D grid.
ColorImage planarGridImage(const OccupancyGrid& grid, std::span<const Eigen::Vector3d> path = {},
                           int scale = 4);

/// Writes the waypoints as an ASCII PLY polyline (vertices, consecutive ones joined by edges),
/// atomically.
void writePathPly(const std::filesystem::path& file, std::span<const Eigen::Vector3d> waypoints);

}  // namespace og
