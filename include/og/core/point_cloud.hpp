#pragma once
// Point clouds with optional colours and normals.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <vector>

#include "og/core/image.hpp"

namespace og {

using Box3f = Eigen::AlignedBox3f;

/// Points with optional per-point colours and normals (each empty or of the same length).
struct PointCloud {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Rgb8> colors;
  std::vector<Eigen::Vector3f> normals;

  std::size_t size() const noexcept { return positions.size(); }
  bool empty() const noexcept { return positions.empty(); }
  bool hasColors() const noexcept { return !colors.empty(); }
  bool hasNormals() const noexcept { return !normals.empty(); }
  /// Axis-aligned bounds (an empty box for an empty cloud).
  Box3f bounds() const;
  /// True when the optional arrays are empty or match positions and every position is finite.
  bool isConsistent() const;
};

/// Points on the six faces of `box`, on a grid about `spacing` apart along each edge (corners
/// included; at least one step per axis, so a flat box gives its two faces). Synthetic object
/// surfaces for graphs built from boxes.
std::vector<Eigen::Vector3f> boxSurfacePoints(const Box3f& box, float spacing);

/// The height of the dominant low horizontal surface of a cloud: the median of the densest
/// 2 cm slab of heights within 0.5 m above the 1st percentile (robust to points below the
/// floor and to tilt). Non-finite points are skipped; nullopt for a cloud without finite points.
std::optional<double> estimateFloorHeight(std::span<const Eigen::Vector3f> points);

}  // namespace og
