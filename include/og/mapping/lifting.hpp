#pragma once
// Lifting 2D masks to sets of scene vertices by projecting the scene into the frame (§1).
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "og/core/camera.hpp"
#include "og/core/image.hpp"
#include "og/core/pose.hpp"
#include "og/core/vertex_set.hpp"
#include "og/mapping/dbscan.hpp"
#include "og/mapping/mapping_config.hpp"
#include "og/perception/detections.hpp"

namespace og {

/// The scene vertices visible in one frame and the pixel each lands on.
struct FrameVisibility {
  int width = 0, height = 0;
  std::vector<VertexId> vertices;    ///< ascending
  std::vector<std::uint32_t> pixels;  ///< y·width + x, parallel to `vertices`
  std::size_t size() const noexcept { return vertices.size(); }
};

/// Projects the world points with the inverse of `camera_to_world` and K; pixel = K·p/z rounded
/// half to even (numpy.round). A point is visible when z > 0, its pixel is inside the depth
/// image, the depth there is non-zero and |z − depth| < depth_tolerance. Parallel, deterministic.
FrameVisibility projectVisible(std::span<const Eigen::Vector3f> points, const Pose& camera_to_world,
                               const Intrinsics& K, const DepthImage& depth,
                               double depth_tolerance);
/// The same for the subset of the points with the given ids.
FrameVisibility projectVisible(std::span<const Eigen::Vector3f> points, const VertexSet& subset,
                               const Pose& camera_to_world, const Intrinsics& K,
                               const DepthImage& depth, double depth_tolerance);

/// Bounding boxes of runs of 256 consecutive vertex ids. Scans list their vertices surface by
/// surface, so a run is compact and a frame can skip the runs that lie wholly outside its
/// view: the projection's cost follows what the frame sees, not the scene's size.
class VertexRuns {
 public:
  static constexpr std::size_t kRun = 256;
  VertexRuns() = default;
  explicit VertexRuns(std::span<const Eigen::Vector3f> points);
  std::size_t size() const noexcept { return lo_.size(); }
  std::size_t vertexCount() const noexcept { return count_; }
  const Eigen::Vector3f& lo(std::size_t run) const { return lo_[run]; }
  const Eigen::Vector3f& hi(std::size_t run) const { return hi_[run]; }

 private:
  std::size_t count_ = 0;
  std::vector<Eigen::Vector3f> lo_, hi_;
};

/// projectVisible of every point, skipping the runs whose box is behind the camera, beyond the
/// farthest depth (+ tolerance) or more than two pixels past an image edge: the same result.
FrameVisibility projectVisible(std::span<const Eigen::Vector3f> points, const VertexRuns& runs,
                               const Pose& camera_to_world, const Intrinsics& K,
                               const DepthImage& depth, double depth_tolerance);

/// Pixel counts and bounds of a mask (non-zero pixels are inside).
struct MaskStats {
  std::size_t pixels = 0;
  std::size_t in_border = 0;  ///< inside the border band
  std::size_t in_centre = 0;  ///< inside the centred band
  int x_min = 0, x_max = -1, y_min = 0, y_max = -1;  ///< bounding box (empty: max < min)
};
/// Counts of the mask's pixels, of those within `border_band` px of the image edge, and of
/// those within `centred_band` px; and the bounding box of its pixels.
MaskStats maskStats(const MaskImage& mask, int border_band, int centred_band);

/// For each mask, the visible vertices whose pixel and 4 neighbours (clamped to the image) are
/// all inside it (a 1-pixel erosion), ascending. Masks must have the visibility's size.
/// `stats` (one per mask, from maskStats) saves recomputing the masks' bounding boxes.
std::vector<std::vector<VertexId>> maskMembers(std::span<const MaskImage* const> masks,
                                               const FrameVisibility& visibility,
                                               std::span<const MaskStats> stats = {});

/// Counts kept by the lifting filters, summed over frames by the caller.
struct LiftStats {
  std::size_t masks = 0;      ///< masks seen
  std::size_t low_score = 0;  ///< dropped: score below min_score
  std::size_t border = 0;     ///< dropped: mostly in the border band
  std::size_t small = 0;      ///< dropped: fewer than min_vertices vertices
  std::size_t denoised = 0;   ///< segments reduced to their largest DBSCAN cluster
  std::size_t segments = 0;   ///< kept
};

/// The masks that pass the score and border filters, with their centred flags.
struct MaskSelection {
  std::vector<std::uint32_t> masks;    ///< indices into the frame's detections, ascending
  std::vector<std::uint8_t> centred;  ///< parallel to `masks`
  std::vector<MaskStats> stats;       ///< parallel to `masks`
};
/// Applies the score filter (score ≥ min_score; no scores = all pass) and, when enabled, the
/// border filter (drop when in_border / pixels ≥ border_fraction); flags centred masks
/// (pixels > 0 and none in the centred band).
MaskSelection selectMasks(const FrameDetections& detections, const LiftConfig& config,
                          LiftStats* stats = nullptr);

/// One lifted segment.
struct LiftedSegment {
  std::uint32_t mask = 0;  ///< index in the frame's detections
  VertexSet vertices;
  bool centred = false;
};

/// Lifts the selected masks: members by the erosion rule, kept when ≥ min_vertices, then (when
/// enabled) reduced to their largest DBSCAN cluster if it has ≥ denoise_min_cluster vertices.
/// `clusterer` (eps = denoise_eps) is needed only when denoising. In mask order.
std::vector<LiftedSegment> liftSelected(const FrameDetections& detections,
                                        const MaskSelection& selection,
                                        const FrameVisibility& visibility,
                                        const LiftConfig& config,
                                        const SceneClusterer* clusterer,
                                        LiftStats* stats = nullptr);

/// The positions (in `set` order) to keep so that only the largest DBSCAN cluster of `set`
/// remains, or an empty vector when the set stays as it is (all one cluster, all noise, or the
/// largest cluster smaller than min_cluster).
std::vector<std::uint8_t> largestClusterMask(const SceneClusterer& clusterer, const VertexSet& set,
                                             std::size_t min_points, std::size_t min_cluster,
                                             bool inclusive, SceneClusterer::Workspace& workspace);

}  // namespace og
