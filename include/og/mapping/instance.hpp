#pragma once
// The segment / instance record merging works on (docs/algorithm.md §1, last paragraph).
#include <cstdint>
#include <span>
#include <vector>

#include "og/core/vertex_set.hpp"

namespace og {

/// A set of scene vertices with what merging accumulates about it. A lifted segment is an
/// instance of one detection; merging two instances unions or sums every field.
struct Instance {
  VertexSet vertices;
  /// Per vertex (parallel to `vertices`): how many merged detections covered it (≥ 1).
  std::vector<std::uint32_t> counts;
  /// Sum of the detections' unit features (cos is scale-free); empty without features.
  std::vector<float> feature_sum;
  /// Vertex count of every merged detection, in merge order.
  std::vector<std::uint32_t> detection_sizes;
  std::uint32_t merge_count = 1;    ///< detections merged
  std::uint32_t centred_count = 0;  ///< of those, centred ones
  std::vector<std::uint32_t> frames;      ///< sorted unique (strided) frame indices
  std::vector<std::uint32_t> detections;  ///< ids of the merged detections, in merge order
  /// Set when the last DBSCAN denoise left the vertex set unchanged (so repeating it on the
  /// same set changes nothing); cleared by every change of the set.
  bool denoise_stable = false;

  std::size_t size() const noexcept { return vertices.size(); }
  bool empty() const noexcept { return vertices.empty(); }
};

/// The instance of one detection: every vertex counted once.
Instance makeSegment(VertexSet vertices, std::span<const float> unit_feature, std::uint32_t frame,
                     bool centred, std::uint32_t detection);

/// Merges `from` into `into`: vertex union with summed counts, summed features (in that order),
/// concatenated sizes and detections, summed merge and centred counts, union of frames.
void mergeInto(Instance& into, const Instance& from);

/// Keeps the vertices whose position k (in `vertices` order) has keep[k] ≠ 0, with their counts.
void keepVertices(Instance& instance, std::span<const std::uint8_t> keep);

/// Median of the detection sizes (mean of the middle two for an even count; 0 when none), as
/// numpy.median.
double medianDetectionSize(const Instance& instance);

}  // namespace og
