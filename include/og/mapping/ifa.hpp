#pragma once
// IFA: view masks by re-projection and instance feature aggregation (docs/algorithm.md §3).
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "og/core/feature_matrix.hpp"
#include "og/core/image.hpp"
#include "og/mapping/mapping_config.hpp"

namespace og {

/// Convex hull of integer points, counter-clockwise without collinear points (one point, or
/// two for collinear input; empty for none).
std::vector<Eigen::Vector2i> convexHull(std::vector<Eigen::Vector2i> points);

/// The filled hull as a width × height mask: pixels whose centre is inside plus the pixels of
/// the hull's edges (Bresenham lines), as cv2.fillPoly draws a convex polygon.
MaskImage fillConvexPolygon(std::span<const Eigen::Vector2i> hull, int width, int height);

/// A frame in which an instance is visible.
struct InstanceView {
  std::uint32_t frame = 0;    ///< strided frame index
  std::uint32_t visible = 0;  ///< visible vertices of the instance
  std::vector<Eigen::Vector2i> hull;  ///< convex hull of their pixels
};

/// The views to use: ranked by visible count, best first (ties: later frame first, as numpy's
/// argsort(…)[::-1]), keeping max(1, ⌊fraction · n⌋); none when `views` is empty.
std::vector<InstanceView> selectViews(std::vector<InstanceView> views, double fraction);

/// The aggregated feature of every instance from its per-view features (rows of unit
/// vectors): the official representative/distinctive weighting or the paper variant.
/// Instances need at least one view; all views share one dimension.
std::vector<std::vector<float>> aggregateViewFeatures(std::span<const FeatureMatrix> views,
                                                      const IfaConfig& config);

/// The same aggregation at several softmax temperatures from one pass (centres, neighbours and
/// view scores are computed once): result[t][i] is instance i at temperatures[t]. The paper
/// variant has no temperature; it gives the same features for every entry.
std::vector<std::vector<std::vector<float>>> aggregateViewFeatures(
    std::span<const FeatureMatrix> views, const IfaConfig& config,
    std::span<const double> temperatures);

/// The mean of each matrix's rows (empty matrices give empty vectors).
std::vector<std::vector<float>> meanViewFeatures(std::span<const FeatureMatrix> views);

/// Centre of one instance's views: the mean of the largest cluster of a cosine DBSCAN
/// (eps, min_points), or the mean of all views when there is no cluster.
std::vector<double> viewCentre(const FeatureMatrix& views, double eps, std::size_t min_points);

}  // namespace og
