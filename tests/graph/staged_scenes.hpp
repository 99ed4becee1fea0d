#pragma once
// Small staged layouts for graph tests: objects as points on box surfaces.
#include <cmath>
#include <string>
#include <vector>

#include "og/core/point_cloud.hpp"
#include "og/graph/octree_graph.hpp"

namespace og::staged {

/// Points on the six faces of [lo, hi] at about `spacing` (corners included).
inline std::vector<Eigen::Vector3f> boxSurface(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi,
                                               float spacing = 0.02f) {
  return boxSurfacePoints(Box3f(lo, hi), spacing);
}

inline NodeInput object(const std::string& label, const Eigen::Vector3f& lo,
                        const Eigen::Vector3f& hi, std::size_t dim = 0, float seed = 0,
                        float spacing = 0.02f) {
  NodeInput in;
  in.label = label;
  in.confidence = 0.75f;
  in.caption = "a " + label;
  in.points = boxSurface(lo, hi, spacing);
  for (std::size_t k = 0; k < dim; ++k) {
    in.visual_feature.push_back(std::sin(seed + 0.37f * float(k)));
    in.caption_feature.push_back(std::cos(seed * 1.3f + 0.11f * float(k)));
  }
  return in;
}

}  // namespace og::staged
