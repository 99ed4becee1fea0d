#include "og/planning/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace og {

OccupancyGrid OccupancyGrid::make(const Eigen::Vector3d& origin, double resolution,
                                  const Eigen::Vector3i& size, bool planar, double plane_z) {
  OccupancyGrid g;
  g.origin = origin;
  g.resolution = resolution;
  g.size = size;
  if (planar) g.size.z() = 1;
  g.planar = planar;
  g.plane_z = plane_z;
  g.blocked.assign(static_cast<std::size_t>(g.size.x()) * static_cast<std::size_t>(g.size.y()) *
                       static_cast<std::size_t>(g.size.z()),
                   0);
  return g;
}

Eigen::Vector3i OccupancyGrid::cell(std::size_t i) const noexcept {
  const std::size_t nx = static_cast<std::size_t>(size.x()), ny = static_cast<std::size_t>(size.y());
  return {static_cast<int>(i % nx), static_cast<int>((i / nx) % ny), static_cast<int>(i / (nx * ny))};
}

Eigen::Vector3i OccupancyGrid::cellOf(const Eigen::Vector3d& p) const {
  Eigen::Vector3i c;
  for (int a = 0; a < 3; ++a) {
    const double t = std::floor((p[a] - origin[a]) / resolution);
    c[a] = static_cast<int>(std::clamp(t, -1e9, 1e9));
  }
  if (planar) c.z() = 0;
  return c;
}

Eigen::Vector3d OccupancyGrid::centre(const Eigen::Vector3i& c) const {
  Eigen::Vector3d p = origin + resolution * (c.cast<double>() + Eigen::Vector3d::Constant(0.5));
  if (planar) p.z() = plane_z;
  return p;
}

std::size_t OccupancyGrid::freeCount() const {
  return static_cast<std::size_t>(std::count(blocked.begin(), blocked.end(), std::uint8_t{0}));
}

namespace {

constexpr double kFar = 1e20;

// Squared distance transform of one line (Felzenszwalb & Huttenlocher): d[q] = min_p (q−p)² + f[p].
void transformLine(const double* f, int n, double* d, int* v, double* z) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const auto meet = [&](int q, int p) {
    return ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
  };
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) s = meet(q, v[--k]);  // z[0] = −inf stops it
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

// Squared distances in cells from each cell centre to the nearest blocked cell centre.
std::vector<double> squaredDistances(const OccupancyGrid& grid) {
  const std::size_t n = grid.cellCount();
  std::vector<double> dist(n);
  for (std::size_t i = 0; i < n; ++i) dist[i] = grid.blocked[i] ? 0.0 : kFar;
  const int longest = std::max({grid.size.x(), grid.size.y(), grid.size.z(), 1});
  std::vector<double> f(longest), d(longest), z(longest + 1);
  std::vector<int> v(longest);
  const int nx = grid.size.x(), ny = grid.size.y(), nz = grid.size.z();
  const auto pass = [&](int len, std::size_t stride, auto&& lines) {
    if (len <= 1) return;
    lines([&](std::size_t base) {
      for (int q = 0; q < len; ++q) f[q] = dist[base + q * stride];
      transformLine(f.data(), len, d.data(), v.data(), z.data());
      for (int q = 0; q < len; ++q) dist[base + q * stride] = std::min(d[q], kFar);
    });
  };
  const std::size_t sx = 1, sy = static_cast<std::size_t>(nx), sz = sy * static_cast<std::size_t>(ny);
  pass(nx, sx, [&](auto&& line) {
    for (int zz = 0; zz < nz; ++zz)
      for (int y = 0; y < ny; ++y) line(zz * sz + y * sy);
  });
  pass(ny, sy, [&](auto&& line) {
    for (int zz = 0; zz < nz; ++zz)
      for (int x = 0; x < nx; ++x) line(zz * sz + x * sx);
  });
  pass(nz, sz, [&](auto&& line) {
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) line(y * sy + x * sx);
  });
  return dist;
}

}  // namespace

OccupancyGrid inflate(const OccupancyGrid& grid, double radius) {
  OccupancyGrid out = grid;
  if (!(radius > 0) || grid.cellCount() == 0) return out;
  const double r = radius / grid.resolution;
  const double limit = r * r + 1e-9;
  const std::vector<double> dist = squaredDistances(grid);
  for (std::size_t i = 0; i < dist.size(); ++i)
    if (dist[i] <= limit) out.blocked[i] = 1;
  return out;
}

std::vector<float> clearanceMap(const OccupancyGrid& grid) {
  const std::vector<double> dist = squaredDistances(grid);
  std::vector<float> out(dist.size());
  for (std::size_t i = 0; i < dist.size(); ++i)
    out[i] = dist[i] >= kFar * 0.5 ? std::numeric_limits<float>::infinity()
                                   : static_cast<float>(std::sqrt(dist[i]) * grid.resolution);
  return out;
}

bool moveAllowed(const OccupancyGrid& grid, const Eigen::Vector3i& from, const Eigen::Vector3i& step) {
  int axes[3], k = 0;
  for (int a = 0; a < 3; ++a)
    if (step[a] != 0) axes[k++] = a;
  if (k == 0) return grid.free(from);
  for (int mask = 1; mask < (1 << k); ++mask) {
    Eigen::Vector3i c = from;
    for (int b = 0; b < k; ++b)
      if (mask & (1 << b)) c[axes[b]] += step[axes[b]];
    if (!grid.free(c)) return false;
  }
  return true;
}

GridComponents freeComponents(const OccupancyGrid& grid) {
  GridComponents out;
  out.label.assign(grid.cellCount(), -1);
  std::vector<std::size_t> queue;
  static const int kFaces[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int faces = grid.planar ? 4 : 6;
  for (std::size_t seed = 0; seed < grid.cellCount(); ++seed) {
    if (grid.blocked[seed] || out.label[seed] >= 0) continue;
    const std::int32_t id = out.count++;
    out.label[seed] = id;
    queue.assign(1, seed);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const Eigen::Vector3i c = grid.cell(queue[head]);
      for (int f = 0; f < faces; ++f) {
        const Eigen::Vector3i n = c + Eigen::Vector3i(kFaces[f][0], kFaces[f][1], kFaces[f][2]);
        if (!grid.free(n)) continue;
        const std::size_t j = grid.index(n);
        if (out.label[j] >= 0) continue;
        out.label[j] = id;
        queue.push_back(j);
      }
    }
  }
  return out;
}

namespace {

/// Walks the cells of a → b (Amanatides–Woo; at an exact corner or edge crossing every cell
/// sharing it counts) and returns the segment parameter t ∈ [0, 1] where it first enters a cell
/// that is not free, or nullopt. With `any`, a blocked end cell returns 1 before the walk: the
/// caller wants a yes/no answer, not the first place.
std::optional<double> firstBlockedParameter(const OccupancyGrid& grid, const Eigen::Vector3d& a,
                                            const Eigen::Vector3d& b, bool any) {
  const int dims = grid.planar ? 2 : 3;
  double u0[3] = {0.5, 0.5, 0.5}, dir[3] = {0, 0, 0};
  Eigen::Vector3i c(0, 0, 0), end(0, 0, 0);
  for (int ax = 0; ax < dims; ++ax) {
    u0[ax] = (a[ax] - grid.origin[ax]) / grid.resolution;
    const double u1 = (b[ax] - grid.origin[ax]) / grid.resolution;
    if (!std::isfinite(u0[ax]) || !std::isfinite(u1)) return 0.0;
    c[ax] = static_cast<int>(std::clamp(std::floor(u0[ax]), -1e9, 1e9));
    end[ax] = static_cast<int>(std::clamp(std::floor(u1), -1e9, 1e9));
    dir[ax] = u1 - u0[ax];
  }
  if (!grid.free(c)) return 0.0;
  if (any && !grid.free(end)) return 1.0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double t_max[3] = {kInf, kInf, kInf}, t_delta[3] = {kInf, kInf, kInf};
  int step[3] = {0, 0, 0};
  for (int ax = 0; ax < dims; ++ax) {
    if (dir[ax] > 0) {
      step[ax] = 1;
      t_max[ax] = (c[ax] + 1 - u0[ax]) / dir[ax];
      t_delta[ax] = 1.0 / dir[ax];
    } else if (dir[ax] < 0) {
      step[ax] = -1;
      t_max[ax] = (u0[ax] - c[ax]) / -dir[ax];
      t_delta[ax] = -1.0 / dir[ax];
    }
  }
  constexpr double kEps = 1e-9;
  while (true) {
    const double tm = std::min({t_max[0], t_max[1], t_max[2]});
    if (tm > 1.0 + kEps) break;
    int tied[3], k = 0;
    for (int ax = 0; ax < dims; ++ax)
      if (t_max[ax] <= tm + kEps) tied[k++] = ax;
    // A corner or edge crossing: the cells beside it must be free too.
    for (int mask = 1; mask + 1 < (1 << k); ++mask) {
      Eigen::Vector3i side = c;
      for (int j = 0; j < k; ++j)
        if (mask & (1 << j)) side[tied[j]] += step[tied[j]];
      if (!grid.free(side)) return std::clamp(tm, 0.0, 1.0);
    }
    for (int j = 0; j < k; ++j) {
      c[tied[j]] += step[tied[j]];
      t_max[tied[j]] += t_delta[tied[j]];
    }
    if (!grid.free(c)) return std::clamp(tm, 0.0, 1.0);
  }
  if (!any && !grid.free(end)) return 1.0;  // the walk stopped a rounding error short of the end cell
  return std::nullopt;
}

}  // namespace

bool segmentFree(const OccupancyGrid& grid, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return !firstBlockedParameter(grid, a, b, true);
}

std::optional<Eigen::Vector3d> firstBlockedPoint(const OccupancyGrid& grid, const std::vector<Eigen::Vector3d>& path) {
  if (path.size() == 1) return grid.free(grid.cellOf(path[0])) ? std::nullopt : std::optional(path[0]);
  for (std::size_t i = 1; i < path.size(); ++i)
    if (const auto t = firstBlockedParameter(grid, path[i - 1], path[i], false))
      return path[i - 1] + (path[i] - path[i - 1]) * *t;
  return std::nullopt;
}

bool pathFree(const OccupancyGrid& grid, const std::vector<Eigen::Vector3d>& path) {
  if (path.size() == 1) return grid.free(grid.cellOf(path[0]));
  for (std::size_t i = 1; i < path.size(); ++i)
    if (!segmentFree(grid, path[i - 1], path[i])) return false;
  return true;
}

}  // namespace og
