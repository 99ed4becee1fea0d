#pragma once
// The frame stride from the camera path: the official stride 5 is meant for 30 fps video, where
// five frames are a few centimetres apart; scans that are already sparse keep every frame.
#include <cstddef>
#include <span>

#include "og/core/pose.hpp"

namespace og {

class Dataset;

/// Median camera motion between frames `step` apart (pairs with a non-finite pose skipped).
struct FrameSpacing {
  double translation = 0.0;   ///< metres
  double rotation_deg = 0.0;  ///< degrees of the relative rotation
  std::size_t pairs = 0;      ///< frame pairs measured

  template <class V>
  void fields(V& v) {  // toJson(spacing): the report's and `info`'s record
    v("translation_m", translation);
    v("rotation_deg", rotation_deg);
    v("pairs", pairs);
  }
};

/// How `chooseFrameStride` picks: the largest stride ≤ max_stride whose median step stays within
/// both limits (the official stride on hand-held 30 fps video moves about 5–9 cm and 2–3°).
struct AutoStrideConfig {
  int max_stride = 5;              ///< the official value
  double max_translation = 0.15;   ///< metres between used frames (median)
  double max_rotation_deg = 10.0;  ///< degrees between used frames (median)

  void validate() const;
};

/// The stride chosen and the spacing it leaves between used frames.
struct StrideChoice {
  int stride = 1;
  FrameSpacing spacing;    ///< between used frames
  FrameSpacing per_frame;  ///< between consecutive frames of the dataset
};

/// Camera spacing of frames `step` apart along `poses` (one per frame, in order).
FrameSpacing frameSpacing(std::span<const Pose> poses, int step);
/// The same over the poses of `dataset` (read at stride 1); reads poses only.
FrameSpacing frameSpacing(const Dataset& dataset, int step);

/// The stride for the frames of `poses`: max_stride when fewer than two finite poses say
/// otherwise, 1 when even consecutive frames are further apart than the limits.
StrideChoice chooseFrameStride(std::span<const Pose> poses, const AutoStrideConfig& config = {});
/// The same over the poses of `dataset` (read at stride 1).
StrideChoice chooseFrameStride(const Dataset& dataset, const AutoStrideConfig& config = {});

}  // namespace og
