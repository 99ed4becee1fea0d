#include "og/mapping/lifting.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace og {
namespace {

// Contiguous chunk boundaries for n items (one or more chunks per thread).
std::vector<std::size_t> chunkBounds(std::size_t n, std::size_t min_chunk) {
  const std::size_t threads = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
  std::size_t chunks = std::max<std::size_t>(1, std::min(threads * 4, n / min_chunk));
  std::vector<std::size_t> b(chunks + 1);
  for (std::size_t c = 0; c <= chunks; ++c) b[c] = c * n / chunks;
  return b;
}

// The world-to-camera transform and the per-point visibility test of projectVisible.
struct Projector {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  double fx, fy, cx, cy, tolerance;
  int W, H;
  const float* d;
  // fx·x/z + cx ∉ [−2, W + 1] ⇔ fx·x ∉ [z·u_lo, z·u_hi] (z > 0): certainly outside the image.
  double u_lo, u_hi, v_lo, v_hi;

  Projector(const Pose& camera_to_world, const Intrinsics& K, const DepthImage& depth,
            double tol) {
    const Pose w2c = camera_to_world.inverse();
    R = w2c.rotation();
    t = w2c.translation();
    fx = K.fx;
    fy = K.fy;
    cx = K.cx;
    cy = K.cy;
    tolerance = tol;
    W = depth.width();
    H = depth.height();
    d = depth.data();
    u_lo = -2 - cx;
    u_hi = W + 1 - cx;
    v_lo = -2 - cy;
    v_hi = H + 1 - cy;
  }

  // The pixel of point p when it is visible, else UINT32_MAX.
  std::uint32_t visiblePixel(const Eigen::Vector3f& p) const {
    const double px = p.x(), py = p.y(), pz = p.z();
    const double z = R(2, 0) * px + R(2, 1) * py + R(2, 2) * pz + t.z();
    if (!(z > 0)) return UINT32_MAX;
    const double x = R(0, 0) * px + R(0, 1) * py + R(0, 2) * pz + t.x();
    // Clearly outside (more than a pixel beyond the edge): skip the division.
    if (fx * x < z * u_lo || fx * x > z * u_hi) return UINT32_MAX;
    const double u = std::nearbyint(fx * x / z + cx);
    if (!(u >= 0 && u < W)) return UINT32_MAX;
    const double y = R(1, 0) * px + R(1, 1) * py + R(1, 2) * pz + t.y();
    if (fy * y < z * v_lo || fy * y > z * v_hi) return UINT32_MAX;
    const double v = std::nearbyint(fy * y / z + cy);
    if (!(v >= 0 && v < H)) return UINT32_MAX;
    const std::uint32_t pixel =
        static_cast<std::uint32_t>(v) * static_cast<std::uint32_t>(W) + static_cast<std::uint32_t>(u);
    const double dz = d[pixel];
    if (dz == 0) return UINT32_MAX;
    if (!(std::abs(z - dz) < tolerance)) return UINT32_MAX;
    return pixel;
  }

  // True when no point of the box can pass visiblePixel: every corner is behind the camera,
  // beyond `far`, or more than two pixels past one image edge (each test is linear in the
  // point, so holding at the corners it holds inside; the slack absorbs rounding).
  bool boxIsOutside(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, double far) const {
    constexpr double kSlack = 1e-3;
    double z_max = -1e300, z_min = 1e300, gl = -1e300, gh = 1e300, hl = -1e300, hh = 1e300;
    for (int k = 0; k < 8; ++k) {
      const double px = (k & 1) ? hi.x() : lo.x(), py = (k & 2) ? hi.y() : lo.y(),
                   pz = (k & 4) ? hi.z() : lo.z();
      const double z = R(2, 0) * px + R(2, 1) * py + R(2, 2) * pz + t.z();
      const double x = R(0, 0) * px + R(0, 1) * py + R(0, 2) * pz + t.x();
      const double y = R(1, 0) * px + R(1, 1) * py + R(1, 2) * pz + t.y();
      z_max = std::max(z_max, z);
      z_min = std::min(z_min, z);
      gl = std::max(gl, fx * x - z * u_lo);  // < 0: left of the image
      gh = std::min(gh, fx * x - z * u_hi);  // > 0: right of it
      hl = std::max(hl, fy * y - z * v_lo);
      hh = std::min(hh, fy * y - z * v_hi);
    }
    return z_max < -kSlack || z_min > far + kSlack || gl < -kSlack || gh > kSlack ||
           hl < -kSlack || hh > kSlack;
  }
};

// Runs body(first, last, ids, pixels) on the chunks of [0, n) in parallel and appends their
// results to `out` in chunk order (ascending ids).
template <class Body>
void collectChunks(std::size_t n, std::size_t min_chunk, FrameVisibility& out, Body&& body) {
  const auto bounds = chunkBounds(n, min_chunk);
  const std::size_t chunks = bounds.size() - 1;
  std::vector<std::vector<VertexId>> ids(chunks);
  std::vector<std::vector<std::uint32_t>> pix(chunks);
#pragma omp parallel for schedule(static, 1) if (chunks > 1)
  for (long c = 0; c < static_cast<long>(chunks); ++c) {
    const auto k = static_cast<std::size_t>(c);
    body(bounds[k], bounds[k + 1], ids[k], pix[k]);
  }
  std::size_t total = 0;
  for (const auto& c : ids) total += c.size();
  out.vertices.reserve(total);
  out.pixels.reserve(total);
  for (std::size_t c = 0; c < ids.size(); ++c) {
    out.vertices.insert(out.vertices.end(), ids[c].begin(), ids[c].end());
    out.pixels.insert(out.pixels.end(), pix[c].begin(), pix[c].end());
  }
}

// Projects points id(0..n-1) and keeps the visible ones, ascending.
template <class IdAt>
FrameVisibility projectImpl(std::span<const Eigen::Vector3f> points, std::size_t n, IdAt&& idAt,
                            const Pose& camera_to_world, const Intrinsics& K,
                            const DepthImage& depth, double tolerance) {
  FrameVisibility out;
  out.width = depth.width();
  out.height = depth.height();
  if (n == 0 || depth.empty()) return out;
  const Projector proj(camera_to_world, K, depth, tolerance);
  collectChunks(n, 4096, out, [&](std::size_t first, std::size_t last, auto& ci, auto& cp) {
    for (std::size_t k = first; k < last; ++k) {
      const VertexId id = idAt(k);
      const std::uint32_t pixel = proj.visiblePixel(points[id]);
      if (pixel == UINT32_MAX) continue;
      ci.push_back(id);
      cp.push_back(pixel);
    }
  });
  return out;
}

}  // namespace

VertexRuns::VertexRuns(std::span<const Eigen::Vector3f> points) : count_(points.size()) {
  const std::size_t runs = (points.size() + kRun - 1) / kRun;
  lo_.resize(runs);
  hi_.resize(runs);
  for (std::size_t r = 0; r < runs; ++r) {
    Eigen::Vector3f lo = points[r * kRun], hi = lo;
    for (std::size_t k = r * kRun; k < std::min(points.size(), (r + 1) * kRun); ++k) {
      lo = lo.cwiseMin(points[k]);
      hi = hi.cwiseMax(points[k]);
    }
    lo_[r] = lo;
    hi_[r] = hi;
  }
}

FrameVisibility projectVisible(std::span<const Eigen::Vector3f> points, const VertexRuns& runs,
                               const Pose& camera_to_world, const Intrinsics& K,
                               const DepthImage& depth, double depth_tolerance) {
  if (runs.vertexCount() != points.size())
    throw std::invalid_argument("projectVisible: the runs were made for another cloud");
  FrameVisibility out;
  out.width = depth.width();
  out.height = depth.height();
  if (points.empty() || depth.empty()) return out;
  const Projector proj(camera_to_world, K, depth, depth_tolerance);
  float far = 0;
  for (float v : depth.pixels()) far = std::max(far, v);
  const double beyond = static_cast<double>(far) + depth_tolerance;
  collectChunks(runs.size(), 16, out, [&](std::size_t first, std::size_t last, auto& ci, auto& cp) {
    for (std::size_t r = first; r < last; ++r) {
      if (proj.boxIsOutside(runs.lo(r), runs.hi(r), beyond)) continue;
      const std::size_t end = std::min(points.size(), (r + 1) * VertexRuns::kRun);
      for (std::size_t k = r * VertexRuns::kRun; k < end; ++k) {
        const std::uint32_t pixel = proj.visiblePixel(points[k]);
        if (pixel == UINT32_MAX) continue;
        ci.push_back(static_cast<VertexId>(k));
        cp.push_back(pixel);
      }
    }
  });
  return out;
}

FrameVisibility projectVisible(std::span<const Eigen::Vector3f> points, const Pose& camera_to_world,
                               const Intrinsics& K, const DepthImage& depth,
                               double depth_tolerance) {
  return projectImpl(
      points, points.size(), [](std::size_t k) { return static_cast<VertexId>(k); },
      camera_to_world, K, depth, depth_tolerance);
}

FrameVisibility projectVisible(std::span<const Eigen::Vector3f> points, const VertexSet& subset,
                               const Pose& camera_to_world, const Intrinsics& K,
                               const DepthImage& depth, double depth_tolerance) {
  if (!subset.empty() && subset.ids().back() >= points.size())
    throw std::out_of_range("projectVisible: vertex id out of range");
  return projectImpl(
      points, subset.size(), [&](std::size_t k) { return subset[k]; }, camera_to_world, K, depth,
      depth_tolerance);
}

namespace {

// Number of non-zero bytes in a 64-bit word.
inline int nonZeroBytes(std::uint64_t w) {
  w |= w >> 4;
  w |= w >> 2;
  w |= w >> 1;
  // One bit per byte left: their sum, gathered into the top byte by the multiply.
  return static_cast<int>(((w & 0x0101010101010101ull) * 0x0101010101010101ull) >> 56);
}

// Non-zero bytes in row[from, to).
std::size_t countRange(const std::uint8_t* row, int from, int to) {
  std::size_t c = 0;
  int x = from;
  for (; x + 8 <= to; x += 8) {
    std::uint64_t w;
    std::memcpy(&w, row + x, 8);
    if (w) c += static_cast<std::size_t>(nonZeroBytes(w));
  }
  for (; x < to; ++x) c += row[x] != 0;
  return c;
}

}  // namespace

MaskStats maskStats(const MaskImage& mask, int border_band, int centred_band) {
  MaskStats s;
  const int W = mask.width(), H = mask.height();
  s.x_min = W;
  s.y_min = H;
  const std::uint8_t* p = mask.data();
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* row = p + static_cast<std::size_t>(y) * static_cast<std::size_t>(W);
    // Row sum and extent, a word at a time (masks are mostly empty).
    std::size_t rs = 0;
    int first = -1, last = -1;
    int x = 0;
    for (; x + 8 <= W; x += 8) {
      std::uint64_t w;
      std::memcpy(&w, row + x, 8);
      if (!w) continue;
      rs += static_cast<std::size_t>(nonZeroBytes(w));
      for (int k = 0; k < 8; ++k)
        if (row[x + k]) {
          if (first < 0) first = x + k;
          last = x + k;
        }
    }
    for (; x < W; ++x)
      if (row[x]) {
        ++rs;
        if (first < 0) first = x;
        last = x;
      }
    if (rs == 0) continue;
    s.pixels += rs;
    s.x_min = std::min(s.x_min, first);
    s.x_max = std::max(s.x_max, last);
    s.y_min = std::min(s.y_min, y);
    s.y_max = y;
    auto band = [&](int b) -> std::size_t {
      if (b <= 0) return 0;
      if (y < b || y >= H - b || 2 * b >= W) return rs;
      if (first >= b && last < W - b) return 0;
      return countRange(row, 0, b) + countRange(row, W - b, W);
    };
    s.in_border += band(border_band);
    s.in_centre += band(centred_band);
  }
  if (s.pixels == 0) {
    s.x_min = s.y_min = 0;
    s.x_max = s.y_max = -1;
  }
  return s;
}

std::vector<std::vector<VertexId>> maskMembers(std::span<const MaskImage* const> masks,
                                               const FrameVisibility& vis,
                                               std::span<const MaskStats> stats) {
  const std::size_t m = masks.size();
  std::vector<std::vector<VertexId>> out(m);
  const int W = vis.width, H = vis.height;
  for (const MaskImage* mk : masks)
    if (mk->width() != W || mk->height() != H)
      throw std::invalid_argument("maskMembers: mask size differs from the frame's");
  if (!stats.empty() && stats.size() != m)
    throw std::invalid_argument("maskMembers: one MaskStats per mask expected");
  if (m == 0 || vis.size() == 0) return out;
  // Bounding boxes, shrunk by the erosion (a member's 4 neighbours are inside too, except
  // where the image edge clamps them).
  struct Box {
    int x0, x1, y0, y1;
  };
  std::vector<Box> boxes(m);
  for (std::size_t k = 0; k < m; ++k) {
    const MaskStats s = stats.empty() ? maskStats(*masks[k], 0, 0) : stats[k];
    boxes[k] = {s.x_min, s.x_max, s.y_min, s.y_max};
  }
  const auto bounds = chunkBounds(vis.size(), 2048);
  const std::size_t chunks = bounds.size() - 1;
  std::vector<std::vector<std::vector<VertexId>>> parts(chunks,
                                                        std::vector<std::vector<VertexId>>(m));
  const auto uw = static_cast<std::uint32_t>(W);
#pragma omp parallel for schedule(static, 1) if (chunks > 1)
  for (long c = 0; c < static_cast<long>(chunks); ++c) {
    auto& part = parts[static_cast<std::size_t>(c)];
    for (std::size_t i = bounds[static_cast<std::size_t>(c)];
         i < bounds[static_cast<std::size_t>(c) + 1]; ++i) {
      const std::uint32_t p = vis.pixels[i];
      const int y = static_cast<int>(p / uw), x = static_cast<int>(p % uw);
      const std::size_t up = static_cast<std::size_t>(std::max(0, y - 1)) * uw + x;
      const std::size_t down = static_cast<std::size_t>(std::min(H - 1, y + 1)) * uw + x;
      const std::size_t left = static_cast<std::size_t>(y) * uw + std::max(0, x - 1);
      const std::size_t right = static_cast<std::size_t>(y) * uw + std::min(W - 1, x + 1);
      for (std::size_t k = 0; k < m; ++k) {
        const Box& b = boxes[k];
        if (x < b.x0 || x > b.x1 || y < b.y0 || y > b.y1) continue;
        const std::uint8_t* d = masks[k]->data();
        if (d[p] && d[up] && d[down] && d[left] && d[right]) part[k].push_back(vis.vertices[i]);
      }
    }
  }
  for (std::size_t k = 0; k < m; ++k) {
    std::size_t total = 0;
    for (std::size_t c = 0; c < chunks; ++c) total += parts[c][k].size();
    out[k].reserve(total);
    for (std::size_t c = 0; c < chunks; ++c)
      out[k].insert(out[k].end(), parts[c][k].begin(), parts[c][k].end());
  }
  return out;
}

MaskSelection selectMasks(const FrameDetections& det, const LiftConfig& config,
                          LiftStats* stats) {
  MaskSelection sel;
  const std::size_t m = det.size();
  if (!det.scores.empty() && det.scores.size() != m)
    throw std::invalid_argument("selectMasks: scores and masks differ in count");
  std::vector<MaskStats> ms(m);
#pragma omp parallel for schedule(dynamic) if (m > 1)
  for (long i = 0; i < static_cast<long>(m); ++i)
    ms[static_cast<std::size_t>(i)] = maskStats(det.masks[static_cast<std::size_t>(i)],
                                                config.border_filter ? config.border_band : 0,
                                                config.centred_band);
  LiftStats local;
  local.masks = m;
  for (std::size_t i = 0; i < m; ++i) {
    if (!det.scores.empty() && !(det.scores[i] >= config.min_score)) {
      ++local.low_score;
      continue;
    }
    const MaskStats& s = ms[i];
    if (config.border_filter && s.pixels > 0 &&
        static_cast<double>(s.in_border) / static_cast<double>(s.pixels) >=
            config.border_fraction) {
      ++local.border;
      continue;
    }
    sel.masks.push_back(static_cast<std::uint32_t>(i));
    sel.centred.push_back(s.pixels > 0 && s.in_centre == 0 ? 1 : 0);
    sel.stats.push_back(s);
  }
  if (stats) {
    stats->masks += local.masks;
    stats->low_score += local.low_score;
    stats->border += local.border;
  }
  return sel;
}

std::vector<std::uint8_t> largestClusterMask(const SceneClusterer& clusterer, const VertexSet& set,
                                             std::size_t min_points, std::size_t min_cluster,
                                             bool inclusive, SceneClusterer::Workspace& ws) {
  if (set.empty()) return {};
  const std::vector<int> labels = clusterer.cluster(set, min_points, inclusive, ws);
  const int best = largestCluster(labels);
  if (best < 0) return {};
  std::vector<std::uint8_t> keep(labels.size());
  std::size_t kept = 0;
  for (std::size_t k = 0; k < labels.size(); ++k) {
    keep[k] = labels[k] == best ? 1 : 0;
    kept += keep[k];
  }
  if (kept < min_cluster || kept == set.size()) return {};
  return keep;
}

std::vector<LiftedSegment> liftSelected(const FrameDetections& det, const MaskSelection& sel,
                                        const FrameVisibility& vis, const LiftConfig& config,
                                        const SceneClusterer* clusterer, LiftStats* stats) {
  std::vector<const MaskImage*> masks;
  masks.reserve(sel.masks.size());
  for (std::uint32_t i : sel.masks) masks.push_back(&det.masks[i]);
  auto members = maskMembers(masks, vis, sel.stats);
  std::vector<LiftedSegment> segs;
  std::size_t small = 0;
  for (std::size_t k = 0; k < members.size(); ++k) {
    if (members[k].size() < static_cast<std::size_t>(config.min_vertices)) {
      ++small;
      continue;
    }
    segs.push_back({sel.masks[k], VertexSet::fromSorted(std::move(members[k])),
                    sel.centred[k] != 0});
  }
  std::size_t denoised = 0;
  if (config.denoise && !segs.empty()) {
    if (!clusterer) throw std::invalid_argument("liftSelected: denoising needs a clusterer");
#pragma omp parallel reduction(+ : denoised) if (segs.size() > 1)
    {
      SceneClusterer::Workspace ws;
#pragma omp for schedule(dynamic)
      for (long i = 0; i < static_cast<long>(segs.size()); ++i) {
        auto& s = segs[static_cast<std::size_t>(i)];
        const auto keep = largestClusterMask(
            *clusterer, s.vertices, static_cast<std::size_t>(config.denoise_min_points),
            static_cast<std::size_t>(config.denoise_min_cluster), false, ws);
        if (keep.empty()) continue;
        std::vector<VertexId> ids;
        for (std::size_t k = 0; k < keep.size(); ++k)
          if (keep[k]) ids.push_back(s.vertices[k]);
        s.vertices = VertexSet::fromSorted(std::move(ids));
        ++denoised;
      }
    }
  }
  if (stats) {
    stats->small += small;
    stats->denoised += denoised;
    stats->segments += segs.size();
  }
  return segs;
}

}  // namespace og
