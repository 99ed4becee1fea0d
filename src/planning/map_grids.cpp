#include "og/planning/map_grids.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>

#include "og/core/error.hpp"

namespace og {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Grid over [lo, hi] (planar: xy only) at resolution r; InputError beyond max_cells.
OccupancyGrid gridOver(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double r, bool planar,
                       double plane_z, std::size_t max_cells) {
  Eigen::Vector3i size;
  double cells = 1;
  for (int a = 0; a < 3; ++a) {
    const double n = (planar && a == 2) ? 1.0 : std::max(1.0, std::ceil((hi[a] - lo[a]) / r - 1e-9));
    cells *= n;
    size[a] = static_cast<int>(std::min(n, 1e9));
  }
  if (!(cells <= static_cast<double>(max_cells)))
    throw InputError(fmt::format("a planning grid of {:.0f} cells ({} x {} x {} at {} m) exceeds "
                                 "planner.max_cells = {}; use a coarser resolution",
                                 cells, size.x(), size.y(), size.z(), r, max_cells));
  Eigen::Vector3d origin = lo;
  if (planar) origin.z() = plane_z;
  return OccupancyGrid::make(origin, r, size, planar, plane_z);
}

/// Cells k along one axis whose open interval overlaps the open interval (a, b); a degenerate
/// interval on a cell boundary takes the cell of its middle. Clamped to [0, n).
bool cellRange(double a, double b, double origin, double r, int n, int& k0, int& k1) {
  constexpr double kEps = 1e-5;
  const double ua = (a - origin) / r, ub = (b - origin) / r;
  double lo = std::floor(ua + kEps), hi = std::ceil(ub - kEps) - 1;
  if (hi < lo) lo = hi = std::floor(0.5 * (ua + ub));
  if (hi < 0 || lo >= n) return false;
  k0 = static_cast<int>(std::max(lo, 0.0));
  k1 = static_cast<int>(std::min(hi, double(n - 1)));
  return true;
}

/// Marks every cell of `grid` that `box` overlaps (xy only on a planar grid).
void markBox(OccupancyGrid& grid, const Box3f& box, std::vector<std::uint8_t>& mask) {
  int lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  const int dims = grid.planar ? 2 : 3;
  for (int a = 0; a < dims; ++a)
    if (!cellRange(box.min()[a], box.max()[a], grid.origin[a], grid.resolution, grid.size[a], lo[a], hi[a]))
      return;
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) mask[grid.index({x, y, z})] = 1;
}

/// 8-neighbour dilation of a planar mask by one cell.
std::vector<std::uint8_t> dilate(const OccupancyGrid& grid, const std::vector<std::uint8_t>& mask) {
  std::vector<std::uint8_t> out(mask.size(), 0);
  const int nx = grid.size.x(), ny = grid.size.y();
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      if (!mask[grid.index({x, y, 0})]) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i n(x + dx, y + dy, 0);
          if (grid.inside(n)) out[grid.index(n)] = 1;
        }
    }
  return out;
}

/// Inflates the obstacles and blocks the unsupported columns.
OccupancyGrid finish(const OccupancyGrid& obstacles, const std::vector<std::uint8_t>* support,
                     double radius) {
  OccupancyGrid grid = inflate(obstacles, radius);
  if (support)
    for (std::size_t i = 0; i < grid.blocked.size(); ++i)
      if (!(*support)[i]) grid.blocked[i] = 1;
  return grid;
}

/// The densest 2 cm slab of heights within 0.5 m above the 1st percentile: the median of its
/// points (the floor of an indoor scan, robust to points below it and to tilt).
double cloudFloorHeight(std::vector<double> z) {
  const auto k = static_cast<std::ptrdiff_t>(static_cast<double>(z.size() - 1) * 0.01);
  std::nth_element(z.begin(), z.begin() + k, z.end());
  const double low = z[static_cast<std::size_t>(k)];
  constexpr double kSlab = 0.02;
  constexpr int kBins = 25;
  std::array<std::size_t, kBins> count{};
  for (double v : z)
    if (v >= low && v < low + kSlab * kBins) ++count[static_cast<std::size_t>(std::min(kBins - 1, int((v - low) / kSlab)))];
  const int best = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  std::vector<double> slab;
  for (double v : z)
    if (v >= low + best * kSlab && v < low + (best + 1) * kSlab) slab.push_back(v);
  std::nth_element(slab.begin(), slab.begin() + static_cast<std::ptrdiff_t>(slab.size() / 2), slab.end());
  return slab[slab.size() / 2];
}

}  // namespace

bool isFloorLabel(const std::string& label, const PlannerConfig& config) {
  const std::string l = lower(label);
  for (const auto& f : config.floor_labels)
    if (lower(f) == l) return true;
  return false;
}

double graphFloorHeight(const OctreeGraph& graph, const PlannerConfig& config) {
  if (config.floor_z) return *config.floor_z;
  std::vector<double> z;
  for (const GraphNode& node : graph.nodes) {
    if (!isFloorLabel(node.label, config)) continue;
    for (const Box3f& b : node.octree.leafBoxes()) z.push_back(0.5 * (double(b.min().z()) + b.max().z()));
  }
  if (!z.empty()) {
    std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
    return z[z.size() / 2];
  }
  const Box3f bounds = graph.bounds();
  return bounds.isEmpty() ? 0.0 : double(bounds.min().z());
}

MapGrid graphGrid(const OctreeGraph& graph, const PlannerConfig& config) {
  config.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const Box3f bounds = graph.bounds();
  if (graph.nodes.empty() || bounds.isEmpty()) throw InputError("the graph has no nodes to plan on");
  MapGrid out;
  const bool ground = config.agentKind() == AgentKind::Ground;
  out.floor_z = ground ? graphFloorHeight(graph, config) : double(bounds.min().z());
  const Eigen::Vector3d m = Eigen::Vector3d::Constant(config.margin);
  const Eigen::Vector3d lo = bounds.min().cast<double>() - m, hi = bounds.max().cast<double>() + m;
  out.obstacles = gridOver(lo, hi, config.resolution, ground, out.floor_z, config.max_cells);
  OccupancyGrid& obstacles = out.obstacles;

  if (!ground) {
    for (const GraphNode& node : graph.nodes)
      for (const Box3f& leaf : node.octree.leafBoxes()) markBox(obstacles, leaf, obstacles.blocked);
    out.grid = finish(obstacles, nullptr, config.agent_radius);
    out.build_seconds = secondsSince(t0);
    return out;
  }

  const double band_lo = out.floor_z + config.min_height, band_hi = out.floor_z + config.max_height;
  std::vector<std::uint8_t> support(obstacles.cellCount(), 0);
  bool any_floor = false;
  for (const GraphNode& node : graph.nodes) {
    const bool floor = isFloorLabel(node.label, config);
    any_floor = any_floor || (floor && !node.octree.empty());
    for (const Box3f& leaf : node.octree.leafBoxes()) {
      if (floor) {
        markBox(obstacles, leaf, support);
      } else if (leaf.max().z() > band_lo && leaf.min().z() < band_hi) {
        markBox(obstacles, leaf, obstacles.blocked);
      }
    }
  }
  if (config.floor_support) {
    if (any_floor) {
      support = dilate(obstacles, support);
    } else {  // no floor in the map: the footprint of its bounds
      for (std::size_t i = 0; i < support.size(); ++i) {
        const Eigen::Vector3d c = obstacles.centre(obstacles.cell(i));
        support[i] = c.x() >= bounds.min().x() && c.x() <= bounds.max().x() &&
                     c.y() >= bounds.min().y() && c.y() <= bounds.max().y();
      }
    }
  }
  out.grid = finish(obstacles, config.floor_support ? &support : nullptr, config.agent_radius);
  out.build_seconds = secondsSince(t0);
  return out;
}

MapGrid cloudGrid(std::span<const Eigen::Vector3f> points, const PlannerConfig& config, double voxel) {
  config.validate();
  if (!(std::isfinite(voxel) && voxel >= 0.005 && voxel <= 2.0))
    throw InputError(fmt::format("the point-cloud voxel size must be in [0.005, 2] m (got {})", voxel));
  const auto t0 = std::chrono::steady_clock::now();
  Box3f bounds;
  std::vector<double> z;
  z.reserve(points.size());
  for (const auto& p : points)
    if (p.allFinite()) {
      bounds.extend(p);
      z.push_back(p.z());
    }
  if (z.empty()) throw InputError("the point cloud has no finite points to plan on");
  MapGrid out;
  const bool ground = config.agentKind() == AgentKind::Ground;
  if (config.floor_z) {
    out.floor_z = *config.floor_z;
  } else {
    out.floor_z = ground ? cloudFloorHeight(z) : double(bounds.min().z());
  }
  const Eigen::Vector3d m = Eigen::Vector3d::Constant(config.margin);
  const Eigen::Vector3d lo = bounds.min().cast<double>() - m, hi = bounds.max().cast<double>() + m;
  out.obstacles = gridOver(lo, hi, voxel, ground, out.floor_z, config.max_cells);
  OccupancyGrid& obstacles = out.obstacles;
  std::vector<std::uint8_t> support(ground ? obstacles.cellCount() : 0, 0);
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3i c = obstacles.cellOf(p.cast<double>());
    if (!obstacles.inside(c)) continue;
    const std::size_t i = obstacles.index(c);
    if (!ground) {
      obstacles.blocked[i] = 1;
      continue;
    }
    const double h = double(p.z()) - out.floor_z;
    if (h >= config.min_height && h <= config.max_height) obstacles.blocked[i] = 1;
    if (h >= -config.cloud_floor_tolerance && h < config.min_height) support[i] = 1;
  }
  if (ground && config.floor_support) support = dilate(obstacles, support);
  out.grid = finish(obstacles, ground && config.floor_support ? &support : nullptr, config.agent_radius);
  out.build_seconds = secondsSince(t0);
  return out;
}

std::size_t graphOccupancyBytes(const OctreeGraph& graph) {
  std::size_t bytes = 0;
  for (const GraphNode& node : graph.nodes) bytes += node.octree.encodedSize();
  return bytes;
}

}  // namespace og
