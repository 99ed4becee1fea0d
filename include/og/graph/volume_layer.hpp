#pragma once
// Where a scan saw surfaces, as coarse voxels: stored with the Octree-Graph so that a flying
// agent avoids everything the scan saw, not only what the merge kept as instances
// (docs/planning.md#free-space). The volumetric counterpart of the floor layer.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "og/core/camera.hpp"
#include "og/core/config.hpp"
#include "og/core/image.hpp"
#include "og/core/pose.hpp"

namespace og {

/// Voxel (x, y, z) covers origin + [x, x+1) × [y, y+1) × [z, z+1) · resolution, stored at
/// (z·ny + y)·nx + x. `occupied`: a scene point lies in it; `observed_free`: a depth ray
/// crossed it and no scene point lies in it; neither: unknown.
struct VolumeLayer {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double resolution = 0.1;
  Eigen::Vector3i size = Eigen::Vector3i::Zero();
  std::vector<std::uint8_t> occupied;
  std::vector<std::uint8_t> observed_free;  ///< empty when no frame was carved

  bool empty() const noexcept { return occupied.empty(); }
  bool carved() const noexcept { return !observed_free.empty(); }
  /// Known free: carved by a ray (always false when the layer was not carved).
  bool freeAt(int x, int y, int z) const noexcept { return carved() && observed_free[index(x, y, z)] != 0; }
  std::size_t index(int x, int y, int z) const noexcept {
    return (static_cast<std::size_t>(z) * static_cast<std::size_t>(size.y()) + static_cast<std::size_t>(y)) *
               static_cast<std::size_t>(size.x()) +
           static_cast<std::size_t>(x);
  }
  bool at(int x, int y, int z) const noexcept { return occupied[index(x, y, z)] != 0; }
  std::size_t count() const;
  std::size_t freeCount() const;
  friend bool operator==(const VolumeLayer&, const VolumeLayer&) = default;
};

/// How the layer is made.
struct VolumeLayerConfig {
  bool enabled = true;
  double resolution = 0.1;  ///< voxel size, metres
  bool carve = true;        ///< mark the voxels depth rays cross as observed free
  int frame_step = 4;       ///< carve every this many (strided) frames
  int pixel_step = 8;       ///< … from every this many pixels in x and y
  double max_range = 6.0;   ///< depth beyond this (metres) is not carved

  template <class V>
  void fields(V& v) {
    v("enabled", enabled);
    v("resolution", resolution);
    v("carve", carve);
    v("frame_step", frame_step);
    v("pixel_step", pixel_step);
    v("max_range", max_range);
  }
  void validate() const;
};

/// The voxels holding at least one finite scene point, over the cloud's bounds. Throws
/// InputError for a cloud without finite points or a layer over 100 million voxels.
VolumeLayer buildVolumeLayer(std::span<const Eigen::Vector3f> points, const VolumeLayerConfig& config = {});

/// Carves one depth frame (metres, 0 = none; `K` its intrinsics, `camera_to_world` its pose):
/// every `pixel_step`-th pixel's ray from the camera to its depth point marks the voxels it
/// crosses before the point's own as observed free, unless occupied (OctoMap-style, without
/// probabilities: a scene point always wins). Rays are clipped to the layer; depths beyond
/// `max_range` are skipped.
void carveVolumeLayer(VolumeLayer& layer, const DepthImage& depth, const Intrinsics& K, const Pose& camera_to_world,
                      int pixel_step = 8, double max_range = 6.0);

}  // namespace og
