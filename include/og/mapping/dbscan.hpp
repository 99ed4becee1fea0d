#pragma once
// DBSCAN with the labelling of Open3D's PointCloud::ClusterDBSCAN, on nanoflann k-d trees.
//
// Rules (those of Open3D): a point's neighbourhood holds every point within eps, itself
// included; a point is core when its neighbourhood has ≥ min_points points. Points are visited
// in index order; each unlabelled core point starts the next cluster (0, 1, …), which takes
// every point density-reachable from it that no earlier cluster took. So a border point belongs
// to the first cluster (lowest label) that reaches it, and noise is −1. Distances are computed in
// double like Open3D's. Open3D's radius search is strict (d < eps, nanoflann's rule);
// `inclusive` gives d ≤ eps (scikit-learn's rule, used by the official post-processing).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "og/core/vertex_set.hpp"

namespace og {

/// DBSCAN parameters.
struct DbscanParams {
  double eps = 0.1;
  std::size_t min_points = 10;  ///< counts the point itself
  bool inclusive = false;       ///< d ≤ eps instead of d < eps
};

/// Label of points in no cluster.
inline constexpr int kDbscanNoise = -1;

/// Cluster label per point (see the rules above). A grid of eps/2 cells: no neighbour lists,
/// cores counted with an early exit, so the cost does not grow with the square of the density.
std::vector<int> dbscan(std::span<const Eigen::Vector3f> points, const DbscanParams& params);

/// The same labels from explicit neighbour lists of a k-d tree (the reference; cost |points| ×
/// neighbours).
std::vector<int> dbscanNeighbourLists(std::span<const Eigen::Vector3f> points,
                                      const DbscanParams& params);

/// The same labelling from neighbour lists (list i holds i itself and every neighbour of i).
std::vector<int> dbscanFromNeighbours(std::span<const std::vector<std::uint32_t>> neighbours,
                                      std::size_t min_points);

/// The label of the largest cluster, ties going to the label that occurs first in `labels`
/// (Python's Counter.most_common order); −1 when every point is noise.
int largestCluster(std::span<const int> labels);

/// Clusters many subsets of one scene at a fixed eps. When the scene's eps-neighbour graph fits
/// in `max_bytes` and the cloud is sparse (mean neighbourhood ≤ `max_mean_neighbours` points)
/// it is computed once (k-d tree, in parallel); otherwise each subset is clustered by the grid
/// DBSCAN. Either way cluster() returns exactly what dbscan() gives on the subset's points in
/// ascending vertex order.
class SceneClusterer {
 public:
  /// Scratch memory for one thread.
  class Workspace {
   public:
    Workspace() = default;

   private:
    friend class SceneClusterer;
    std::vector<std::int32_t> position;  // scene vertex → index in the subset, or −1
    std::vector<std::uint32_t> stack;
    std::vector<std::uint32_t> counts;
  };

  SceneClusterer() = default;
  SceneClusterer(std::span<const Eigen::Vector3f> points, double eps, std::size_t max_bytes,
                 double max_mean_neighbours = std::numeric_limits<double>::infinity());

  double eps() const noexcept { return eps_; }
  std::size_t size() const noexcept { return points_.size(); }
  /// True when the neighbour graph was precomputed.
  bool precomputed() const noexcept { return !offsets_.empty(); }
  /// Bytes held by the neighbour graph.
  std::size_t graphBytes() const noexcept;

  /// Labels of the subset's vertices in ascending order (ids must be < size()). Thread-safe
  /// with one workspace per thread.
  std::vector<int> cluster(const VertexSet& subset, std::size_t min_points, bool inclusive,
                           Workspace& workspace) const;

 private:
  std::vector<int> clusterWithTree(const VertexSet& subset, std::size_t min_points,
                                   bool inclusive) const;

  double eps_ = 0;
  std::vector<Eigen::Vector3f> points_;
  std::vector<std::uint64_t> offsets_;      // CSR rows (inclusive neighbourhoods)
  std::vector<std::uint32_t> neighbours_;   // sorted by index within a row
  std::vector<std::uint8_t> on_boundary_;   // per edge: d² == eps² exactly (empty when none)
};

/// DBSCAN over feature rows with cosine distance 1 − cos(a, b) ≤ eps (scikit-learn's
/// metric="cosine", inclusive), brute force; labels as dbscan().
std::vector<int> dbscanCosine(std::span<const std::vector<float>> features, double eps,
                              std::size_t min_points);

}  // namespace og
