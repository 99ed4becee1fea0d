#pragma once
// Masks and features handed over in memory, per frame id (the Python module's arrays).
#include <map>
#include <string>

#include "og/perception/perception_source.hpp"

namespace og {

/// Detections by frame id; a frame without an entry has none. Checks each entry: masks of one
/// size, one score and one feature row per mask, one feature dimension for all.
class ArrayPerception final : public PerceptionSource {
 public:
  explicit ArrayPerception(std::map<std::string, FrameDetections> frames, std::string name = "arrays");
  std::string name() const override { return name_; }
  FrameDetections detect(const Frame& frame) override;
  bool needsColor() const override { return false; }
  bool concurrentDetect() const override { return true; }

 private:
  std::map<std::string, FrameDetections> frames_;
  std::string name_;
};

}  // namespace og
