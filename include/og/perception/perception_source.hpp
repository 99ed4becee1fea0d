#pragma once
// Sources of 2D masks and vision-language features: precomputed files, the oracle, models.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "og/core/frame.hpp"
#include "og/perception/detections.hpp"

namespace og {

/// Features of one image region, re-extracted for instance feature aggregation.
struct RegionFeatures {
  std::vector<float> visual;
  std::string caption;
  std::vector<float> caption_feature;
};

/// Gives masks and features for frames. Implementations: PerceptionDirectory (.npz files),
/// OraclePerception (ground-truth instance images), TorchScript models.
class PerceptionSource {
 public:
  virtual ~PerceptionSource() = default;
  virtual std::string name() const = 0;
  /// Detections of the frame (matched by frame.id). A frame without detections gives M = 0.
  virtual FrameDetections detect(const Frame& frame) = 0;
  /// True when extract() can compute features for arbitrary masks.
  virtual bool canExtract() const { return false; }
  /// Features of an arbitrary mask in the frame; nullopt when the source cannot.
  virtual std::optional<RegionFeatures> extract(const Frame& /*frame*/, const MaskImage& /*mask*/) {
    return std::nullopt;
  }
  /// Features of several masks of one frame; entry k equals extract(frame, masks[k]). Sources
  /// with a model override it to encode the masks in one call.
  virtual std::vector<std::optional<RegionFeatures>> extractBatch(const Frame& frame,
                                                                  std::span<const MaskImage> masks) {
    std::vector<std::optional<RegionFeatures>> out;
    out.reserve(masks.size());
    for (const MaskImage& m : masks) out.push_back(extract(frame, m));
    return out;
  }
  /// True when detect() or extract() read the frame's colour image; when false the mapping
  /// stage reads frames without decoding colour.
  virtual bool needsColor() const { return true; }
  /// True when detect() and extract() may run on several threads at once (frames are then
  /// perceived ahead of the merge in parallel; otherwise one at a time, in frame order).
  virtual bool concurrentDetect() const { return false; }
};

}  // namespace og
