#include "og/planning/path_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ostream>

#include "og/core/error.hpp"
#include "og/io/atomic_output.hpp"

namespace og {

void writePathPly(const std::filesystem::path& file, std::span<const Eigen::Vector3d> pts) {
  writeFileAtomic(file, [&](std::ostream& out) {
    out << "ply\nformat ascii 1.0\ncomment octree-graph plan: path polyline\n";
    out << "element vertex " << pts.size()
        << "\nproperty float x\nproperty float y\nproperty float z\n";
    out << "element edge " << (pts.empty() ? 0 : pts.size() - 1)
        << "\nproperty int vertex1\nproperty int vertex2\n";
    out << "end_header\n";
    for (const auto& p : pts) out << fmt::format("{:.5f} {:.5f} {:.5f}\n", p.x(), p.y(), p.z());
    for (std::size_t i = 1; i < pts.size(); ++i) out << (i - 1) << " " << i << "\n";
  });
}

ColorImage planarGridImage(const OccupancyGrid& grid, std::span<const Eigen::Vector3d> path,
                           int scale) {
  if (!grid.planar) throw InputError("only a ground (planar) planning grid can be drawn");
  scale = std::max(1, scale);
  const int w = grid.size.x(), h = grid.size.y();
  ColorImage img(w * scale, h * scale);
  const auto fill = [&](int cx, int cy, Rgb8 colour) {
    if (cx < 0 || cy < 0 || cx >= w || cy >= h) return;
    for (int dy = 0; dy < scale; ++dy)
      for (int dx = 0; dx < scale; ++dx) img(cx * scale + dx, (h - 1 - cy) * scale + dy) = colour;
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      fill(x, y, grid.blocked[grid.index({x, y, 0})] ? Rgb8{110, 110, 110} : Rgb8{255, 255, 255});
  // The path, sampled at a quarter cell so that every cell it crosses is drawn.
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d a = path[i - 1], b = path[i];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).head<2>().norm() / (0.25 * grid.resolution))));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector3i c = grid.cellOf(a + (b - a) * (double(k) / steps));
      fill(c.x(), c.y(), Rgb8{220, 30, 30});
    }
  }
  if (!path.empty()) {
    const Eigen::Vector3i s = grid.cellOf(path.front()), e = grid.cellOf(path.back());
    fill(s.x(), s.y(), Rgb8{20, 170, 40});
    fill(e.x(), e.y(), Rgb8{30, 60, 220});
  }
  return img;
}

}  // namespace og
