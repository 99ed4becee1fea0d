#include "og/graph/volume_layer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "og/core/error.hpp"

namespace og {

void VolumeLayerConfig::validate() const {
  configCheck(std::isfinite(resolution) && resolution >= 0.02 && resolution <= 1.0,
              "volume_layer.resolution must be in [0.02, 1] m");
  configCheck(frame_step >= 1 && frame_step <= 10000, "volume_layer.frame_step must be in [1, 10000]");
  configCheck(pixel_step >= 1 && pixel_step <= 1000, "volume_layer.pixel_step must be in [1, 1000]");
  configCheck(std::isfinite(max_range) && max_range > 0, "volume_layer.max_range must be > 0");
}

std::size_t VolumeLayer::freeCount() const {
  return static_cast<std::size_t>(std::count(observed_free.begin(), observed_free.end(), std::uint8_t{1}));
}

void carveVolumeLayer(VolumeLayer& layer, const DepthImage& depth, const Intrinsics& K, const Pose& camera_to_world,
                      int pixel_step, double max_range) {
  if (layer.empty() || depth.empty() || !K.valid() || pixel_step < 1) return;
  if (!camera_to_world.matrix.allFinite()) return;
  if (!layer.carved()) layer.observed_free.assign(layer.occupied.size(), 0);
  const Eigen::Vector3d lo = layer.origin;
  const Eigen::Vector3d hi = layer.origin + layer.size.cast<double>() * layer.resolution;
  const Eigen::Vector3d o = camera_to_world.translation();
  const double r = layer.resolution;
  for (int v = pixel_step / 2; v < depth.height(); v += pixel_step)
    for (int u = pixel_step / 2; u < depth.width(); u += pixel_step) {
      const double z = depth(u, v);
      if (!(z > 0) || z > max_range) continue;
      const Eigen::Vector3d end = camera_to_world.toWorld(K.unproject(u, v, z));
      const Eigen::Vector3d dir = end - o;
      // Clip the segment o + t·dir, t in [0, 1], to the layer's box (slab test).
      double t0 = 0.0, t1 = 1.0;
      for (int a = 0; a < 3 && t0 <= t1; ++a) {
        if (std::abs(dir[a]) < 1e-12) {
          if (o[a] < lo[a] || o[a] >= hi[a]) t1 = -1.0;
          continue;
        }
        double ta = (lo[a] - o[a]) / dir[a], tb = (hi[a] - o[a]) / dir[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 > t1) continue;
      // Amanatides–Woo traversal from the entry point; the end point's voxel is not carved.
      const Eigen::Vector3d start = o + dir * t0;
      Eigen::Vector3i c, step, last;
      Eigen::Vector3d t_max, t_delta;
      for (int a = 0; a < 3; ++a) {
        c[a] = std::clamp(static_cast<int>(std::floor((start[a] - lo[a]) / r)), 0, layer.size[a] - 1);
        last[a] = static_cast<int>(std::floor((end[a] - lo[a]) / r));
        step[a] = dir[a] > 0 ? 1 : (dir[a] < 0 ? -1 : 0);
        const double boundary = lo[a] + (c[a] + (step[a] > 0 ? 1 : 0)) * r;
        t_max[a] = step[a] ? (boundary - o[a]) / dir[a] : INFINITY;
        t_delta[a] = step[a] ? r / std::abs(dir[a]) : INFINITY;
      }
      while (true) {
        if (c == last) break;
        const std::size_t i = layer.index(c.x(), c.y(), c.z());
        if (!layer.occupied[i]) layer.observed_free[i] = 1;
        int a = 0;
        if (t_max[1] < t_max[a]) a = 1;
        if (t_max[2] < t_max[a]) a = 2;
        if (t_max[a] > t1) break;  // left the clipped segment
        c[a] += step[a];
        if (c[a] < 0 || c[a] >= layer.size[a]) break;
        t_max[a] += t_delta[a];
      }
    }
}

std::size_t VolumeLayer::count() const {
  return static_cast<std::size_t>(std::count(occupied.begin(), occupied.end(), std::uint8_t{1}));
}

VolumeLayer buildVolumeLayer(std::span<const Eigen::Vector3f> points, const VolumeLayerConfig& config) {
  config.validate();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& p : points)
    if (p.allFinite()) {
      lo = lo.cwiseMin(p.cast<double>());
      hi = hi.cwiseMax(p.cast<double>());
    }
  if (!lo.allFinite()) throw InputError("the scene cloud has no finite points for the volume layer");
  VolumeLayer layer;
  layer.resolution = config.resolution;
  layer.origin = lo;
  const Eigen::Vector3d n = ((hi - lo) / config.resolution).array().floor() + 1.0;
  if (!(n.prod() <= 100e6))
    throw InputError(fmt::format("a volume layer of {:.0f} x {:.0f} x {:.0f} voxels at {} m is too large; use a "
                                 "coarser volume_layer.resolution",
                                 n.x(), n.y(), n.z(), config.resolution));
  layer.size = n.cast<int>();
  layer.occupied.assign(static_cast<std::size_t>(n.prod()), 0);
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3i c = ((p.cast<double>() - lo) / config.resolution).array().floor().cast<int>();
    layer.occupied[layer.index(std::min(c.x(), layer.size.x() - 1), std::min(c.y(), layer.size.y() - 1),
                               std::min(c.z(), layer.size.z() - 1))] = 1;
  }
  return layer;
}

}  // namespace og
