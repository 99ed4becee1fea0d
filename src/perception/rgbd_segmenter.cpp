#include "og/perception/rgbd_segmenter.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>

#include "og/core/config.hpp"
#include "og/core/error.hpp"

namespace og {

void RgbdSegmenterConfig::validate() const {
  configCheck(downsample >= 1 && downsample <= 8, "downsample must be in 1..8");
  configCheck(colour_weight >= 0 && depth_weight >= 0 && normal_weight >= 0,
              "colour_weight, depth_weight and normal_weight must be >= 0");
  configCheck(colour_weight + depth_weight + normal_weight > 0,
              "at least one of colour_weight, depth_weight, normal_weight must be > 0");
  configCheck(colour_scale > 0 && depth_scale > 0 && normal_scale > 0,
              "colour_scale, depth_scale and normal_scale must be > 0");
  configCheck(convex_factor >= 0 && convex_factor <= 1, "convex_factor must be in [0, 1]");
  configCheck(depth_jump > 0, "depth_jump must be > 0");
  configCheck(k > 0 && std::isfinite(k), "k must be > 0");
  configCheck(normal_step >= 1 && normal_step <= 8, "normal_step must be in 1..8");
  configCheck(min_region_area >= 0, "min_region_area must be >= 0");
  configCheck(min_mask_area >= 1, "min_mask_area must be >= 1");
  configCheck(max_mask_fraction > 0 && max_mask_fraction <= 1,
              "max_mask_fraction must be in (0, 1]");
  configCheck(merge_colour >= 0, "merge_colour must be >= 0 (0 = off)");
  configCheck(merge_gap >= 0, "merge_gap must be >= 0");
  configCheck(max_depth >= 0, "max_depth must be >= 0 (0 = no limit)");
}

namespace {

using Vec3 = Eigen::Vector3f;

/// sRGB 8-bit → linear, as a table.
const std::array<float, 256>& srgbToLinear() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      t[static_cast<std::size_t>(i)] =
          static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table;
}

float labF(float t) {
  constexpr float e = 216.0f / 24389.0f, kappa = 24389.0f / 27.0f;
  return t > e ? std::cbrt(t) : (kappa * t + 16.0f) / 116.0f;
}

/// CIE-Lab (D65) of a linear RGB colour.
Vec3 linearToLab(float r, float g, float b) {
  const float x = (0.4124564f * r + 0.3575761f * g + 0.1804375f * b) / 0.95047f;
  const float y = 0.2126729f * r + 0.7151522f * g + 0.0721750f * b;
  const float z = (0.0193339f * r + 0.1191920f * g + 0.9503041f * b) / 1.08883f;
  const float fx = labF(x), fy = labF(y), fz = labF(z);
  return {116.0f * fy - 16.0f, 500.0f * (fx - fy), 200.0f * (fy - fz)};
}

Vec3 labOf(const Rgb8& c) {
  const auto& lin = srgbToLinear();
  return linearToLab(lin[c.r], lin[c.g], lin[c.b]);
}

/// The frame at working resolution: depth, Lab colour, camera points, normals.
struct Work {
  int w = 0, h = 0, ds = 1;
  std::vector<float> depth;     ///< 0 = invalid
  std::vector<Vec3> lab, point, normal;
  std::vector<std::uint8_t> has_normal;
  std::size_t idx(int x, int y) const { return static_cast<std::size_t>(y) * w + x; }
};

bool validDepth(float d, double max_depth) {
  return std::isfinite(d) && d > 0 && (max_depth <= 0 || d <= max_depth);
}

/// Block-downsampled depth and colour: the block's nearest surface (valid depths within
/// depth_jump of the block's minimum), averaged with the colours of those pixels.
Work downsample(const Frame& f, const RgbdSegmenterConfig& c) {
  Work wk;
  wk.ds = c.downsample;
  const int W = f.depth.width(), H = f.depth.height(), ds = wk.ds;
  wk.w = (W + ds - 1) / ds;
  wk.h = (H + ds - 1) / ds;
  const std::size_t n = static_cast<std::size_t>(wk.w) * wk.h;
  wk.depth.assign(n, 0.0f);
  wk.lab.assign(n, Vec3::Zero());
  wk.point.assign(n, Vec3::Zero());
  wk.normal.assign(n, Vec3::Zero());
  wk.has_normal.assign(n, 0);
  const bool colour = !f.color.empty();
  const auto& lin = srgbToLinear();
  for (int y = 0; y < wk.h; ++y)
    for (int x = 0; x < wk.w; ++x) {
      const int x0 = x * ds, y0 = y * ds, x1 = std::min(W, x0 + ds), y1 = std::min(H, y0 + ds);
      float dmin = std::numeric_limits<float>::infinity();
      for (int v = y0; v < y1; ++v)
        for (int u = x0; u < x1; ++u)
          if (validDepth(f.depth(u, v), c.max_depth)) dmin = std::min(dmin, f.depth(u, v));
      if (!std::isfinite(dmin)) continue;
      const float limit = dmin * (1.0f + static_cast<float>(c.depth_jump));
      double sd = 0, su = 0, sv = 0, sr = 0, sg = 0, sb = 0;
      int count = 0;
      for (int v = y0; v < y1; ++v)
        for (int u = x0; u < x1; ++u) {
          const float d = f.depth(u, v);
          if (!validDepth(d, c.max_depth) || d > limit) continue;
          sd += d;
          su += u;
          sv += v;
          if (colour) {
            const Rgb8& p = f.color(u, v);
            sr += lin[p.r];
            sg += lin[p.g];
            sb += lin[p.b];
          }
          ++count;
        }
      const std::size_t i = wk.idx(x, y);
      const float d = static_cast<float>(sd / count);
      wk.depth[i] = d;
      const double u = su / count, v = sv / count;
      wk.point[i] = Vec3(static_cast<float>((u - f.K.cx) / f.K.fx * d),
                         static_cast<float>((v - f.K.cy) / f.K.fy * d), d);
      if (colour)
        wk.lab[i] = linearToLab(static_cast<float>(sr / count), static_cast<float>(sg / count),
                                static_cast<float>(sb / count));
    }
  return wk;
}

/// Normals from central (else one-sided) differences of back-projected points `step` apart,
/// skipping neighbours across a depth jump; oriented towards the camera.
void computeNormals(Work& wk, const RgbdSegmenterConfig& c) {
  const float jump = static_cast<float>(c.depth_jump);
  auto consistent = [&](std::size_t i, int x, int y, int s) {
    if (x < 0 || y < 0 || x >= wk.w || y >= wk.h) return false;
    const float d = wk.depth[wk.idx(x, y)];
    return d > 0 && std::abs(d - wk.depth[i]) <= jump * wk.depth[i] * static_cast<float>(s);
  };
  auto tangent = [&](std::size_t i, int x, int y, int dx, int dy, Vec3& t) {
    for (int s = c.normal_step; s >= 1; s = s > 1 ? s / 2 : 0) {
      const bool fwd = consistent(i, x + dx * s, y + dy * s, s);
      const bool back = consistent(i, x - dx * s, y - dy * s, s);
      if (fwd && back) {
        t = wk.point[wk.idx(x + dx * s, y + dy * s)] - wk.point[wk.idx(x - dx * s, y - dy * s)];
        return true;
      }
      if (fwd) {
        t = wk.point[wk.idx(x + dx * s, y + dy * s)] - wk.point[i];
        return true;
      }
      if (back) {
        t = wk.point[i] - wk.point[wk.idx(x - dx * s, y - dy * s)];
        return true;
      }
    }
    return false;
  };
  for (int y = 0; y < wk.h; ++y)
    for (int x = 0; x < wk.w; ++x) {
      const std::size_t i = wk.idx(x, y);
      if (wk.depth[i] <= 0) continue;
      Vec3 tx, ty;
      if (!tangent(i, x, y, 1, 0, tx) || !tangent(i, x, y, 0, 1, ty)) continue;
      Vec3 n = tx.cross(ty);
      const float len = n.norm();
      if (!(len > 0)) continue;
      n /= len;
      if (n.dot(wk.point[i]) > 0) n = -n;
      wk.normal[i] = n;
      wk.has_normal[i] = 1;
    }
}

struct Edge {
  float w;
  std::uint32_t a, b;
  bool cut;     ///< across a depth jump: never merged through
  float gap;    ///< the depth (point-to-plane) part of w
};

/// 8-neighbour edges between valid pixels with their combined weights.
std::vector<Edge> buildEdges(const Work& wk, const RgbdSegmenterConfig& c, bool colour) {
  std::vector<Edge> edges;
  edges.reserve(static_cast<std::size_t>(wk.w) * wk.h * 4);
  const float jump = static_cast<float>(c.depth_jump);
  const float cw = colour ? static_cast<float>(c.colour_weight / c.colour_scale) : 0.0f;
  const float dw = static_cast<float>(c.depth_weight / c.depth_scale);
  const float nw = static_cast<float>(c.normal_weight / c.normal_scale);
  const float convex = static_cast<float>(c.convex_factor);
  constexpr std::array<std::array<int, 2>, 4> offsets{{{1, 0}, {0, 1}, {1, 1}, {-1, 1}}};
  for (int y = 0; y < wk.h; ++y)
    for (int x = 0; x < wk.w; ++x) {
      const std::size_t i = wk.idx(x, y);
      const float di = wk.depth[i];
      if (di <= 0) continue;
      for (const auto& o : offsets) {
        const int qx = x + o[0], qy = y + o[1];
        if (qx < 0 || qx >= wk.w || qy >= wk.h) continue;
        const std::size_t j = wk.idx(qx, qy);
        const float dj = wk.depth[j];
        if (dj <= 0) continue;
        const float dmin = std::min(di, dj);
        const float diag = (o[0] != 0 && o[1] != 0) ? 1.41421356f : 1.0f;
        Edge e{0.0f, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), false, 0.0f};
        if (std::abs(di - dj) > jump * dmin * diag) {
          e.cut = true;
          e.w = std::numeric_limits<float>::infinity();
          edges.push_back(e);
          continue;
        }
        float w = cw * (wk.lab[i] - wk.lab[j]).norm();
        const Vec3 delta = wk.point[j] - wk.point[i];
        const float dmean = 0.5f * (di + dj) * diag;
        if (wk.has_normal[i] && wk.has_normal[j]) {
          const Vec3& ni = wk.normal[i];
          const Vec3& nj = wk.normal[j];
          const float gap = 0.5f * (std::abs(ni.dot(delta)) + std::abs(nj.dot(delta)));
          e.gap = dw * gap / dmean;
          w += e.gap;
          const float bend = std::max(0.0f, 1.0f - ni.dot(nj));
          const bool is_convex = (ni - nj).dot(-delta) > 0;
          w += nw * bend * (is_convex ? convex : 1.0f);
        } else {
          e.gap = dw * std::abs(di - dj) / dmean;
          w += e.gap;
        }
        e.w = w;
        edges.push_back(e);
      }
    }
  return edges;
}

/// Union-find with component size and internal difference (largest MST edge).
struct Components {
  std::vector<std::uint32_t> parent, size;
  std::vector<float> internal;
  explicit Components(std::size_t n) : parent(n), size(n, 1), internal(n, 0.0f) {
    std::iota(parent.begin(), parent.end(), 0u);
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  std::uint32_t unite(std::uint32_t a, std::uint32_t b, float w) {
    if (size[a] < size[b] || (size[a] == size[b] && a > b)) std::swap(a, b);
    parent[b] = a;
    size[a] += size[b];
    internal[a] = std::max({internal[a], internal[b], w});
    return a;
  }
};

/// Merges regions below `min_area` pixels into the neighbour with the lowest mean boundary
/// weight (non-cut edges), smallest regions first. Returns the root per pixel.
void mergeSmallRegions(Components& comp, const std::vector<Edge>& edges, std::size_t min_area) {
  if (min_area <= 1) return;
  struct Link {
    double sum = 0;
    std::uint32_t count = 0;
  };
  std::map<std::uint32_t, std::map<std::uint32_t, Link>> adj;
  for (const Edge& e : edges) {
    if (e.cut) continue;
    const std::uint32_t a = comp.find(e.a), b = comp.find(e.b);
    if (a == b) continue;
    if (comp.size[a] >= min_area && comp.size[b] >= min_area) continue;
    auto& ab = adj[a][b];
    ab.sum += e.w;
    ++ab.count;
    auto& ba = adj[b][a];
    ba.sum += e.w;
    ++ba.count;
  }
  // Large regions may border several small ones; their links to small regions are enough.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> order;  // (size, root)
  for (const auto& [r, links] : adj)
    if (comp.size[r] < min_area) order.push_back({comp.size[r], r});
  std::sort(order.begin(), order.end());
  for (const auto& [size0, r0] : order) {
    (void)size0;
    const std::uint32_t r = comp.find(r0);
    if (comp.size[r] >= min_area) continue;
    auto it = adj.find(r);
    if (it == adj.end()) continue;
    std::uint32_t best = r;
    double best_w = std::numeric_limits<double>::infinity();
    for (const auto& [n, link] : it->second) {
      const double m = link.sum / link.count;
      if (m < best_w) {
        best_w = m;
        best = n;
      }
    }
    if (best == r) continue;
    // Merge r and best; fold the adjacency of both into the new root.
    std::map<std::uint32_t, Link> links_r = std::move(it->second);
    adj.erase(it);
    std::map<std::uint32_t, Link> links_b;
    if (auto jt = adj.find(best); jt != adj.end()) {
      links_b = std::move(jt->second);
      adj.erase(jt);
    }
    const std::uint32_t root = comp.unite(r, best, 0.0f);  // internal: max of both
    std::map<std::uint32_t, Link> merged;
    for (auto* src : {&links_r, &links_b})
      for (const auto& [n, link] : *src) {
        if (n == r || n == best) continue;
        auto& m = merged[n];
        m.sum += link.sum;
        m.count += link.count;
        auto& back = adj[n];
        Link moved{};
        if (auto a = back.find(r); a != back.end()) {
          moved.sum += a->second.sum;
          moved.count += a->second.count;
          back.erase(a);
        }
        if (auto b = back.find(best); b != back.end()) {
          moved.sum += b->second.sum;
          moved.count += b->second.count;
          back.erase(b);
        }
        if (moved.count) back[root] = moved;
      }
    adj[root] = std::move(merged);
  }
}

/// Merges neighbouring regions of similar mean colour joined by a smooth surface (no depth
/// jump or gap along most of their boundary), most similar pairs first, until none is left.
void mergeSimilarRegions(Components& comp, const std::vector<Edge>& edges, const Work& wk,
                         const RgbdSegmenterConfig& c) {
  if (c.merge_colour <= 0) return;
  const std::size_t n = wk.depth.size();
  std::vector<Vec3> lab_sum(n, Vec3::Zero());
  for (std::size_t i = 0; i < n; ++i)
    if (wk.depth[i] > 0) lab_sum[comp.find(static_cast<std::uint32_t>(i))] += wk.lab[i];
  struct Link {
    std::uint32_t edges = 0, cuts = 0;
    double gap = 0, weight = 0;
  };
  constexpr std::uint32_t min_boundary = 8;
  for (int pass = 0; pass < 16; ++pass) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, Link> links;
    for (const Edge& e : edges) {
      std::uint32_t a = comp.find(e.a), b = comp.find(e.b);
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      Link& l = links[{a, b}];
      ++l.edges;
      if (e.cut)
        ++l.cuts;
      else {
        l.gap += e.gap;
        l.weight += e.w;
      }
    }
    std::vector<std::pair<float, std::pair<std::uint32_t, std::uint32_t>>> candidates;
    for (const auto& [ab, l] : links) {
      const std::uint32_t open = l.edges - l.cuts;
      if (open < min_boundary || l.cuts * 10 > l.edges) continue;
      if (l.gap / open > c.merge_gap || l.weight / open > c.merge_weight) continue;
      const Vec3 ma = lab_sum[ab.first] / static_cast<float>(comp.size[ab.first]);
      const Vec3 mb = lab_sum[ab.second] / static_cast<float>(comp.size[ab.second]);
      const float de = (ma - mb).norm();
      if (de <= c.merge_colour) candidates.push_back({de, ab});
    }
    if (candidates.empty()) break;
    std::sort(candidates.begin(), candidates.end());
    std::vector<std::uint8_t> touched(n, 0);
    for (const auto& [de, ab] : candidates) {
      (void)de;
      if (touched[ab.first] || touched[ab.second]) continue;
      touched[ab.first] = touched[ab.second] = 1;
      const Vec3 sum = lab_sum[ab.first] + lab_sum[ab.second];
      const std::uint32_t root = comp.unite(ab.first, ab.second, 0.0f);
      lab_sum[root] = sum;
      touched[root] = 1;
    }
  }
}

/// Throws when the colour image's size or the intrinsics do not fit the depth image.
void checkFrame(const Frame& frame, bool colour) {
  const int W = frame.depth.width(), H = frame.depth.height();
  if (colour && (frame.color.width() != W || frame.color.height() != H))
    throw InputError("frame " + frame.id, "colour and depth images differ in size");
  if (!(frame.K.fx > 0 && frame.K.fy > 0 && std::isfinite(frame.K.fx) &&
        std::isfinite(frame.K.fy) && std::isfinite(frame.K.cx) && std::isfinite(frame.K.cy)))
    throw InputError("frame " + frame.id, "intrinsics are not valid");
}

/// Edges by weight (cut edges last), ties by their pixels, so that merging is deterministic.
void sortEdges(std::vector<Edge>& edges) {
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    if (x.w != y.w) return x.w < y.w;
    if (x.a != y.a) return x.a < y.a;
    return x.b < y.b;
  });
}

/// Felzenszwalb–Huttenlocher: in weight order, joins two components through an edge no heavier
/// than either's internal difference plus k / size.
void felzenszwalbHuttenlocher(Components& comp, const std::vector<Edge>& edges, float k) {
  for (const Edge& e : edges) {
    if (e.cut) break;  // sorted last (infinite weight)
    const std::uint32_t a = comp.find(e.a), b = comp.find(e.b);
    if (a == b) continue;
    const float ta = comp.internal[a] + k / static_cast<float>(comp.size[a]);
    const float tb = comp.internal[b] + k / static_cast<float>(comp.size[b]);
    if (e.w <= std::min(ta, tb)) comp.unite(a, b, e.w);
  }
}

/// Working-resolution region ids (dense, in pixel order of first appearance; 0 = none).
struct Regions {
  std::vector<std::uint32_t> id;  ///< per working pixel
  std::uint32_t count = 0;
};

Regions denseRegions(Components& comp, const Work& wk) {
  const std::size_t n = wk.depth.size();
  Regions regions;
  regions.id.assign(n, 0);
  std::vector<std::uint32_t> root_to_region(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (wk.depth[i] <= 0) continue;
    const std::uint32_t r = comp.find(static_cast<std::uint32_t>(i));
    if (root_to_region[r] == 0) root_to_region[r] = ++regions.count;
    regions.id[i] = root_to_region[r];
  }
  return regions;
}

/// The region of full-resolution pixel (u, v) of depth d: its cell's; on region boundaries, the
/// region of the 3×3 neighbouring cell most like the pixel (depth and colour). 0 = none.
std::uint32_t pixelRegion(const Frame& frame, const Work& wk,
                          const std::vector<std::uint32_t>& region, int u, int v, float d,
                          bool colour, const RgbdSegmenterConfig& c) {
  const int cx = u / wk.ds, cy = v / wk.ds;
  std::uint32_t label = region[wk.idx(cx, cy)];
  bool boundary = label == 0;
  if (wk.ds > 1) {
    for (int dy = -1; dy <= 1 && !boundary; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int qx = cx + dx, qy = cy + dy;
        if (qx < 0 || qy < 0 || qx >= wk.w || qy >= wk.h) continue;
        if (region[wk.idx(qx, qy)] != label) {
          boundary = true;
          break;
        }
      }
  }
  if (!boundary) return label;
  const float jump = static_cast<float>(c.depth_jump);
  const float cs = static_cast<float>(c.colour_scale), dsc = static_cast<float>(c.depth_scale);
  const Vec3 lab = colour ? labOf(frame.color(u, v)) : Vec3::Zero();
  float best = std::numeric_limits<float>::infinity();
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int qx = cx + dx, qy = cy + dy;
      if (qx < 0 || qy < 0 || qx >= wk.w || qy >= wk.h) continue;
      const std::size_t q = wk.idx(qx, qy);
      if (region[q] == 0) continue;
      const float dq = wk.depth[q];
      if (std::abs(dq - d) > jump * std::min(dq, d) * 2.0f) continue;
      const float cost = std::abs(dq - d) / (d * dsc) +
                         (colour ? (wk.lab[q] - lab).norm() / cs : 0.0f) +
                         0.25f * static_cast<float>(dx * dx + dy * dy);
      if (cost < best) {
        best = cost;
        label = region[q];
      }
    }
  return label;
}

/// Pixels per region (index 0 unused) and the number of valid-depth pixels.
struct RegionAreas {
  std::vector<std::size_t> area;
  std::size_t valid_pixels = 0;
};

/// Labels every valid full-resolution pixel with its region (pixelRegion).
RegionAreas labelFullResolution(const Frame& frame, const Work& wk, const Regions& regions,
                                bool colour, const RgbdSegmenterConfig& c, LabelImage& labels) {
  RegionAreas out;
  out.area.assign(regions.count + 1, 0);
  for (int v = 0; v < frame.depth.height(); ++v)
    for (int u = 0; u < frame.depth.width(); ++u) {
      const float d = frame.depth(u, v);
      if (!validDepth(d, c.max_depth)) continue;
      ++out.valid_pixels;
      const std::uint32_t label = pixelRegion(frame, wk, regions.id, u, v, d, colour, c);
      if (label == 0) continue;
      labels(u, v) = label;
      ++out.area[label];
    }
  return out;
}

/// The regions within the mask area limits, by descending area (ties: region id).
std::vector<std::uint32_t> keptRegions(const RegionAreas& areas, std::uint32_t regions,
                                       const RgbdSegmenterConfig& c) {
  const std::vector<std::size_t>& area = areas.area;
  const double max_area = c.max_mask_fraction * static_cast<double>(areas.valid_pixels);
  std::vector<std::uint32_t> kept;
  for (std::uint32_t r = 1; r <= regions; ++r)
    if (area[r] >= static_cast<std::size_t>(c.min_mask_area) &&
        static_cast<double>(area[r]) <= max_area)
      kept.push_back(r);
  std::sort(kept.begin(), kept.end(), [&](std::uint32_t a, std::uint32_t b) {
    return area[a] != area[b] ? area[a] > area[b] : a < b;
  });
  return kept;
}

/// Renumbers the labels 1..kept.size() in kept order; dropped regions become 0.
void renumberRegions(LabelImage& labels, const std::vector<std::uint32_t>& kept,
                     std::uint32_t regions) {
  std::vector<std::uint32_t> final_id(regions + 1, 0);
  for (std::size_t i = 0; i < kept.size(); ++i)
    final_id[kept[i]] = static_cast<std::uint32_t>(i + 1);
  for (auto& l : labels.pixels()) l = final_id[l];
}

/// A score per kept region: boundary contrast (mean edge weight leaving the region vs inside
/// it, cut edges = 4) and compactness (4πA/P² relative to a square's), at working resolution.
std::vector<float> regionScores(const std::vector<Edge>& edges, const Work& wk,
                                const Regions& regions, const std::vector<std::uint32_t>& kept) {
  const std::vector<std::uint32_t>& region = regions.id;
  const std::size_t slots = regions.count + 1;
  std::vector<double> in_sum(slots, 0), out_sum(slots, 0);
  std::vector<std::size_t> in_n(slots, 0), out_n(slots, 0), perim(slots, 0), cells(slots, 0);
  constexpr float cut_weight = 4.0f;
  for (const Edge& e : edges) {
    const std::uint32_t ra = region[e.a], rb = region[e.b];
    const double w = e.cut ? cut_weight : std::min(e.w, cut_weight);
    if (ra == rb) {
      in_sum[ra] += w;
      ++in_n[ra];
    } else {
      for (std::uint32_t r : {ra, rb}) {
        out_sum[r] += w;
        ++out_n[r];
      }
    }
  }
  for (int y = 0; y < wk.h; ++y)
    for (int x = 0; x < wk.w; ++x) {
      const std::uint32_t r = region[wk.idx(x, y)];
      if (r == 0) continue;
      ++cells[r];
      constexpr std::array<std::array<int, 2>, 4> nb{{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
      for (const auto& o : nb) {
        const int qx = x + o[0], qy = y + o[1];
        if (qx < 0 || qy < 0 || qx >= wk.w || qy >= wk.h || region[wk.idx(qx, qy)] != r)
          ++perim[r];
      }
    }
  std::vector<float> scores(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const std::uint32_t r = kept[i];
    const double inside = in_n[r] ? in_sum[r] / static_cast<double>(in_n[r]) : 0.0;
    const double boundary = out_n[r] ? out_sum[r] / static_cast<double>(out_n[r]) : cut_weight;
    const double contrast = boundary / (boundary + inside + 0.05);
    const double a = static_cast<double>(cells[r]), p = static_cast<double>(perim[r]);
    const double compact = p > 0 ? std::min(1.0, 16.0 * a / (p * p)) : 1.0;
    scores[i] =
        static_cast<float>(std::clamp(contrast * (0.6 + 0.4 * std::sqrt(compact)), 0.0, 1.0));
  }
  return scores;
}

}  // namespace

RgbdSegmenter::RgbdSegmenter(RgbdSegmenterConfig config) : config_(config) {
  try {
    config_.validate();
  } catch (const ConfigError& e) {
    throw InputError("rgbd segmenter config", e.what());
  }
}

RegionLabels RgbdSegmenter::label(const Frame& frame, std::vector<float>* scores) const {
  const RgbdSegmenterConfig& c = config_;
  RegionLabels out;
  if (scores) scores->clear();
  out.labels = LabelImage(frame.depth.width(), frame.depth.height(), 0u);
  if (frame.depth.empty()) return out;
  const bool colour = !frame.color.empty();
  checkFrame(frame, colour);

  // Graph segmentation at working resolution, then small and similar regions merged.
  Work wk = downsample(frame, c);
  computeNormals(wk, c);
  std::vector<Edge> edges = buildEdges(wk, c, colour);
  sortEdges(edges);
  Components comp(wk.depth.size());
  felzenszwalbHuttenlocher(comp, edges, static_cast<float>(c.k));
  const std::size_t ds2 = static_cast<std::size_t>(wk.ds) * wk.ds;
  mergeSmallRegions(comp, edges, (static_cast<std::size_t>(c.min_region_area) + ds2 - 1) / ds2);
  if (colour) mergeSimilarRegions(comp, edges, wk, c);

  // Full-resolution labels of the regions kept, numbered by descending area.
  const Regions regions = denseRegions(comp, wk);
  if (regions.count == 0) return out;
  const RegionAreas areas = labelFullResolution(frame, wk, regions, colour, c, out.labels);
  const std::vector<std::uint32_t> kept = keptRegions(areas, regions.count, c);
  renumberRegions(out.labels, kept, regions.count);
  out.count = kept.size();
  if (scores) *scores = regionScores(edges, wk, regions, kept);
  return out;
}

SegmentedMasks RgbdSegmenter::segment(const Frame& frame) {
  std::vector<float> scores;
  const RegionLabels regions = label(frame, &scores);
  SegmentedMasks out;
  const int W = regions.labels.width(), H = regions.labels.height();
  out.masks.assign(regions.count, MaskImage(W, H, 0));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (const std::uint32_t l = regions.labels(x, y)) out.masks[l - 1](x, y) = 1;
  out.scores = std::move(scores);
  return out;
}

ColorImage overlayMasks(const ColorImage& image, const std::vector<MaskImage>& masks,
                        double opacity) {
  ColorImage out = image;
  const float a = static_cast<float>(std::clamp(opacity, 0.0, 1.0));
  for (std::size_t m = 0; m < masks.size(); ++m) {
    const MaskImage& mask = masks[m];
    if (mask.width() != image.width() || mask.height() != image.height())
      throw InputError("overlay: mask " + std::to_string(m) + " is not the image's size");
    // Well-separated hues (golden angle), full saturation.
    const double hue = std::fmod(static_cast<double>(m) * 137.508, 360.0) / 60.0;
    const double f = hue - std::floor(hue);
    const int sector = static_cast<int>(hue) % 6;
    const double q = 1 - f, t = f;
    const std::array<std::array<double, 3>, 6> rgb{
        {{1, t, 0}, {q, 1, 0}, {0, 1, t}, {0, q, 1}, {t, 0, 1}, {1, 0, q}}};
    const auto& col = rgb[static_cast<std::size_t>(sector)];
    const Rgb8 colour{static_cast<std::uint8_t>(255 * col[0]),
                      static_cast<std::uint8_t>(255 * col[1]),
                      static_cast<std::uint8_t>(255 * col[2])};
    for (int y = 0; y < mask.height(); ++y)
      for (int x = 0; x < mask.width(); ++x) {
        if (!mask(x, y)) continue;
        const bool edge = x == 0 || y == 0 || x + 1 == mask.width() || y + 1 == mask.height() ||
                          !mask(x - 1, y) || !mask(x + 1, y) || !mask(x, y - 1) ||
                          !mask(x, y + 1);
        Rgb8& p = out(x, y);
        if (edge) {
          p = colour;
          continue;
        }
        auto mix = [a](std::uint8_t base, std::uint8_t over) {
          return static_cast<std::uint8_t>(std::lround((1 - a) * base + a * over));
        };
        p = {mix(p.r, colour.r), mix(p.g, colour.g), mix(p.b, colour.b)};
      }
  }
  return out;
}

}  // namespace og
