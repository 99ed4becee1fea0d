#pragma once
// One posed RGB-D frame.
#include <string>

#include "og/core/camera.hpp"
#include "og/core/image.hpp"
#include "og/core/pose.hpp"

namespace og {

/// A posed RGB-D frame. Colour and depth have the same size, and K describes both.
struct Frame {
  std::size_t index = 0;  ///< position in the (strided) dataset
  std::string id;         ///< the frame's name in its dataset, e.g. "120"
  ColorImage color;
  DepthImage depth;  ///< metres, 0 = no measurement
  Intrinsics K;
  Pose pose;  ///< camera-to-world
};

/// Which images of a frame to decode (id, pose and intrinsics always come). Stages ask for
/// what they use: lifting and merging need depth only, so colour is never decoded for them.
struct FrameParts {
  bool depth = true;
  bool color = true;
  static constexpr FrameParts all() { return {}; }
  static constexpr FrameParts depthOnly() { return {true, false}; }
};

/// Drops the images `parts` does not ask for.
inline Frame keepParts(Frame frame, FrameParts parts) {
  if (!parts.depth) frame.depth = {};
  if (!parts.color) frame.color = {};
  return frame;
}

}  // namespace og
