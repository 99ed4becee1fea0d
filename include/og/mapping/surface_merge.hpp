#pragma once
// Large planar surfaces kept whole after CGSM (docs/mapping.md#improved): fragments of one floor
// or wall that the overlap-based merge cannot join, because furniture between them hides the
// floor that would connect them or because they share too few vertices.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "og/mapping/instance.hpp"
#include "og/mapping/mapping_config.hpp"

namespace og {

/// A robust plane through an instance's vertices.
struct SurfacePlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit; z ≥ 0
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< of the inliers
  std::size_t inliers = 0;
  double inlier_share = 0;  ///< inliers / vertices
};

/// The plane through most of `vertices`: a least-squares plane refitted three times on the
/// points within 4, 2 and 1 × `tolerance` of the previous one. nullopt for fewer than three
/// points or a degenerate (collinear) set.
std::optional<SurfacePlane> fitSurfacePlane(std::span<const Eigen::Vector3f> points,
                                            const VertexSet& vertices, double tolerance);

/// Vertices of `a` within `distance` of some vertex of `b`.
std::size_t contactCount(std::span<const Eigen::Vector3f> points, const VertexSet& a,
                         const VertexSet& b, double distance);

/// What mergeSurfaces did.
struct SurfaceMergeReport {
  std::size_t surfaces = 0;       ///< instances that are planar surfaces
  std::size_t floor_pieces = 0;   ///< of those, horizontal at the floor height
  std::size_t floor_merges = 0;   ///< pairs joined by the floor rule
  std::size_t contact_merges = 0; ///< pairs joined by the contact rule
  std::size_t walled_off = 0;     ///< floor-piece pairs kept apart by a wall between them
  std::size_t merged = 0;         ///< instances absorbed into others
  std::size_t peeled = 0;         ///< vertices given back to walls (peel)
  std::size_t peeled_from = 0;    ///< instances that gave some
};

/// Joins surface instances (≥ min_vertices, ≥ min_inlier_share of them within
/// plane_tolerance of their plane) whose planes agree (angle ≤ max_angle_deg, each inlier
/// centroid within max_offset of the other plane) and whose features agree, when
/// - floor: both are horizontal and within max_offset of `floor_z` (cos ≥ floor_cosine); the
///   floor is one surface however the objects on it cut what the scan saw of it, or
/// - contact: ≥ min_contact vertices of one lie within contact_distance of the other
///   (cos ≥ contact_cosine).
/// Two floor pieces with scene points of a wall (config wall_from … wall_to above the floor) on
/// the line between their centroids are never joined: the floors of two rooms stay apart.
/// Joined pairs form connected components; each merges into its first member (mergeInto, in
/// index order); the survivors keep their order. Then, with `peel` and a floor height, walls and
/// floor pieces take back the vertices of their plane that other instances touching them hold
/// (peelSurfaces).
SurfaceMergeReport mergeSurfaces(std::vector<Instance>& instances,
                                 std::span<const Eigen::Vector3f> points,
                                 std::optional<double> floor_z, const SurfaceMergeConfig& config);
/// The peel step of mergeSurfaces: `plane` holds the plane of each instance that is a surface
/// under `config` (nullopt for the others, as mergeSurfaces fits them). Each other instance of
/// ≥ min_vertices, in index order, gives
/// each wall and floor piece, in index order, its vertices within plane_tolerance of that
/// surface's plane when ≥ min_contact of them lie within contact_distance of the surface. A
/// wall is within max_angle_deg of vertical with vertices ≤ wall_bottom and ≥ wall_to above
/// `floor_z`; a floor piece within max_angle_deg of horizontal, within max_offset of `floor_z`.
/// Counts into `report.peeled` and `report.peeled_from`.
void peelSurfaces(std::vector<Instance>& instances,
                  std::span<const std::optional<SurfacePlane>> plane,
                  std::span<const Eigen::Vector3f> points, double floor_z,
                  const SurfaceMergeConfig& config, SurfaceMergeReport& report);

}  // namespace og
