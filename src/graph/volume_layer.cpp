#include "og/graph/volume_layer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "og/core/error.hpp"

namespace og {

void VolumeLayerConfig::validate() const {
  configCheck(std::isfinite(resolution) && resolution >= 0.02 && resolution <= 1.0,
              "volume_layer.resolution must be in [0.02, 1] m");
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
