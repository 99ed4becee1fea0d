#include "og/planning/map_grids.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>

#include "og/core/error.hpp"
#include "og/graph/floor_layer.hpp"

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

/// 8-neighbour erosion of a planar mask by one cell (cells outside the grid count as set).
std::vector<std::uint8_t> erode(const OccupancyGrid& grid, const std::vector<std::uint8_t>& mask) {
  std::vector<std::uint8_t> out(mask.size(), 0);
  const int nx = grid.size.x(), ny = grid.size.y();
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      bool all = true;
      for (int dy = -1; dy <= 1 && all; ++dy)
        for (int dx = -1; dx <= 1 && all; ++dx) {
          const Eigen::Vector3i n(x + dx, y + dy, 0);
          if (grid.inside(n) && !mask[grid.index(n)]) all = false;
        }
      out[grid.index({x, y, 0})] = all ? 1 : 0;
    }
  return out;
}

/// Closes one-cell seams of a planar mask (dilation, then erosion) without growing its outline;
/// `dilated` is dilate(grid, mask).
std::vector<std::uint8_t> closeSeams(const OccupancyGrid& grid, const std::vector<std::uint8_t>& mask,
                                     const std::vector<std::uint8_t>& dilated) {
  std::vector<std::uint8_t> out = erode(grid, dilated);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] |= mask[i];
  return out;
}

/// Blocks the unsupported columns of an inflated grid.
OccupancyGrid blockUnsupported(OccupancyGrid grid, const std::vector<std::uint8_t>& support) {
  for (std::size_t i = 0; i < grid.blocked.size(); ++i)
    if (!support[i]) grid.blocked[i] = 1;
  return grid;
}

/// Blocks the unsupported columns of the inflated grid; `known` (the support before the
/// unknown-floor policy, when kept) gives out.known from the same inflation, and the inflated
/// grid itself is out.open when the config reaches unseen endpoints.
void finish(MapGrid& out, OccupancyGrid inflated, const std::vector<std::uint8_t>* support,
            const std::optional<std::vector<std::uint8_t>>& known, const PlannerConfig& config) {
  if (support && known) out.known = blockUnsupported(inflated, *known);
  if (support && config.reach_unseen_endpoints) out.open = inflated;
  out.grid = support ? blockUnsupported(std::move(inflated), *support) : std::move(inflated);
}

/// Whether a ground grid with floor support also gets its known-floor-only twin.
bool wantsKnownGrid(const PlannerConfig& config) {
  return config.prefer_known_floor && config.unknown_floor != "blocked";
}

/// The unknown-floor policy on a planar support mask: "enclosed" supports the cells that are
/// neither supported nor blocked for the agent (`inflated`: the obstacles grown by its radius)
/// and cannot reach the grid's edge through such cells (4-connected), so sampling gaps in a wall
/// narrower than the agent do not let a room's unseen floor out; cells the agent's centre cannot
/// occupy stay unsupported, as they are blocked either way. "free" supports every cell;
/// "blocked" leaves the mask as it is.
void applyUnknownPolicy(const OccupancyGrid& inflated, std::vector<std::uint8_t>& support,
                        const std::string& policy) {
  if (policy == "blocked") return;
  if (policy == "free") {
    std::fill(support.begin(), support.end(), 1);
    return;
  }
  const int nx = inflated.size.x(), ny = inflated.size.y();
  const auto open = [&](std::size_t i) { return !support[i] && !inflated.blocked[i]; };
  std::vector<std::uint8_t> outside(support.size(), 0);
  std::vector<std::size_t> stack;
  const auto seed = [&](int x, int y) {
    const std::size_t i = inflated.index({x, y, 0});
    if (open(i) && !outside[i]) {
      outside[i] = 1;
      stack.push_back(i);
    }
  };
  for (int x = 0; x < nx; ++x) seed(x, 0), seed(x, ny - 1);
  for (int y = 0; y < ny; ++y) seed(0, y), seed(nx - 1, y);
  while (!stack.empty()) {
    const Eigen::Vector3i c = inflated.cell(stack.back());
    stack.pop_back();
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3i n(c.x() + dx[k], c.y() + dy[k], 0);
      if (inflated.inside(n)) seed(n.x(), n.y());
    }
  }
  for (std::size_t i = 0; i < support.size(); ++i)
    if (open(i) && !outside[i]) support[i] = 1;
}

/// The walkable-floor support of a ground grid from its known floor cells: dilated by one cell
/// to close seams, then the unknown-floor policy; `known` (when the config wants the known-floor
/// grid) gets the known floor with its seams closed.
void finishSupport(const OccupancyGrid& obstacles, const OccupancyGrid& inflated, std::vector<std::uint8_t>& support,
                   std::optional<std::vector<std::uint8_t>>& known, const PlannerConfig& config) {
  std::vector<std::uint8_t> dilated = dilate(obstacles, support);
  if (wantsKnownGrid(config)) known = closeSeams(obstacles, support, dilated);
  support = std::move(dilated);
  applyUnknownPolicy(inflated, support, config.unknown_floor);
}

/// The floor layer on a planar grid: Occupied cells become obstacles, floor cells (Observed,
/// Traversed) support. A grid cell takes the strongest state (Occupied > floor > Unknown) of the
/// layer cell under its centre and of the layer cells whose centres it contains, so neither
/// resolution loses cells.
void markLayer(OccupancyGrid& grid, const FloorLayer& layer, std::vector<std::uint8_t>& support) {
  const auto rank = [](FloorCell s) {
    return s == FloorCell::Occupied ? 2 : s == FloorCell::Unknown ? 0 : 1;
  };
  std::vector<std::uint8_t> state(support.size(), 0);
  for (std::size_t i = 0; i < support.size(); ++i) {
    const Eigen::Vector3d c = grid.centre(grid.cell(i));
    if (const auto k = layer.cellAt(c.x(), c.y())) state[i] = static_cast<std::uint8_t>(rank(layer.cells[*k]));
  }
  for (int y = 0; y < layer.height; ++y)
    for (int x = 0; x < layer.width; ++x) {
      const int r = rank(layer.at(x, y));
      if (r == 0) continue;
      const Eigen::Vector3d p(layer.origin.x() + (x + 0.5) * layer.resolution,
                              layer.origin.y() + (y + 0.5) * layer.resolution, grid.plane_z);
      const Eigen::Vector3i c = grid.cellOf(p);
      if (grid.inside(c)) {
        std::uint8_t& s = state[grid.index(c)];
        s = std::max<std::uint8_t>(s, static_cast<std::uint8_t>(r));
      }
    }
  for (std::size_t i = 0; i < state.size(); ++i) {
    if (state[i] == 2) grid.blocked[i] = 1;
    if (state[i] == 1) support[i] = 1;
  }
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
  if (config.use_floor_layer && graph.floor_layer) return graph.floor_layer->floor_z;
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
  Eigen::Vector3d lo = bounds.min().cast<double>() - m, hi = bounds.max().cast<double>() + m;
  const FloorLayer* layer =
      ground && config.use_floor_layer && graph.floor_layer && !graph.floor_layer->empty()
          ? &*graph.floor_layer
          : nullptr;
  if (layer) {  // the ground the scan covered, beyond the nodes
    lo.head<2>() = lo.head<2>().cwiseMin(layer->origin - m.head<2>());
    hi.head<2>() = hi.head<2>().cwiseMax(
        layer->origin + Eigen::Vector2d(layer->width, layer->height) * layer->resolution + m.head<2>());
  }
  const VolumeLayer* volume =
      !ground && config.use_volume_layer && graph.volume_layer && !graph.volume_layer->empty()
          ? &*graph.volume_layer
          : nullptr;
  if (volume) {  // the space the scan saw, beyond the nodes
    lo = lo.cwiseMin(volume->origin - m);
    hi = hi.cwiseMax(volume->origin + volume->size.cast<double>() * volume->resolution + m);
  }
  out.obstacles = gridOver(lo, hi, config.resolution, ground, out.floor_z, config.max_cells);
  OccupancyGrid& obstacles = out.obstacles;

  if (!ground) {
    // Whether the depth rays saw the voxel under cell i's centre free.
    const auto seenFree = [&](std::size_t i) {
      const Eigen::Vector3i v =
          ((obstacles.centre(obstacles.cell(i)) - volume->origin) / volume->resolution).array().floor().cast<int>();
      const bool inside = (v.array() >= 0).all() && (v.array() < volume->size.array()).all();
      return inside && volume->freeAt(v.x(), v.y(), v.z());
    };
    const bool clear = volume && volume->carved() && config.seen_free_clears_leaves;
    std::vector<std::uint8_t> leaves(clear ? obstacles.cellCount() : 0, 0);
    for (const GraphNode& node : graph.nodes)
      for (const Box3f& leaf : node.octree.leafBoxes()) markBox(obstacles, leaf, clear ? leaves : obstacles.blocked);
    for (std::size_t i = 0; i < leaves.size(); ++i)
      if (leaves[i] && !seenFree(i)) obstacles.blocked[i] = 1;
    if (volume) {
      for (int z = 0; z < volume->size.z(); ++z)
        for (int y = 0; y < volume->size.y(); ++y)
          for (int x = 0; x < volume->size.x(); ++x) {
            if (!volume->at(x, y, z)) continue;
            const Eigen::Vector3d a = volume->origin + volume->resolution * Eigen::Vector3d(x, y, z);
            markBox(obstacles, Box3f(a.cast<float>(), (a + Eigen::Vector3d::Constant(volume->resolution)).cast<float>()),
                    obstacles.blocked);
          }
      // Unobserved space: a cell whose centre no depth ray saw free (inside the layer or not).
      if (volume->carved() && config.unknown_volume == "blocked")
        for (std::size_t i = 0; i < obstacles.cellCount(); ++i)
          if (!seenFree(i)) obstacles.blocked[i] = 1;
    }
    finish(out, inflate(obstacles, config.agent_radius), nullptr, std::nullopt, config);
    out.build_seconds = secondsSince(t0);
    return out;
  }

  const double band_lo = out.floor_z + config.min_height, band_hi = out.floor_z + config.max_height;
  std::vector<std::uint8_t> support(obstacles.cellCount(), 0);
  std::optional<std::vector<std::uint8_t>> known;  // support of the known-floor grid
  bool any_floor = false;
  if (layer) {
    // The layer is made from the same scene points as the octrees, cell by cell; an octree leaf
    // box only over-approximates its points, so the layer alone gives obstacles and floor.
    markLayer(obstacles, *layer, support);
  } else {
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
  }
  OccupancyGrid inflated = inflate(obstacles, config.agent_radius);
  if (config.floor_support) {
    if (any_floor || layer) {
      finishSupport(obstacles, inflated, support, known, config);
    } else {  // no floor in the map: the footprint of its bounds
      for (std::size_t i = 0; i < support.size(); ++i) {
        const Eigen::Vector3d c = obstacles.centre(obstacles.cell(i));
        support[i] = c.x() >= bounds.min().x() && c.x() <= bounds.max().x() &&
                     c.y() >= bounds.min().y() && c.y() <= bounds.max().y();
      }
    }
  }
  finish(out, std::move(inflated), config.floor_support ? &support : nullptr, known, config);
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
    out.floor_z = ground ? *estimateFloorHeight(points) : double(bounds.min().z());
  }
  const Eigen::Vector3d m = Eigen::Vector3d::Constant(config.margin);
  const Eigen::Vector3d lo = bounds.min().cast<double>() - m, hi = bounds.max().cast<double>() + m;
  out.obstacles = gridOver(lo, hi, voxel, ground, out.floor_z, config.max_cells);
  OccupancyGrid& obstacles = out.obstacles;
  std::vector<std::uint8_t> support(ground ? obstacles.cellCount() : 0, 0);
  std::optional<std::vector<std::uint8_t>> known;  // support of the known-floor grid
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
  OccupancyGrid inflated = inflate(obstacles, config.agent_radius);
  if (ground && config.floor_support) finishSupport(obstacles, inflated, support, known, config);
  finish(out, std::move(inflated), ground && config.floor_support ? &support : nullptr, known, config);
  out.build_seconds = secondsSince(t0);
  return out;
}

std::size_t graphOccupancyBytes(const OctreeGraph& graph) {
  std::size_t bytes = 0;
  for (const GraphNode& node : graph.nodes) bytes += node.octree.encodedSize();
  return bytes;
}

}  // namespace og
