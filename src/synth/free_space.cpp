#include "og/synth/free_space.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

namespace og {

std::pair<int, int> FloorGrid::cellOf(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d q = (p - origin) / resolution;
  return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y()))};
}

std::size_t FloorGrid::freeCount() const {
  return static_cast<std::size_t>(std::count(cells.begin(), cells.end(), std::uint8_t{1}));
}

namespace {

FloorGrid emptyGrid(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double resolution) {
  FloorGrid g;
  g.resolution = resolution;
  g.origin = Eigen::Vector2d(std::floor(lo.x() / resolution) * resolution, std::floor(lo.y() / resolution) * resolution);
  g.width = std::max(1, static_cast<int>(std::ceil((hi.x() - g.origin.x()) / resolution)));
  g.height = std::max(1, static_cast<int>(std::ceil((hi.y() - g.origin.y()) / resolution)));
  g.cells.assign(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height), 0);
  return g;
}

/// Cells whose centre lies in [lo, hi] (inclusive) or, with `touch`, that overlap it at all.
template <class F>
void forCells(const FloorGrid& g, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, bool touch, F&& f) {
  int x0, x1, y0, y1;
  const Eigen::Vector2d a = (lo - g.origin) / g.resolution, b = (hi - g.origin) / g.resolution;
  if (touch) {
    x0 = static_cast<int>(std::floor(a.x())), y0 = static_cast<int>(std::floor(a.y()));
    x1 = static_cast<int>(std::ceil(b.x())) - 1, y1 = static_cast<int>(std::ceil(b.y())) - 1;
  } else {
    x0 = static_cast<int>(std::ceil(a.x() - 0.5)), y0 = static_cast<int>(std::ceil(a.y() - 0.5));
    x1 = static_cast<int>(std::floor(b.x() - 0.5)), y1 = static_cast<int>(std::floor(b.y() - 0.5));
  }
  x0 = std::max(x0, 0), y0 = std::max(y0, 0);
  x1 = std::min(x1, g.width - 1), y1 = std::min(y1, g.height - 1);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) f(g.index(x, y));
}

constexpr double kFar = 1e12;  // "no obstacle" in the distance transform

/// 1-d squared distance transform (Felzenszwalb & Huttenlocher) of f into d.
void edt1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    double s = 0;
    while (true) {
      const int p = v[static_cast<std::size_t>(k)];
      s = ((f[static_cast<std::size_t>(q)] + double(q) * q) - (f[static_cast<std::size_t>(p)] + double(p) * p)) / (2.0 * (q - p));
      if (s <= z[static_cast<std::size_t>(k)] && k > 0) {
        --k;
        continue;
      }
      break;
    }
    if (s <= z[static_cast<std::size_t>(k)]) {  // k == 0: q replaces the first parabola
      v[0] = q;
      continue;
    }
    ++k;
    v[static_cast<std::size_t>(k)] = q;
    z[static_cast<std::size_t>(k)] = s;
    z[static_cast<std::size_t>(k) + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[static_cast<std::size_t>(k) + 1] < q) ++k;
    const int p = v[static_cast<std::size_t>(k)];
    d[static_cast<std::size_t>(q)] = double(q - p) * (q - p) + f[static_cast<std::size_t>(p)];
  }
}

void keepLargestComponent(FloorGrid& g) {
  std::vector<int> label(g.cells.size(), -1);
  int best = -1;
  std::size_t best_size = 0;
  int next = 0;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (!g.free(x, y) || label[g.index(x, y)] >= 0) continue;
      std::size_t size = 0;
      std::deque<std::pair<int, int>> queue{{x, y}};
      label[g.index(x, y)] = next;
      while (!queue.empty()) {
        const auto [cx, cy] = queue.front();
        queue.pop_front();
        ++size;
        const int nx[4] = {cx - 1, cx + 1, cx, cx}, ny[4] = {cy, cy, cy - 1, cy + 1};
        for (int i = 0; i < 4; ++i)
          if (g.free(nx[i], ny[i]) && label[g.index(nx[i], ny[i])] < 0) {
            label[g.index(nx[i], ny[i])] = next;
            queue.push_back({nx[i], ny[i]});
          }
      }
      if (size > best_size) best_size = size, best = next;
      ++next;
    }
  for (std::size_t i = 0; i < g.cells.size(); ++i) g.cells[i] = (g.cells[i] && label[i] == best) ? 1 : 0;
}

}  // namespace

FloorGrid sceneFreeSpace(const Scene& scene, const FreeSpaceConfig& config) {
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& r : scene.rooms) {
    lo = lo.cwiseMin(r.min.cast<double>());
    hi = hi.cwiseMax(r.max.cast<double>());
  }
  if (scene.rooms.empty()) return emptyGrid({0, 0}, {1, 1}, config.resolution);
  FloorGrid g = emptyGrid(lo - Eigen::Vector2d(0.2, 0.2), hi + Eigen::Vector2d(0.2, 0.2), config.resolution);
  for (const auto& r : scene.rooms)
    forCells(g, r.min.cast<double>(), r.max.cast<double>(), false, [&](std::size_t i) { g.cells[i] = 1; });
  for (const auto& d : scene.doorways)
    if (d.room_b >= 0)
      forCells(g, d.min.cast<double>(), d.max.cast<double>(), false, [&](std::size_t i) { g.cells[i] = 1; });
  for (const auto& o : scene.objects) {
    if (o.structure) continue;
    for (const auto& p : o.parts) {
      if (p.box.max().z() <= config.min_height || p.box.min().z() >= config.max_height) continue;
      forCells(g, p.box.min().head<2>().cast<double>(), p.box.max().head<2>().cast<double>(), true,
               [&](std::size_t i) { g.cells[i] = 0; });
    }
  }
  return g;
}

FloorGrid cloudFreeSpace(const LabelledCloud& cloud, const FreeSpaceConfig& config) {
  constexpr std::uint32_t kFloor = 3, kCeiling = 41;
  const auto& pos = cloud.cloud.positions;
  if (pos.empty()) return emptyGrid({0, 0}, {1, 1}, config.resolution);
  std::vector<float> floor_z, all_z;
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    all_z.push_back(pos[i].z());
    if (i < cloud.class_id.size() && cloud.class_id[i] == kFloor) floor_z.push_back(pos[i].z());
    lo = lo.cwiseMin(pos[i].head<2>().cast<double>());
    hi = hi.cwiseMax(pos[i].head<2>().cast<double>());
  }
  double fz;
  if (!floor_z.empty()) {
    std::nth_element(floor_z.begin(), floor_z.begin() + static_cast<std::ptrdiff_t>(floor_z.size() / 2), floor_z.end());
    fz = floor_z[floor_z.size() / 2];
  } else {
    const std::size_t k = all_z.size() / 50;
    std::nth_element(all_z.begin(), all_z.begin() + static_cast<std::ptrdiff_t>(k), all_z.end());
    fz = all_z[k];
  }
  FloorGrid g = emptyGrid(lo - Eigen::Vector2d(0.1, 0.1), hi + Eigen::Vector2d(0.1, 0.1), config.resolution);
  g.floor_z = fz;
  std::vector<std::uint8_t> floor(g.cells.size(), 0), blocked(g.cells.size(), 0);
  const double band_lo = fz + std::max(config.min_height, 0.1), band_hi = fz + config.max_height;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const auto [x, y] = g.cellOf(pos[i].head<2>().cast<double>());
    if (!g.inside(x, y)) continue;
    const std::uint32_t c = i < cloud.class_id.size() ? cloud.class_id[i] : 0;
    const double z = pos[i].z();
    const bool is_floor = floor_z.empty() ? std::abs(z - fz) < 0.05 : c == kFloor;
    if (is_floor && std::abs(z - fz) < 0.1) floor[g.index(x, y)] = 1;
    if (!is_floor && c != kCeiling && z > band_lo && z < band_hi) blocked[g.index(x, y)] = 1;
  }
  auto dilate = [&](const std::vector<std::uint8_t>& in) {
    std::vector<std::uint8_t> out(in.size(), 0);
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        bool any = false;
        for (int dy = -1; dy <= 1 && !any; ++dy)
          for (int dx = -1; dx <= 1 && !any; ++dx)
            any = g.inside(x + dx, y + dy) && in[g.index(x + dx, y + dy)];
        out[g.index(x, y)] = any ? 1 : 0;
      }
    return out;
  };
  const auto floor_d = dilate(floor), blocked_d = dilate(blocked);
  for (std::size_t i = 0; i < g.cells.size(); ++i) g.cells[i] = (floor_d[i] && !blocked_d[i]) ? 1 : 0;
  keepLargestComponent(g);
  return g;
}

std::vector<float> clearance(const FloorGrid& g) {
  const int w = g.width, h = g.height, n = std::max(w, h);
  std::vector<double> grid(g.cells.size());
  for (std::size_t i = 0; i < grid.size(); ++i) grid[i] = g.cells[i] ? kFar : 0.0;
  std::vector<double> f(static_cast<std::size_t>(n)), d(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(n) + 1);
  std::vector<int> v(static_cast<std::size_t>(n));
  for (int x = 0; x < w; ++x) {  // columns
    f.resize(static_cast<std::size_t>(h));
    d.resize(static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) f[static_cast<std::size_t>(y)] = grid[g.index(x, y)];
    edt1d(f, d, v, z);
    for (int y = 0; y < h; ++y) grid[g.index(x, y)] = d[static_cast<std::size_t>(y)];
  }
  for (int y = 0; y < h; ++y) {  // rows
    f.resize(static_cast<std::size_t>(w));
    d.resize(static_cast<std::size_t>(w));
    for (int x = 0; x < w; ++x) f[static_cast<std::size_t>(x)] = grid[g.index(x, y)];
    edt1d(f, d, v, z);
    for (int x = 0; x < w; ++x) grid[g.index(x, y)] = d[static_cast<std::size_t>(x)];
  }
  std::vector<float> out(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i)
    out[i] = grid[i] >= kFar ? 1e6f : static_cast<float>(std::sqrt(grid[i]) * g.resolution);
  return out;
}

std::pair<std::vector<int>, int> freeComponents(const FloorGrid& g, const std::vector<float>& cl, double radius) {
  std::vector<int> label(g.cells.size(), -1);
  auto ok = [&](int x, int y) { return g.inside(x, y) && cl[g.index(x, y)] >= radius && g.cells[g.index(x, y)]; };
  int next = 0;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      if (!ok(x, y) || label[g.index(x, y)] >= 0) continue;
      std::deque<std::pair<int, int>> queue{{x, y}};
      label[g.index(x, y)] = next;
      while (!queue.empty()) {
        const auto [cx, cy] = queue.front();
        queue.pop_front();
        const int nx[4] = {cx - 1, cx + 1, cx, cx}, ny[4] = {cy, cy, cy - 1, cy + 1};
        for (int i = 0; i < 4; ++i)
          if (ok(nx[i], ny[i]) && label[g.index(nx[i], ny[i])] < 0) {
            label[g.index(nx[i], ny[i])] = next;
            queue.push_back({nx[i], ny[i]});
          }
      }
      ++next;
    }
  return {std::move(label), next};
}

std::size_t FreeVolume::freeCount() const {
  return static_cast<std::size_t>(std::count(cells.begin(), cells.end(), std::uint8_t{1}));
}

namespace {

FreeVolume emptyVolume(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double resolution) {
  FreeVolume v;
  v.resolution = resolution;
  for (int k = 0; k < 3; ++k) {
    v.origin[k] = std::floor(lo[k] / resolution) * resolution;
    v.size[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - v.origin[k]) / resolution - 1e-9)));
  }
  v.cells.assign(static_cast<std::size_t>(v.size.x()) * static_cast<std::size_t>(v.size.y()) *
                     static_cast<std::size_t>(v.size.z()),
                 0);
  return v;
}

/// Voxel index ranges [first, last] per axis that a box overlaps with positive volume.
bool overlapped(const FreeVolume& v, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Eigen::Vector3i& first,
                Eigen::Vector3i& last) {
  for (int k = 0; k < 3; ++k) {
    first[k] = std::max(0, static_cast<int>(std::floor((lo[k] - v.origin[k]) / v.resolution)));
    last[k] = std::min(v.size[k] - 1, static_cast<int>(std::ceil((hi[k] - v.origin[k]) / v.resolution)) - 1);
    if (first[k] > last[k]) return false;
  }
  return true;
}

template <class F>
void forVoxels(const FreeVolume& v, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, F&& f) {
  Eigen::Vector3i a, b;
  if (!overlapped(v, lo, hi, a, b)) return;
  for (int z = a.z(); z <= b.z(); ++z)
    for (int y = a.y(); y <= b.y(); ++y)
      for (int x = a.x(); x <= b.x(); ++x) f(v.index(x, y, z));
}

}  // namespace

FreeVolume sceneFreeVolume(const Scene& scene, const FreeSpaceConfig& config) {
  if (scene.rooms.empty()) return emptyVolume({0, 0, 0}, {1, 1, 1}, config.volume_resolution);
  Eigen::Vector3d lo(1e9, 1e9, 0.0), hi(-1e9, -1e9, 0.0);
  for (const auto& r : scene.rooms) {
    lo.head<2>() = lo.head<2>().cwiseMin(r.min.cast<double>());
    hi.head<2>() = hi.head<2>().cwiseMax(r.max.cast<double>());
    hi.z() = std::max(hi.z(), static_cast<double>(r.height));
  }
  FreeVolume v = emptyVolume(lo - Eigen::Vector3d(0.2, 0.2, 0), hi + Eigen::Vector3d(0.2, 0.2, 0), config.volume_resolution);
  const double res = v.resolution;
  // Interiors: voxels whose centre lies inside a room (or an opening between rooms) below its
  // ceiling: per axis, the indices whose centre origin + (i + ½)·res lies in [from, to].
  auto centres = [&](double from, double to, double origin, int n, int& first, int& last) {
    first = std::max(0, static_cast<int>(std::ceil((from - origin) / res - 0.5)));
    last = std::min(n - 1, static_cast<int>(std::floor((to - origin) / res - 0.5)));
  };
  auto fill = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double top) {
    int x0, x1, y0, y1, z0, z1;
    centres(a.x(), b.x(), v.origin.x(), v.size.x(), x0, x1);
    centres(a.y(), b.y(), v.origin.y(), v.size.y(), y0, y1);
    centres(0.0, top, v.origin.z(), v.size.z(), z0, z1);
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) v.cells[v.index(x, y, z)] = 1;
  };
  for (const auto& r : scene.rooms) fill(r.min.cast<double>(), r.max.cast<double>(), r.height);
  for (const auto& d : scene.doorways)
    if (d.room_b >= 0) fill(d.min.cast<double>(), d.max.cast<double>(), hi.z());
  // Every part blocks what it overlaps: furniture, walls, lintels over doorways, ceilings.
  for (const auto& o : scene.objects)
    for (const auto& p : o.parts)
      forVoxels(v, p.box.min().cast<double>(), p.box.max().cast<double>(), [&](std::size_t i) { v.cells[i] = 0; });
  return v;
}

FreeVolume cloudFreeVolume(const LabelledCloud& cloud, double floor_z, const FreeSpaceConfig& config) {
  constexpr std::uint32_t kFloor = 3, kCeiling = 41;
  const auto& pos = cloud.cloud.positions;
  if (pos.empty()) return emptyVolume({0, 0, 0}, {1, 1, 1}, config.volume_resolution);
  std::vector<float> ceiling_z, all_z;
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (!pos[i].allFinite()) continue;
    all_z.push_back(pos[i].z());
    if (i < cloud.class_id.size() && cloud.class_id[i] == kCeiling) ceiling_z.push_back(pos[i].z());
    lo = lo.cwiseMin(pos[i].head<2>().cast<double>());
    hi = hi.cwiseMax(pos[i].head<2>().cast<double>());
  }
  auto quantile = [](std::vector<float>& z, double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(z.size() - 1));
    std::nth_element(z.begin(), z.begin() + k, z.end());
    return static_cast<double>(z[static_cast<std::size_t>(k)]);
  };
  const double top = !ceiling_z.empty() ? quantile(ceiling_z, 0.5) : quantile(all_z, 0.99);
  const double bottom = floor_z + config.min_height;
  if (top <= bottom + config.volume_resolution) return emptyVolume({0, 0, 0}, {1, 1, 1}, config.volume_resolution);
  // Whole layers from min_height above the floor up to the ceiling.
  const double layers = std::max(1.0, std::floor((top - bottom) / config.volume_resolution));
  FreeVolume v = emptyVolume({lo.x() - 0.1, lo.y() - 0.1, 0.0}, {hi.x() + 0.1, hi.y() + 0.1, layers * config.volume_resolution},
                             config.volume_resolution);
  v.origin.z() = bottom;
  const int nx = v.size.x(), ny = v.size.y();
  auto column = [&](const Eigen::Vector3f& p) {
    return std::pair<int, int>{static_cast<int>(std::floor((p.x() - v.origin.x()) / v.resolution)),
                               static_cast<int>(std::floor((p.y() - v.origin.y()) / v.resolution))};
  };
  // The room's footprint: every column except those reached from the grid's edge through
  // columns holding no point at all (outside the walls, through openings). Columns under
  // furniture hold its points, so the space over a bed is inside although no floor is seen.
  const std::size_t columns = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  std::vector<std::uint8_t> occupied(columns, 0), outside(columns, 0);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (!pos[i].allFinite()) continue;
    const auto [x, y] = column(pos[i]);
    if (x >= 0 && y >= 0 && x < nx && y < ny)
      occupied[static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x)] = 1;
  }
  std::deque<std::pair<int, int>> queue;
  auto reach = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= nx || y >= ny) return;
    const std::size_t k = static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x);
    if (occupied[k] || outside[k]) return;
    outside[k] = 1;
    queue.push_back({x, y});
  };
  for (int x = 0; x < nx; ++x) reach(x, 0), reach(x, ny - 1);
  for (int y = 0; y < ny; ++y) reach(0, y), reach(nx - 1, y);
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    reach(x - 1, y), reach(x + 1, y), reach(x, y - 1), reach(x, y + 1);
  }
  for (int z = 0; z < v.size.z(); ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        v.cells[v.index(x, y, z)] =
            outside[static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x)] ? 0 : 1;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (!pos[i].allFinite()) continue;
    const std::uint32_t c = i < cloud.class_id.size() ? cloud.class_id[i] : 0;
    if (c == kFloor || c == kCeiling) continue;
    const auto [x, y] = column(pos[i]);
    const int z = static_cast<int>(std::floor((pos[i].z() - v.origin.z()) / v.resolution));
    if (v.inside(x, y, z)) v.cells[v.index(x, y, z)] = 0;
  }
  return v;
}

nlohmann::json toJson(const FreeVolume& v) {
  nlohmann::json j;
  j["origin"] = {v.origin.x(), v.origin.y(), v.origin.z()};
  j["resolution"] = v.resolution;
  j["size"] = {v.size.x(), v.size.y(), v.size.z()};
  j["layout"] = "index = (iz * ny + iy) * nx + ix; runs alternate 0 (occupied or outside) and 1 (free), starting with 0";
  std::vector<std::size_t> runs;
  std::uint8_t current = 0;
  std::size_t length = 0;
  for (const std::uint8_t c : v.cells) {
    if ((c != 0) != (current != 0)) {
      runs.push_back(length);
      current = c != 0;
      length = 0;
    }
    ++length;
  }
  runs.push_back(length);
  j["runs"] = runs;
  return j;
}

nlohmann::json toJson(const FloorGrid& g) {
  nlohmann::json j;
  j["origin"] = {g.origin.x(), g.origin.y()};
  j["resolution"] = g.resolution;
  j["width"] = g.width;
  j["height"] = g.height;
  j["floor_z"] = g.floor_z;
  j["layout"] = "row-major, index = iy * width + ix; cell (ix, iy) spans origin + [ix, ix+1) x [iy, iy+1) * resolution";
  j["cells"] = g.cells;
  return j;
}

}  // namespace og
