#pragma once
// The mapping stage's output: 3D instances over the scene's vertices with their features.
#include <cstdint>
#include <string>
#include <vector>

#include "og/core/vertex_set.hpp"

namespace og {

/// One 3D instance.
struct MapInstance {
  VertexSet vertices;                         ///< scene vertex indices
  std::vector<std::uint32_t> detection_counts;  ///< per vertex: detections that covered it
  std::vector<float> feature;          ///< IFA visual feature (not normalised; cos is scale-free)
  /// IFA visual feature at IfaConfig::instance_temperature, which classes instance predictions
  /// (empty when that temperature is off or IFA did not run: use `feature`).
  std::vector<float> instance_feature;
  std::vector<float> caption_feature;  ///< mean caption feature (empty when the source has none)
  std::string caption;                 ///< caption of the best view (empty when none)
  std::vector<float> merge_feature;    ///< normalised CGSM feature sum
  std::vector<std::uint32_t> frames;   ///< strided frame indices of the merged detections
  std::vector<std::uint32_t> views;    ///< frames used by IFA, best first
  std::vector<std::uint32_t> detection_sizes;
  std::uint32_t merge_count = 0;
  std::uint32_t centred_count = 0;
  int label = -1;          ///< vocabulary index; −1 = not labelled
  std::string label_name;  ///< vocabulary entry
  float confidence = 0;    ///< max label probability

  std::size_t size() const noexcept { return vertices.size(); }
};

/// Instances over a scene of `vertex_count` vertices. Instances may overlap.
struct InstanceMap {
  std::size_t vertex_count = 0;
  std::vector<MapInstance> instances;
  std::vector<std::string> frame_ids;   ///< dataset id of each strided frame index
  std::vector<std::string> vocabulary;  ///< label names, when labelled
};

/// The order overlapping instances are painted in, for one-value-per-vertex views; the last
/// instance painted on a vertex wins it.
enum class PaintOrder {
  LargestFirst,  ///< largest first, so a smaller instance wins where they overlap (ties: the later index)
  MapOrder,      ///< instance order, a later one overwriting an earlier (the authors' evaluation)
};

/// One instance index per vertex (−1 = none).
std::vector<std::int32_t> paintInstances(const InstanceMap& map,
                                         PaintOrder order = PaintOrder::LargestFirst);

/// One vocabulary label per vertex (−1 = none), by the same painting order.
std::vector<std::int32_t> paintLabels(const InstanceMap& map,
                                      PaintOrder order = PaintOrder::LargestFirst);

}  // namespace og
