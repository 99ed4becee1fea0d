#include "og/core/point_cloud.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace og {

Box3f PointCloud::bounds() const {
  Box3f box;  // default-constructed AlignedBox is empty
  for (const auto& p : positions) box.extend(p);
  return box;
}

bool PointCloud::isConsistent() const {
  if (!colors.empty() && colors.size() != positions.size()) return false;
  if (!normals.empty() && normals.size() != positions.size()) return false;
  for (const auto& p : positions)
    if (!p.allFinite()) return false;
  return true;
}

std::vector<Eigen::Vector3f> boxSurfacePoints(const Box3f& box, float spacing) {
  std::vector<Eigen::Vector3f> pts;
  const Eigen::Vector3f lo = box.min(), hi = box.max(), ext = hi - lo;
  int n[3];
  for (int a = 0; a < 3; ++a) n[a] = std::max(1, static_cast<int>(std::ceil(ext[a] / spacing)));
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int side = 0; side < 2; ++side)
      for (int i = 0; i <= n[b]; ++i)
        for (int j = 0; j <= n[c]; ++j) {
          Eigen::Vector3f p;
          p[a] = side ? hi[a] : lo[a];
          p[b] = lo[b] + ext[b] * float(i) / float(n[b]);
          p[c] = lo[c] + ext[c] * float(j) / float(n[c]);
          pts.push_back(p);
        }
  }
  return pts;
}

std::optional<double> estimateFloorHeight(std::span<const Eigen::Vector3f> points) {
  std::vector<double> z;
  z.reserve(points.size());
  for (const auto& p : points)
    if (p.allFinite()) z.push_back(p.z());
  if (z.empty()) return std::nullopt;
  const auto k = static_cast<std::ptrdiff_t>(static_cast<double>(z.size() - 1) * 0.01);
  std::nth_element(z.begin(), z.begin() + k, z.end());
  const double low = z[static_cast<std::size_t>(k)];
  constexpr double kSlab = 0.02;
  constexpr int kBins = 25;
  std::array<std::size_t, kBins> count{};
  for (double v : z)
    if (v >= low && v < low + kSlab * kBins)
      ++count[static_cast<std::size_t>(std::min(kBins - 1, int((v - low) / kSlab)))];
  const int best = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  std::vector<double> slab;
  for (double v : z)
    if (v >= low + best * kSlab && v < low + (best + 1) * kSlab) slab.push_back(v);
  std::nth_element(slab.begin(), slab.begin() + static_cast<std::ptrdiff_t>(slab.size() / 2),
                   slab.end());
  return slab[slab.size() / 2];
}

}  // namespace og
