#pragma once
// The frame stride from the camera path: the official stride 5 is meant for 30 fps video, where
// five frames are a few centimetres apart; scans that are already sparse keep every frame.
#include <cstddef>

namespace og {

class Dataset;

/// Median camera motion between frames `step` apart (pairs with a non-finite pose skipped).
struct FrameSpacing {
  double translation = 0.0;   ///< metres
  double rotation_deg = 0.0;  ///< degrees of the relative rotation
  std::size_t pairs = 0;      ///< frame pairs measured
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

/// Camera spacing of `dataset` (read at stride 1) for frames `step` apart; reads poses only.
FrameSpacing frameSpacing(const Dataset& dataset, int step);

/// The stride for `dataset` (read at stride 1): max_stride when fewer than two finite poses say
/// otherwise, 1 when even consecutive frames are further apart than the limits.
StrideChoice chooseFrameStride(const Dataset& dataset, const AutoStrideConfig& config = {});

}  // namespace og
