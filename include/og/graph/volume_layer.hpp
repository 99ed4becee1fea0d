#pragma once
// Where a scan saw surfaces, as coarse voxels: stored with the Octree-Graph so that a flying
// agent avoids everything the scan saw, not only what the merge kept as instances
// (docs/planning.md#free-space). The volumetric counterpart of the floor layer.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "og/core/config.hpp"

namespace og {

/// Voxel (x, y, z) covers origin + [x, x+1) × [y, y+1) × [z, z+1) · resolution, stored at
/// (z·ny + y)·nx + x; 1 = a scene point lies in it.
struct VolumeLayer {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double resolution = 0.1;
  Eigen::Vector3i size = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> occupied;

  bool empty() const noexcept { return occupied.empty(); }
  std::size_t index(int x, int y, int z) const noexcept {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(size.y()) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(size.x()) +
           static_cast<std::size_t>(x);
  }
  bool at(int x, int y, int z) const noexcept { return occupied[index(x, y, z)] != 0; }
  std::size_t count() const;
  friend bool operator==(const VolumeLayer&, const VolumeLayer&) = default;
};

/// How the layer is made.
struct VolumeLayerConfig {
  bool enabled = true;
  double resolution = 0.1;  ///< voxel size, metres

  template <class V>
  void fields(V& v) {
    v("enabled", enabled);
    v("resolution", resolution);
  }
  void validate() const;
};

/// The voxels holding at least one finite scene point, over the cloud's bounds. Throws
/// InputError for a cloud without finite points or a layer over 100 million voxels.
VolumeLayer buildVolumeLayer(std::span<const Eigen::Vector3f> points, const VolumeLayerConfig& config = {});

}  // namespace og
