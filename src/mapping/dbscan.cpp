#include "og/mapping/dbscan.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <stdexcept>

namespace og {
namespace {

// nanoflann view of float points, read as doubles (Open3D keeps double points).
struct CloudAdaptor {
  std::span<const Eigen::Vector3f> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const {
    return static_cast<double>(points[i][static_cast<Eigen::Index>(d)]);
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<
    nanoflann::L2_Simple_Adaptor<double, CloudAdaptor, double, std::uint32_t>, CloudAdaptor, 3,
    std::uint32_t>;

// The radius nanoflann is given: it keeps d² < radius, so the next double up gives d² ≤ eps².
double searchRadius(double eps, bool inclusive) {
  const double r2 = eps * eps;
  return inclusive ? std::nextafter(r2, std::numeric_limits<double>::infinity()) : r2;
}

// Open3D's labelling. counts[i] = neighbourhood size of i; forEach(i, f) calls f(j) for every
// neighbour j of i (itself included).
template <class ForEach>
std::vector<int> labelClusters(std::size_t n, std::span<const std::uint32_t> counts,
                               std::size_t min_points, ForEach&& forEach,
                               std::vector<std::uint32_t>& stack) {
  constexpr int kUndefined = -2;
  std::vector<int> labels(n, kUndefined);
  int cluster = 0;
  for (std::size_t idx = 0; idx < n; ++idx) {
    if (labels[idx] != kUndefined) continue;
    if (counts[idx] < min_points) {
      labels[idx] = kDbscanNoise;
      continue;
    }
    labels[idx] = cluster;
    stack.clear();
    forEach(static_cast<std::uint32_t>(idx), [&](std::uint32_t j) {
      if (labels[j] < 0) stack.push_back(j);
    });
    while (!stack.empty()) {
      const std::uint32_t nb = stack.back();
      stack.pop_back();
      if (labels[nb] == kDbscanNoise) {
        labels[nb] = cluster;  // border point first reached by this cluster
        continue;
      }
      if (labels[nb] != kUndefined) continue;
      labels[nb] = cluster;
      if (counts[nb] >= min_points) {
        forEach(nb, [&](std::uint32_t j) {
          if (labels[j] < 0) stack.push_back(j);
        });
      }
    }
    ++cluster;
  }
  return labels;
}

// Neighbour lists (sorted by index) of every point, from a k-d tree.
std::vector<std::vector<std::uint32_t>> radiusNeighbours(std::span<const Eigen::Vector3f> points,
                                                         double eps, bool inclusive) {
  std::vector<std::vector<std::uint32_t>> out(points.size());
  if (points.empty()) return out;
  CloudAdaptor adaptor{points};
  KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  const double radius = searchRadius(eps, inclusive);
  const auto n = static_cast<long>(points.size());
#pragma omp parallel if (n > 2048)
  {
    std::vector<std::pair<std::uint32_t, double>> matches;
#pragma omp for schedule(static)
    for (long i = 0; i < n; ++i) {
      const Eigen::Vector3d q = points[static_cast<std::size_t>(i)].cast<double>();
      matches.clear();
      tree.radiusSearch(q.data(), radius, matches, nanoflann::SearchParams(32, 0.0f, false));
      auto& row = out[static_cast<std::size_t>(i)];
      row.reserve(matches.size());
      for (const auto& m : matches) row.push_back(m.first);
      std::sort(row.begin(), row.end());
    }
  }
  return out;
}

}  // namespace

std::vector<int> dbscanFromNeighbours(std::span<const std::vector<std::uint32_t>> neighbours,
                                      std::size_t min_points) {
  std::vector<std::uint32_t> counts(neighbours.size());
  for (std::size_t i = 0; i < neighbours.size(); ++i)
    counts[i] = static_cast<std::uint32_t>(neighbours[i].size());
  std::vector<std::uint32_t> stack;
  return labelClusters(
      neighbours.size(), counts, min_points,
      [&](std::uint32_t i, auto&& f) {
        for (std::uint32_t j : neighbours[i]) f(j);
      },
      stack);
}

std::vector<int> dbscanNeighbourLists(std::span<const Eigen::Vector3f> points,
                                      const DbscanParams& params) {
  if (!(params.eps > 0)) throw std::invalid_argument("dbscan: eps must be > 0");
  const auto neighbours = radiusNeighbours(points, params.eps, params.inclusive);
  return dbscanFromNeighbours(neighbours, params.min_points);
}

namespace {

// d² as nanoflann's L2_Simple_Adaptor sums it (double, axis by axis), so the neighbour test is
// bit-for-bit that of the k-d tree search.
inline double dist2(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  double r = 0;
  for (int d = 0; d < 3; ++d) {
    const double diff = static_cast<double>(a[d]) - static_cast<double>(b[d]);
    r += diff * diff;
  }
  return r;
}

// Grid DBSCAN. Cells have side eps/2, so every two points of a cell are neighbours (d² ≤ ¾eps²)
// and every neighbour lies within two cells on each axis. Open3D's labels follow from three
// facts: clusters are the connected components of core points (core–core pairs within eps),
// numbered by their smallest core index; a non-core point takes the smallest label among its
// core neighbours; the rest is noise. So no neighbour list is built: cores are counted with an
// early exit (a cell of ≥ min_points points is all core), components joined cell by cell.
std::vector<int> dbscanGrid(std::span<const Eigen::Vector3f> points, const DbscanParams& params) {
  const std::size_t n = points.size();
  std::vector<int> labels(n, kDbscanNoise);
  if (n == 0) return labels;
  const double eps2 = params.eps * params.eps;
  const auto near = [&](std::uint32_t a, std::uint32_t b) {
    const double d = dist2(points[a], points[b]);
    return params.inclusive ? d <= eps2 : d < eps2;
  };
  const std::size_t min_points = params.min_points;

  // Cells: points sorted by cell key (index order within a cell). No coordinate may lie within
  // rounding of a cell wall (its cell would be uncertain, and a neighbour pair could then be
  // three cells apart): the grid is shifted until none does.
  const double side = params.eps / 2;
  Eigen::Vector3d lo = points[0].cast<double>();
  for (const auto& p : points) lo = lo.cwiseMin(p.cast<double>());
  constexpr std::int64_t kAxis = 1 << 20;  // cells per axis before keys would collide
  std::vector<std::array<std::int64_t, 3>> cell_of(n);
  bool placed = false;
  for (int attempt = 0; attempt < 4 && !placed; ++attempt) {
    const double shift = (0.5 + 0.1234567 * attempt) * side;
    placed = true;
    for (std::size_t i = 0; i < n && placed; ++i)
      for (int d = 0; d < 3; ++d) {
        const double q = (static_cast<double>(points[i][d]) - lo[d] + shift) / side;
        const double c = std::floor(q);
        if (!(c < static_cast<double>(kAxis - 3)) || q - c < 1e-9 || c + 1 - q < 1e-9) {
          placed = false;
          break;
        }
        cell_of[i][static_cast<std::size_t>(d)] = static_cast<std::int64_t>(c);
      }
  }
  if (!placed) return dbscanNeighbourLists(points, params);  // kilometres wide, or a lattice
  const auto key = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
    return (static_cast<std::uint64_t>(x) * kAxis + static_cast<std::uint64_t>(y)) * kAxis +
           static_cast<std::uint64_t>(z);
  };
  std::vector<std::uint32_t> order(n);
  std::vector<std::uint64_t> point_key(n);
  for (std::size_t i = 0; i < n; ++i) {
    order[i] = static_cast<std::uint32_t>(i);
    point_key[i] = key(cell_of[i][0], cell_of[i][1], cell_of[i][2]);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return point_key[a] < point_key[b]; });
  std::vector<std::uint64_t> cell_key;
  std::vector<std::uint32_t> cell_start;  // into order
  for (std::size_t k = 0; k < n; ++k)
    if (k == 0 || point_key[order[k]] != point_key[order[k - 1]]) {
      cell_key.push_back(point_key[order[k]]);
      cell_start.push_back(static_cast<std::uint32_t>(k));
    }
  const std::size_t cells = cell_key.size();
  cell_start.push_back(static_cast<std::uint32_t>(n));
  std::vector<std::uint32_t> point_cell(n);
  for (std::size_t c = 0; c < cells; ++c)
    for (std::uint32_t k = cell_start[c]; k < cell_start[c + 1]; ++k)
      point_cell[order[k]] = static_cast<std::uint32_t>(c);
  // Each cell's neighbour cells (those within two steps on every axis, minus the corners no
  // pair can reach), nearest first so that core counting stops early.
  struct Offset {
    int dx, dy, dz, gap;
  };
  static const std::vector<Offset> offsets = [] {
    std::vector<Offset> o;
    for (int dx = -2; dx <= 2; ++dx)
      for (int dy = -2; dy <= 2; ++dy)
        for (int dz = -2; dz <= 2; ++dz) {
          // Closest approach in cell sides: (|d| − 1)+ per axis; beyond 2 sides (= eps), none.
          const int gx = std::max(0, std::abs(dx) - 1), gy = std::max(0, std::abs(dy) - 1),
                    gz = std::max(0, std::abs(dz) - 1);
          const int gap = gx * gx + gy * gy + gz * gz;
          if (gap >= 4 || (dx == 0 && dy == 0 && dz == 0)) continue;
          o.push_back({dx, dy, dz, gap});
        }
    std::stable_sort(o.begin(), o.end(), [](const Offset& a, const Offset& b) { return a.gap < b.gap; });
    return o;
  }();
  // A neighbour's key is the cell's key plus a constant per offset, so walking the cells in key
  // order, one cursor per offset only moves forward: no lookups, no cache misses.
  std::vector<std::uint32_t> nb_offset(cells + 1, 0), nb_cells;
  std::vector<std::uint8_t> nb_touching;  // the neighbour cell shares a face, edge or corner
  {
    std::vector<std::size_t> cursor(offsets.size(), 0);
    for (std::size_t c = 0; c < cells; ++c) {
      const auto& xyz = cell_of[order[cell_start[c]]];
      for (std::size_t o = 0; o < offsets.size(); ++o) {
        const Offset& off = offsets[o];
        if (xyz[0] + off.dx < 0 || xyz[1] + off.dy < 0 || xyz[2] + off.dz < 0) continue;
        const std::uint64_t target = key(xyz[0] + off.dx, xyz[1] + off.dy, xyz[2] + off.dz);
        std::size_t& k = cursor[o];
        while (k < cells && cell_key[k] < target) ++k;
        if (k < cells && cell_key[k] == target) {
          nb_cells.push_back(static_cast<std::uint32_t>(k));
          nb_touching.push_back(off.gap == 0 ? 1 : 0);
        }
      }
      nb_offset[c + 1] = static_cast<std::uint32_t>(nb_cells.size());
    }
  }
  const auto cellPoints = [&](std::uint32_t c) {
    return std::span<const std::uint32_t>(order.data() + cell_start[c],
                                          cell_start[c + 1] - cell_start[c]);
  };

  // Core points.
  std::vector<std::uint8_t> core(n, 0);
  for (std::uint32_t c = 0; c < cells; ++c) {
    const auto own = cellPoints(c);
    if (own.size() >= min_points) {
      for (std::uint32_t p : own) core[p] = 1;
      continue;
    }
    for (std::uint32_t p : own) {
      std::size_t count = own.size();
      for (std::uint32_t e = nb_offset[c]; e < nb_offset[c + 1] && count < min_points; ++e)
        for (std::uint32_t q : cellPoints(nb_cells[e]))
          if (near(p, q) && ++count >= min_points) break;
      core[p] = count >= min_points ? 1 : 0;
    }
  }

  // Components of core points, cell by cell (the cores of one cell are all connected).
  std::vector<std::uint32_t> parent(cells);
  for (std::uint32_t c = 0; c < cells; ++c) parent[c] = c;
  const auto find = [&](std::uint32_t c) {
    while (parent[c] != c) c = parent[c] = parent[parent[c]];
    return c;
  };
  std::vector<std::uint8_t> has_core(cells, 0);
  for (std::uint32_t p = 0; p < n; ++p)
    if (core[p]) has_core[point_cell[p]] = 1;
  // Touching cells first: they nearly always join, so the farther pairs, whose tests mostly
  // fail, are then already in one component and skipped.
  for (int pass = 0; pass < 2; ++pass) {
    for (std::uint32_t a = 0; a < cells; ++a) {
      if (!has_core[a]) continue;
      for (std::uint32_t e = nb_offset[a]; e < nb_offset[a + 1]; ++e) {
        const std::uint32_t b = nb_cells[e];
        if ((nb_touching[e] != 0) != (pass == 0)) continue;
        if (b < a || !has_core[b]) continue;
        std::uint32_t ra = find(a), rb = find(b);
        if (ra == rb) continue;
        bool joined = false;
        for (std::uint32_t p : cellPoints(a)) {
          if (!core[p]) continue;
          for (std::uint32_t q : cellPoints(b))
            if (core[q] && near(p, q)) {
              joined = true;
              break;
            }
          if (joined) break;
        }
        if (joined) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
    }
  }

  // Labels: components numbered by their smallest core index, borders by their best neighbour.
  std::vector<int> component_label(cells, -1);
  int next = 0;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (!core[p]) continue;
    const std::uint32_t r = find(point_cell[p]);
    if (component_label[r] < 0) component_label[r] = next++;
    labels[p] = component_label[r];
  }
  for (std::uint32_t p = 0; p < n; ++p) {
    if (core[p]) continue;
    const std::uint32_t c = point_cell[p];
    int best = -1;
    const auto consider = [&](std::uint32_t q) {
      if (!core[q]) return;
      const int l = labels[q];
      if ((best < 0 || l < best) && (point_cell[q] == c || near(p, q))) best = l;
    };
    for (std::uint32_t q : cellPoints(c)) consider(q);
    for (std::uint32_t e = nb_offset[c]; e < nb_offset[c + 1]; ++e)
      for (std::uint32_t q : cellPoints(nb_cells[e])) consider(q);
    labels[p] = best;
  }
  return labels;
}

}  // namespace

std::vector<int> dbscan(std::span<const Eigen::Vector3f> points, const DbscanParams& params) {
  if (!(params.eps > 0)) throw std::invalid_argument("dbscan: eps must be > 0");
  for (const auto& p : points)
    if (!p.allFinite()) return dbscanNeighbourLists(points, params);
  return dbscanGrid(points, params);
}

int largestCluster(std::span<const int> labels) {
  int max_label = -1;
  for (int l : labels) max_label = std::max(max_label, l);
  if (max_label < 0) return -1;
  std::vector<std::size_t> count(static_cast<std::size_t>(max_label) + 1, 0);
  std::vector<std::size_t> first(count.size(), labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 0) continue;
    const auto l = static_cast<std::size_t>(labels[i]);
    if (count[l]++ == 0) first[l] = i;
  }
  int best = -1;
  for (std::size_t l = 0; l < count.size(); ++l) {
    if (count[l] == 0) continue;
    if (best < 0 || count[l] > count[static_cast<std::size_t>(best)] ||
        (count[l] == count[static_cast<std::size_t>(best)] &&
         first[l] < first[static_cast<std::size_t>(best)]))
      best = static_cast<int>(l);
  }
  return best;
}

SceneClusterer::SceneClusterer(std::span<const Eigen::Vector3f> points, double eps,
                               std::size_t max_bytes, double max_mean_neighbours)
    : eps_(eps), points_(points.begin(), points.end()) {
  if (!(eps > 0)) throw std::invalid_argument("SceneClusterer: eps must be > 0");
  const std::size_t n = points_.size();
  if (n == 0) return;
  const double radius = searchRadius(eps, true);
  const double eps2 = eps * eps;

  // Estimate the graph's size before building it: neighbourhoods of an even sample, counted in
  // an even subsample of at most 64k points (scaled up), so that a cloud too large or too dense
  // for a graph costs no k-d tree of all its points.
  {
    const std::size_t step = std::max<std::size_t>(1, n / 65536);
    std::vector<Eigen::Vector3f> thin;
    thin.reserve(n / step + 1);
    for (std::size_t i = 0; i < n; i += step) thin.push_back(points_[i]);
    CloudAdaptor thin_adaptor{thin};
    KdTree thin_tree(3, thin_adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    const std::size_t samples = std::min<std::size_t>(n, 512);
    std::vector<std::pair<std::uint32_t, double>> matches;
    double total = 0;
    for (std::size_t s = 0; s < samples; ++s) {
      const std::size_t i = s * n / samples;
      const Eigen::Vector3d q = points_[i].cast<double>();
      matches.clear();
      thin_tree.radiusSearch(q.data(), radius, matches, nanoflann::SearchParams(32, 0.0f, false));
      total += static_cast<double>(matches.size()) * static_cast<double>(step);
    }
    const double mean = total / static_cast<double>(samples);
    const double estimate = mean * static_cast<double>(n) * sizeof(std::uint32_t) +
                            static_cast<double>(n + 1) * sizeof(std::uint64_t);
    if (estimate > static_cast<double>(max_bytes)) return;
    // Dense clouds: building the graph costs more than the grid DBSCAN of every subset
    // (synth medium, 81 neighbours: 2.0 s against 0.1 s; ScanNet, 19: the graph wins).
    if (mean > max_mean_neighbours) return;
  }
  CloudAdaptor adaptor{points_};
  KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));

  // Rows in chunks, concatenated in order (deterministic for any thread count).
  constexpr std::size_t kChunk = 2048;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<std::uint32_t>> chunk_rows(chunks), chunk_sizes(chunks);
  std::vector<std::vector<std::uint8_t>> chunk_boundary(chunks);
  bool any_boundary = false;
#pragma omp parallel if (chunks > 1)
  {
    std::vector<std::pair<std::uint32_t, double>> matches;
#pragma omp for schedule(dynamic) reduction(|| : any_boundary)
    for (long c = 0; c < static_cast<long>(chunks); ++c) {
      auto& rows = chunk_rows[static_cast<std::size_t>(c)];
      auto& sizes = chunk_sizes[static_cast<std::size_t>(c)];
      auto& boundary = chunk_boundary[static_cast<std::size_t>(c)];
      const std::size_t begin = static_cast<std::size_t>(c) * kChunk;
      const std::size_t end = std::min(n, begin + kChunk);
      for (std::size_t i = begin; i < end; ++i) {
        const Eigen::Vector3d q = points_[i].cast<double>();
        matches.clear();
        tree.radiusSearch(q.data(), radius, matches, nanoflann::SearchParams(32, 0.0f, false));
        std::sort(matches.begin(), matches.end());
        sizes.push_back(static_cast<std::uint32_t>(matches.size()));
        for (const auto& m : matches) {
          rows.push_back(m.first);
          const bool on = m.second == eps2;
          boundary.push_back(on ? 1 : 0);
          any_boundary = any_boundary || on;
        }
      }
    }
  }
  offsets_.assign(n + 1, 0);
  std::size_t total = 0;
  for (const auto& r : chunk_rows) total += r.size();
  neighbours_.reserve(total);
  if (any_boundary) on_boundary_.reserve(total);
  std::size_t row = 0;
  for (std::size_t c = 0; c < chunks; ++c) {
    for (std::uint32_t s : chunk_sizes[c]) {
      offsets_[row + 1] = offsets_[row] + s;
      ++row;
    }
    neighbours_.insert(neighbours_.end(), chunk_rows[c].begin(), chunk_rows[c].end());
    if (any_boundary)
      on_boundary_.insert(on_boundary_.end(), chunk_boundary[c].begin(), chunk_boundary[c].end());
    std::vector<std::uint32_t>().swap(chunk_rows[c]);
  }
}

std::size_t SceneClusterer::graphBytes() const noexcept {
  return offsets_.size() * sizeof(std::uint64_t) + neighbours_.size() * sizeof(std::uint32_t) +
         on_boundary_.size();
}

std::vector<int> SceneClusterer::clusterWithTree(const VertexSet& subset, std::size_t min_points,
                                                 bool inclusive) const {
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(subset.size());
  for (VertexId v : subset) pts.push_back(points_[v]);
  return dbscan(pts, DbscanParams{eps_, min_points, inclusive});
}

std::vector<int> SceneClusterer::cluster(const VertexSet& subset, std::size_t min_points,
                                         bool inclusive, Workspace& ws) const {
  if (subset.empty()) return {};
  if (subset.ids().back() >= points_.size())
    throw std::out_of_range("SceneClusterer::cluster: vertex id out of range");
  if (!precomputed()) return clusterWithTree(subset, min_points, inclusive);

  if (ws.position.size() != points_.size()) ws.position.assign(points_.size(), -1);
  const std::size_t n = subset.size();
  for (std::size_t k = 0; k < n; ++k) ws.position[subset[k]] = static_cast<std::int32_t>(k);
  const bool skip_boundary = !inclusive && !on_boundary_.empty();
  auto forEach = [&](std::uint32_t k, auto&& f) {
    const VertexId v = subset[k];
    for (std::uint64_t e = offsets_[v]; e < offsets_[v + 1]; ++e) {
      const std::int32_t p = ws.position[neighbours_[e]];
      if (p < 0) continue;
      if (skip_boundary && on_boundary_[e]) continue;
      f(static_cast<std::uint32_t>(p));
    }
  };
  ws.counts.assign(n, 0);
  for (std::uint32_t k = 0; k < n; ++k) {
    std::uint32_t c = 0;
    forEach(k, [&](std::uint32_t) { ++c; });
    ws.counts[k] = c;
  }
  auto labels = labelClusters(n, ws.counts, min_points, forEach, ws.stack);
  for (VertexId v : subset) ws.position[v] = -1;
  return labels;
}

std::vector<int> dbscanCosine(std::span<const std::vector<float>> features, double eps,
                              std::size_t min_points) {
  const std::size_t n = features.size();
  if (n == 0) return {};
  const std::size_t dim = features[0].size();
  Eigen::MatrixXd unit(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(dim));
  for (std::size_t i = 0; i < n; ++i) {
    if (features[i].size() != dim)
      throw std::invalid_argument("dbscanCosine: feature dimensions differ");
    double s = 0;
    for (float x : features[i]) s += static_cast<double>(x) * x;
    const double norm = std::sqrt(s);
    for (std::size_t k = 0; k < dim; ++k)
      unit(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) =
          norm > 0 ? features[i][k] / norm : 0.0;
  }
  const Eigen::MatrixXd gram = unit * unit.transpose();
  std::vector<std::vector<std::uint32_t>> neighbours(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (i == j || 1.0 - gram(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) <= eps)
        neighbours[i].push_back(static_cast<std::uint32_t>(j));
  return dbscanFromNeighbours(neighbours, min_points);
}

}  // namespace og
