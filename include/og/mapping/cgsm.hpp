#pragma once
// CGSM: chronological group-wise segment merging (docs/algorithm.md §2, the official behaviour).
//
// Ratios follow the official code's arithmetic: single precision, ratio_epsilon added to every
// denominator, thresholds compared as floats. Pairwise intersections come from an inverted
// vertex → instance index (overlap.hpp). Instances without features (dimension 0) compare with
// cos = 1, i.e. geometry alone decides.
#include <cstdint>
#include <span>
#include <vector>

#include "og/mapping/dbscan.hpp"
#include "og/mapping/instance.hpp"
#include "og/mapping/mapping_config.hpp"
#include "og/mapping/overlap.hpp"

namespace og {

/// The group interval I: config.group_interval when set, else min(⌊F/100⌋·100/4, F), or
/// max(1, ⌊F/4⌋) when F < 100 (where the official code divides by zero).
std::size_t groupInterval(std::size_t frame_count, const CgsmConfig& config);
/// True at frame idx when idx mod I = 0 (idx ≠ 0) or idx is the last frame.
bool isGroupBoundary(std::size_t idx, std::size_t frame_count, std::size_t interval);

/// cos of two feature sums in single precision; 1 when both are empty, 0 when one is zero.
float featureCosine(std::span<const float> a, std::span<const float> b);

/// In which frames each scene vertex was visible: one bit per (vertex, strided frame). The
/// options visibility_frames "own" and heavy_overlap "co_observed" read it.
class FrameVisibilityBits {
 public:
  FrameVisibilityBits() = default;
  FrameVisibilityBits(std::size_t vertex_count, std::size_t frame_count);
  bool empty() const noexcept { return words_ == 0; }
  /// Marks `visible` as seen in `frame` (< frame_count).
  void add(std::span<const VertexId> visible, std::uint32_t frame);
  /// A set of frames as a mask for countIn / seenIn.
  std::vector<std::uint64_t> mask(std::span<const std::uint32_t> frames) const;
  /// Frames of `mask` in which v was visible.
  std::uint32_t countIn(VertexId v, std::span<const std::uint64_t> mask) const;
  bool seenIn(VertexId v, std::span<const std::uint64_t> mask) const;

 private:
  std::size_t words_ = 0, frames_ = 0;
  std::vector<std::uint64_t> bits_;  ///< vertex-major, words_ per vertex
};

/// Connected components of an undirected graph given as ascending adjacency lists, found by BFS
/// seeded in index order (the official find_connected_components): each starts with its
/// lowest index.
std::vector<std::vector<std::uint32_t>> connectedComponents(
    const std::vector<std::vector<std::uint32_t>>& adj);

/// One merge loop's outcome.
struct MergeLoopReport {
  std::vector<std::size_t> merged;  ///< per iteration: instances absorbed into others
  std::size_t instances_after = 0;
};

/// One heavy merge (steps A–F) at a group boundary.
struct HeavyMergeReport {
  std::size_t frame = 0;  ///< strided frame index
  std::size_t instances_before = 0;
  std::size_t after_cleanup = 0;        ///< A
  std::size_t exclusive_dropped = 0;    ///< A, exclusive_dissimilar: shared vertices given up
  std::size_t undersegment_deleted = 0;  ///< B
  std::size_t centred_set = 0, rest_set = 0;  ///< C: |F|, |A|
  MergeLoopReport loop_centred, loop_rest, loop_all;  ///< D, E, F
  std::size_t instances_after = 0;
};

/// A. DBSCAN-denoises every instance (keep the largest cluster when it has ≥ min_cluster
/// vertices). Instances whose set is known to be stable are skipped. Returns how many changed.
std::size_t denoiseInstances(std::vector<Instance>& instances, const SceneClusterer& clusterer,
                             std::size_t min_points, std::size_t min_cluster);
/// A. Drops vertices whose count / visible_count[v] < ratio (single precision).
void filterByVisibility(std::vector<Instance>& instances, std::span<const std::uint32_t> visible_count,
                        double ratio);
/// A, visibility_frames "own": the same with visible_count taken over each instance's own frames.
void filterByOwnVisibility(std::vector<Instance>& instances, const FrameVisibilityBits& visibility,
                           double ratio);
/// A. Keeps instances with |S| > min_vertices and (when median) |S| > median detection size.
void filterBySize(std::vector<Instance>& instances, int min_vertices, bool median);
/// A, exclusive_dissimilar. For every vertex held by several instances: a holder whose count
/// there is below the top holder's, with cos(holder, top) ≤ bridge_cosine, gives the vertex up
/// (ties keep it). A holder that gave vertices up then keeps its largest DBSCAN piece (when
/// `denoise` is given, with the clean-up's parameters), and its detection sizes shrink in
/// proportion. Returns the vertices given up to a top holder.
std::size_t keepSharedWithMostDetections(std::vector<Instance>& instances, const CgsmConfig& config,
                                         std::size_t vertex_count,
                                         const SceneClusterer* denoise = nullptr);
/// B. Indices (ascending) of the instances the under-segment rule deletes.
std::vector<std::uint32_t> undersegmentedInstances(std::span<const Instance> instances,
                                                   const CgsmConfig& config,
                                                   std::size_t vertex_count);
/// C. Splits into the centred set F and the rest A (both ascending indices).
struct SplitResult {
  std::vector<std::uint32_t> centred, rest;
};
SplitResult splitCentred(std::span<const Instance> instances, const CgsmConfig& config,
                         std::size_t vertex_count);
/// D/E/F. Runs one merge loop in place. `clusterer` is used when loop.denoise is set;
/// `visibility` when config.heavy_overlap is "co_observed".
MergeLoopReport runMergeLoop(std::vector<Instance>& instances, const MergeLoopConfig& loop,
                             const CgsmConfig& config, const SceneClusterer* clusterer,
                             std::size_t vertex_count,
                             const FrameVisibilityBits* visibility = nullptr);

/// Counts of one frame's light merge.
struct LightMergeStats {
  std::size_t merged = 0;   ///< segments merged into an instance
  std::size_t created = 0;  ///< segments that became instances
  /// Segments spanning dissimilar instances (bridge_guard): merged without the other
  /// instances' vertices, or dropped when they match none.
  std::size_t bridging = 0;
};

/// The merging state over a scan: instances, the vertex → instance index, visibility counts.
class Cgsm {
 public:
  /// `denoise` has eps = config.denoise_eps, `component` eps = config.component_eps (they may be
  /// the same object); both must outlive the Cgsm. `frame_count` (strided frames) is needed by
  /// the frame-based options (visibility_frames "own", heavy_overlap "co_observed").
  Cgsm(std::size_t vertex_count, const CgsmConfig& config, const SceneClusterer& denoise,
       const SceneClusterer& component, std::size_t frame_count = 0);

  /// Adds one to visible_count of each visible vertex (and records the frame when needed).
  void observe(std::span<const VertexId> visible, std::uint32_t frame = 0);
  /// Light merge of one frame's segments (in mask order) given the frame's visible vertices.
  LightMergeStats lightMerge(std::vector<Instance> segments, std::span<const VertexId> visible);
  /// Steps A–F on the whole list.
  HeavyMergeReport heavyMerge(std::size_t frame);
  /// End-of-scan post-processing; returns the instance count before it.
  std::size_t finish();

  const std::vector<Instance>& instances() const noexcept { return instances_; }
  std::vector<Instance> takeInstances();
  std::span<const std::uint32_t> visibleCount() const noexcept { return visible_count_; }
  std::size_t vertexCount() const noexcept { return vertex_count_; }

 private:
  // Instances `seg` covers besides `anchor` (its light-merge target) whose features differ
  // from the anchor's (CgsmConfig::bridge_guard); with no anchor (−1), a pair of such instances.
  // inter[b] = |seg ∩ b| for the touched instances b. Fills norms[b] (−1 = not yet) as needed.
  std::vector<std::uint32_t> bridgedInstances(const Instance& seg, std::int64_t anchor,
                                              std::span<const std::uint32_t> touched,
                                              std::span<const std::uint32_t> inter,
                                              std::span<const std::uint32_t> visible_in,
                                              std::vector<double>& norms) const;

  std::size_t vertex_count_;
  CgsmConfig config_;
  const SceneClusterer* denoise_;
  const SceneClusterer* component_;
  std::vector<Instance> instances_;
  VertexSetIndex index_;
  std::vector<std::uint32_t> visible_count_;
  FrameVisibilityBits frame_bits_;  ///< only for the frame-based options
};

}  // namespace og
