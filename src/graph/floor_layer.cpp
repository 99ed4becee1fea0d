#include "og/graph/floor_layer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "og/core/error.hpp"

namespace og {

void FloorLayerConfig::validate() const {
  configCheck(std::isfinite(resolution) && resolution >= 0.005 && resolution <= 1.0,
              "floor_layer.resolution must be in [0.005, 1] m");
  configCheck(below >= 0 && above >= 0, "floor_layer.below and .above must be >= 0");
  configCheck(max_height > above, "floor_layer.max_height must be > floor_layer.above");
  configCheck(camera_radius >= 0, "floor_layer.camera_radius must be >= 0");
  configCheck(max_camera_height > 0, "floor_layer.max_camera_height must be > 0");
  configCheck(!floor_z || std::isfinite(*floor_z), "floor_layer.floor_z must be finite");
  configCheck(depth_frame_step >= 1 && depth_pixel_step >= 1,
              "floor_layer.depth_frame_step and .depth_pixel_step must be >= 1");
  configCheck(std::isfinite(depth_max_range) && depth_max_range > 0,
              "floor_layer.depth_max_range must be > 0");
}

std::optional<std::size_t> FloorLayer::cellAt(double x, double y) const {
  const double u = std::floor((x - origin.x()) / resolution);
  const double v = std::floor((y - origin.y()) / resolution);
  if (!(u >= 0 && v >= 0 && u < width && v < height)) return std::nullopt;
  return static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u);
}

std::size_t FloorLayer::count(FloorCell state) const {
  return static_cast<std::size_t>(std::count(cells.begin(), cells.end(), state));
}

FloorLayer buildFloorLayer(std::span<const Eigen::Vector3f> points,
                           std::span<const Eigen::Vector3d> camera_positions,
                           const FloorLayerConfig& config) {
  config.validate();
  FloorLayer layer;
  layer.resolution = config.resolution;
  const std::optional<double> floor = config.floor_z ? config.floor_z : estimateFloorHeight(points);
  if (!floor) throw InputError("the scene cloud has no finite points to find the floor in");
  layer.floor_z = *floor;

  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (const auto& p : points)
    if (p.allFinite()) {
      lo = lo.cwiseMin(p.head<2>().cast<double>());
      hi = hi.cwiseMax(p.head<2>().cast<double>());
    }
  std::vector<Eigen::Vector2d> cameras;
  for (const auto& c : camera_positions) {
    const double h = c.z() - layer.floor_z;
    if (!c.allFinite() || h < 0 || h > config.max_camera_height) continue;
    cameras.push_back(c.head<2>());
    lo = lo.cwiseMin(c.head<2>() - Eigen::Vector2d::Constant(config.camera_radius));
    hi = hi.cwiseMax(c.head<2>() + Eigen::Vector2d::Constant(config.camera_radius));
  }
  const double r = config.resolution;
  const double nx = std::floor((hi.x() - lo.x()) / r) + 1, ny = std::floor((hi.y() - lo.y()) / r) + 1;
  if (!(nx * ny <= 50e6))
    throw InputError(fmt::format("a floor layer of {:.0f} x {:.0f} cells at {} m is too large; "
                                 "use a coarser floor_layer.resolution", nx, ny, r));
  layer.origin = lo;
  layer.width = static_cast<int>(nx);
  layer.height = static_cast<int>(ny);
  layer.cells.assign(static_cast<std::size_t>(layer.width) * static_cast<std::size_t>(layer.height),
                     FloorCell::Unknown);

  // Ground the camera travelled over, then observed floor on top of it.
  const int reach = static_cast<int>(std::ceil(config.camera_radius / r));
  const double r2 = config.camera_radius * config.camera_radius;
  for (const Eigen::Vector2d& c : cameras) {
    const int cx = static_cast<int>(std::floor((c.x() - lo.x()) / r));
    const int cy = static_cast<int>(std::floor((c.y() - lo.y()) / r));
    for (int y = std::max(0, cy - reach); y <= std::min(layer.height - 1, cy + reach); ++y)
      for (int x = std::max(0, cx - reach); x <= std::min(layer.width - 1, cx + reach); ++x) {
        const Eigen::Vector2d centre = lo + Eigen::Vector2d(x + 0.5, y + 0.5) * r;
        if ((centre - c).squaredNorm() <= r2 || (x == cx && y == cy))
          layer.cells[static_cast<std::size_t>(y) * layer.width + x] = FloorCell::Traversed;
      }
  }
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const double h = double(p.z()) - layer.floor_z;
    if (h < -config.below || h > config.max_height) continue;
    const auto cell = layer.cellAt(p.x(), p.y());
    if (!cell) continue;
    FloorCell& c = layer.cells[*cell];
    if (h >= config.above) c = FloorCell::Occupied;
    else if (c != FloorCell::Occupied) c = FloorCell::Observed;
  }
  return layer;
}

void observeFloorInDepth(FloorLayer& layer, const DepthImage& depth, const Intrinsics& K,
                         const Pose& camera_to_world, const FloorLayerConfig& config) {
  if (layer.empty() || depth.empty() || !K.valid() || !camera_to_world.isFinite()) return;
  const int step = std::max(1, config.depth_pixel_step);
  for (int v = step / 2; v < depth.height(); v += step)
    for (int u = step / 2; u < depth.width(); u += step) {
      const double z = depth(u, v);
      if (!(z > 0) || z > config.depth_max_range) continue;
      const Eigen::Vector3d p = camera_to_world.toWorld(K.unproject(u, v, z));
      const double h = p.z() - layer.floor_z;
      if (!(h >= -config.below && h < config.above)) continue;
      const auto cell = layer.cellAt(p.x(), p.y());
      if (cell && layer.cells[*cell] != FloorCell::Occupied) layer.cells[*cell] = FloorCell::Observed;
    }
}

ColorImage floorLayerImage(const FloorLayer& layer, int scale) {
  scale = std::max(1, scale);
  ColorImage img(std::max(1, layer.width) * scale, std::max(1, layer.height) * scale);
  for (int y = 0; y < layer.height; ++y)
    for (int x = 0; x < layer.width; ++x) {
      Rgb8 c{0, 0, 0};
      switch (layer.at(x, y)) {
        case FloorCell::Observed: c = {170, 225, 160}; break;
        case FloorCell::Traversed: c = {70, 120, 230}; break;
        case FloorCell::Occupied: c = {210, 40, 40}; break;
        case FloorCell::Unknown: break;
      }
      for (int dy = 0; dy < scale; ++dy)
        for (int dx = 0; dx < scale; ++dx) img(x * scale + dx, (layer.height - 1 - y) * scale + dy) = c;
    }
  return img;
}

}  // namespace og
