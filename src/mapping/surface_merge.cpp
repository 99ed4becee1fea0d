#include "og/mapping/surface_merge.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "og/mapping/cgsm.hpp"

namespace og {
namespace {

// Least-squares plane of the points of `ids` with keep[k] set; nullopt when degenerate.
std::optional<SurfacePlane> planeOf(std::span<const Eigen::Vector3f> points,
                                    std::span<const VertexId> ids,
                                    const std::vector<std::uint8_t>& keep) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (std::size_t k = 0; k < ids.size(); ++k)
    if (keep[k]) sum += points[ids[k]].cast<double>(), ++n;
  if (n < 3) return std::nullopt;
  const Eigen::Vector3d c = sum / static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < ids.size(); ++k)
    if (keep[k]) {
      const Eigen::Vector3d d = points[ids[k]].cast<double>() - c;
      cov += d * d.transpose();
    }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success || eig.eigenvalues()(1) <= 1e-12 * eig.eigenvalues()(2))
    return std::nullopt;  // collinear or a single point
  SurfacePlane p;
  p.normal = eig.eigenvectors().col(0).normalized();
  if (p.normal.z() < 0) p.normal = -p.normal;
  p.centroid = c;
  p.inliers = n;
  return p;
}

using Cell = std::array<std::int64_t, 3>;
struct CellHash {
  std::size_t operator()(const Cell& c) const noexcept {
    return static_cast<std::size_t>(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
  }
};

Cell cellOf(const Eigen::Vector3f& p, double size) {
  return {static_cast<std::int64_t>(std::floor(p.x() / size)),
          static_cast<std::int64_t>(std::floor(p.y() / size)),
          static_cast<std::int64_t>(std::floor(p.z() / size))};
}

// Columns (wall_cell squares) holding scene points in the wall band above the floor.
struct WallColumns {
  double cell = 0.1;
  std::unordered_set<std::uint64_t> cells;

  static std::uint64_t key(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(x) << 32) ^ (static_cast<std::uint64_t>(y) & 0xffffffffULL);
  }
  std::int64_t index(double v) const { return static_cast<std::int64_t>(std::floor(v / cell)); }
  // True when the segment a → b (x, y) crosses an occupied column.
  bool blocks(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const Eigen::Vector2d d = (b - a).head<2>();
    const auto steps = static_cast<int>(std::ceil(d.norm() / (0.25 * cell)));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector2d p = a.head<2>() + d * (steps ? static_cast<double>(k) / steps : 0.0);
      if (cells.count(key(index(p.x()), index(p.y())))) return true;
    }
    return false;
  }
};

WallColumns wallColumns(std::span<const Eigen::Vector3f> points, double floor_z,
                        const SurfaceMergeConfig& c) {
  WallColumns w;
  w.cell = c.wall_cell;
  if (c.wall_to <= c.wall_from) return w;
  for (const Eigen::Vector3f& p : points) {
    const double h = static_cast<double>(p.z()) - floor_z;
    if (p.allFinite() && h >= c.wall_from && h <= c.wall_to)
      w.cells.insert(WallColumns::key(w.index(p.x()), w.index(p.y())));
  }
  return w;
}

}  // namespace

void peelSurfaces(std::vector<Instance>& list, std::span<const std::optional<SurfacePlane>> plane,
                  std::span<const Eigen::Vector3f> points, double floor_z,
                  const SurfaceMergeConfig& c, SurfaceMergeReport& rep) {
  if (plane.size() != list.size())
    throw std::invalid_argument("peelSurfaces: one plane (or none) per instance");
  const double max_z = std::sin(c.max_angle_deg * std::numbers::pi / 180.0);
  const double min_z = std::cos(c.max_angle_deg * std::numbers::pi / 180.0);
  const auto min_contact = static_cast<std::size_t>(c.min_contact);
  std::vector<std::size_t> takers, others;  // walls and floor pieces; the non-surfaces
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (plane[i]) {
      if (plane[i]->normal.z() >= min_z &&
          std::abs(plane[i]->centroid.z() - floor_z) <= c.max_offset) {
        takers.push_back(i);  // a floor piece
        continue;
      }
      if (std::abs(plane[i]->normal.z()) > max_z) continue;
      float top = -std::numeric_limits<float>::infinity();
      float bottom = std::numeric_limits<float>::infinity();
      for (VertexId v : list[i].vertices) {
        top = std::max(top, points[v].z());
        bottom = std::min(bottom, points[v].z());
      }
      if (static_cast<double>(top) >= floor_z + c.wall_to &&
          static_cast<double>(bottom) <= floor_z + c.wall_bottom)
        takers.push_back(i);  // a wall
    } else if (list[i].size() >= static_cast<std::size_t>(c.min_vertices)) {
      others.push_back(i);  // large enough to be a surface, and its fit said it is none
    }
  }
  for (std::size_t i : others) {
    bool gave = false;
    for (std::size_t s : takers) {
      Instance& inst = list[i];
      const SurfacePlane& p = *plane[s];
      Instance piece;
      piece.merge_count = 0;
      std::vector<VertexId> ids;
      std::vector<std::uint8_t> keep(inst.size(), 1);
      for (std::size_t k = 0; k < inst.size(); ++k)
        if (std::abs(p.normal.dot(points[inst.vertices[k]].cast<double>() - p.centroid)) <=
            c.plane_tolerance) {
          keep[k] = 0;
          ids.push_back(inst.vertices[k]);
          piece.counts.push_back(inst.counts[k]);
        }
      if (ids.size() < min_contact) continue;
      piece.vertices = VertexSet::fromSorted(std::move(ids));
      if (contactCount(points, piece.vertices, list[s].vertices, c.contact_distance) < min_contact)
        continue;
      rep.peeled += piece.size();
      keepVertices(inst, keep);
      mergeInto(list[s], piece);
      gave = true;
    }
    rep.peeled_from += gave;
  }
}

std::optional<SurfacePlane> fitSurfacePlane(std::span<const Eigen::Vector3f> points,
                                            const VertexSet& vertices, double tolerance) {
  const auto ids = vertices.ids();
  std::vector<std::uint8_t> keep(ids.size(), 1);
  std::optional<SurfacePlane> plane = planeOf(points, ids, keep);
  for (double scale : {4.0, 2.0, 1.0}) {
    if (!plane) return std::nullopt;
    const double t = scale * tolerance;
    for (std::size_t k = 0; k < ids.size(); ++k)
      keep[k] = std::abs(plane->normal.dot(points[ids[k]].cast<double>() - plane->centroid)) <= t;
    std::optional<SurfacePlane> refit = planeOf(points, ids, keep);
    if (!refit) break;  // keep the last non-degenerate plane
    plane = refit;
  }
  if (!plane) return std::nullopt;
  std::size_t in = 0;
  for (VertexId v : ids)
    in += std::abs(plane->normal.dot(points[v].cast<double>() - plane->centroid)) <= tolerance;
  plane->inliers = in;
  plane->inlier_share = ids.empty() ? 0.0 : static_cast<double>(in) / static_cast<double>(ids.size());
  return plane;
}

std::size_t contactCount(std::span<const Eigen::Vector3f> points, const VertexSet& a,
                         const VertexSet& b, double distance) {
  std::unordered_map<Cell, std::vector<VertexId>, CellHash> grid;
  for (VertexId v : b) grid[cellOf(points[v], distance)].push_back(v);
  const double d2 = distance * distance;
  std::size_t n = 0;
  for (VertexId v : a) {
    const Eigen::Vector3f& p = points[v];
    const Cell c = cellOf(p, distance);
    bool hit = false;
    for (std::int64_t dx = -1; dx <= 1 && !hit; ++dx)
      for (std::int64_t dy = -1; dy <= 1 && !hit; ++dy)
        for (std::int64_t dz = -1; dz <= 1 && !hit; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (VertexId w : it->second)
            if (static_cast<double>((points[w] - p).squaredNorm()) <= d2) {
              hit = true;
              break;
            }
        }
    n += hit;
  }
  return n;
}

SurfaceMergeReport mergeSurfaces(std::vector<Instance>& list, std::span<const Eigen::Vector3f> points,
                                 std::optional<double> floor_z, const SurfaceMergeConfig& c) {
  c.validate();
  SurfaceMergeReport rep;
  if (!c.enabled) return rep;
  // Which instances are surfaces, and which of those floor pieces.
  const double min_dot = std::cos(c.max_angle_deg * std::numbers::pi / 180.0);
  std::vector<std::optional<SurfacePlane>> plane(list.size());
  std::vector<std::uint8_t> floor_piece(list.size(), 0);
#pragma omp parallel for schedule(dynamic) if (list.size() > 8)
  for (long i = 0; i < static_cast<long>(list.size()); ++i) {
    const Instance& inst = list[static_cast<std::size_t>(i)];
    if (inst.size() < static_cast<std::size_t>(c.min_vertices)) continue;
    auto p = fitSurfacePlane(points, inst.vertices, c.plane_tolerance);
    if (p && p->inlier_share >= c.min_inlier_share) plane[static_cast<std::size_t>(i)] = p;
  }
  std::vector<std::size_t> surfaces;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!plane[i]) continue;
    surfaces.push_back(i);
    floor_piece[i] = floor_z && plane[i]->normal.z() >= min_dot &&
                     std::abs(plane[i]->centroid.z() - *floor_z) <= c.max_offset;
    rep.floor_pieces += floor_piece[i];
  }
  rep.surfaces = surfaces.size();

  WallColumns walls;
  if (floor_z && rep.floor_pieces > 1) walls = wallColumns(points, *floor_z, c);

  std::vector<std::vector<std::uint32_t>> adj(list.size());
  for (std::size_t a = 0; a < surfaces.size(); ++a)
    for (std::size_t b = a + 1; b < surfaces.size(); ++b) {
      const std::size_t i = surfaces[a], j = surfaces[b];
      const SurfacePlane &pi = *plane[i], &pj = *plane[j];
      if (std::abs(pi.normal.dot(pj.normal)) < min_dot) continue;
      if (std::abs(pi.normal.dot(pj.centroid - pi.centroid)) > c.max_offset ||
          std::abs(pj.normal.dot(pi.centroid - pj.centroid)) > c.max_offset)
        continue;
      // Floors of two rooms stay apart, whichever rule would join them.
      if (floor_piece[i] && floor_piece[j] && walls.blocks(pi.centroid, pj.centroid)) {
        ++rep.walled_off;
        continue;
      }
      const double cs = featureCosine(list[i].feature_sum, list[j].feature_sum);
      bool join = false;
      if (c.floor && floor_piece[i] && floor_piece[j] && cs >= c.floor_cosine) {
        join = true;
        ++rep.floor_merges;
      } else if (c.contact && cs >= c.contact_cosine) {
        const Instance& small = list[i].size() <= list[j].size() ? list[i] : list[j];
        const Instance& large = &small == &list[i] ? list[j] : list[i];
        if (contactCount(points, small.vertices, large.vertices, c.contact_distance) >=
            static_cast<std::size_t>(c.min_contact)) {
          join = true;
          ++rep.contact_merges;
        }
      }
      if (join) {
        adj[i].push_back(static_cast<std::uint32_t>(j));
        adj[j].push_back(static_cast<std::uint32_t>(i));
      }
    }

  // Each component into its first member, in index order; survivors keep their order.
  std::vector<std::uint8_t> absorbed(list.size(), 0);
  for (std::vector<std::uint32_t>& members : connectedComponents(adj)) {
    std::sort(members.begin(), members.end());
    for (std::size_t k = 1; k < members.size(); ++k) {
      mergeInto(list[members[0]], list[members[k]]);
      absorbed[members[k]] = 1;
      ++rep.merged;
    }
  }
  std::size_t w = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (absorbed[i]) continue;
    if (w != i) {
      list[w] = std::move(list[i]);
      plane[w] = plane[i];  // a component keeps its first member's plane (they agree)
    }
    ++w;
  }
  list.resize(w);
  plane.resize(w);
  if (c.peel && floor_z) peelSurfaces(list, plane, points, *floor_z, c, rep);
  return rep;
}

}  // namespace og
