#pragma once
// A planned path on disk, for viewers.
#include <Eigen/Core>
#include <filesystem>
#include <span>

namespace og {

/// Writes the waypoints as an ASCII PLY polyline (vertices, consecutive ones joined by edges),
/// atomically.
void writePathPly(const std::filesystem::path& file, std::span<const Eigen::Vector3d> waypoints);

}  // namespace og
