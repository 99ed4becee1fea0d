#include "og/io/frame_stride.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "og/core/config.hpp"
#include "og/io/dataset.hpp"

namespace og {
namespace {

double median(std::vector<double>& v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

std::vector<Pose> posesOf(const Dataset& dataset) {
  std::vector<Pose> poses;
  poses.reserve(dataset.frameCount());
  for (std::size_t i = 0; i < dataset.frameCount(); ++i) poses.push_back(dataset.pose(i));
  return poses;
}

FrameSpacing spacingOf(std::span<const Pose> poses, int step) {
  std::vector<double> moves, turns;
  const auto s = static_cast<std::size_t>(step);
  for (std::size_t i = 0; i + s < poses.size(); ++i) {
    const Pose& a = poses[i];
    const Pose& b = poses[i + s];
    if (!a.isFinite() || !b.isFinite()) continue;
    moves.push_back((b.translation() - a.translation()).norm());
    const double c = std::clamp(((a.rotation().transpose() * b.rotation()).trace() - 1.0) / 2.0, -1.0, 1.0);
    turns.push_back(std::acos(c) * 180.0 / M_PI);
  }
  FrameSpacing f;
  f.pairs = moves.size();
  f.translation = median(moves);
  f.rotation_deg = median(turns);
  return f;
}

}  // namespace

void AutoStrideConfig::validate() const {
  configCheck(max_stride >= 1, "max_stride must be >= 1");
  configCheck(max_translation > 0.0 && max_rotation_deg > 0.0,
              "max_translation and max_rotation_deg must be positive");
}

FrameSpacing frameSpacing(std::span<const Pose> poses, int step) {
  configCheck(step >= 1, "the frame step must be >= 1");
  return spacingOf(poses, step);
}

FrameSpacing frameSpacing(const Dataset& dataset, int step) { return frameSpacing(posesOf(dataset), step); }

StrideChoice chooseFrameStride(std::span<const Pose> poses, const AutoStrideConfig& config) {
  config.validate();
  StrideChoice choice;
  choice.per_frame = spacingOf(poses, 1);
  if (choice.per_frame.pairs == 0) {  // nothing to measure: the official value
    choice.stride = config.max_stride;
    return choice;
  }
  for (int s = config.max_stride; s >= 1; --s) {
    const FrameSpacing f = s == 1 ? choice.per_frame : spacingOf(poses, s);
    if (s == 1 || (f.pairs > 0 && f.translation <= config.max_translation &&
                   f.rotation_deg <= config.max_rotation_deg)) {
      choice.stride = s;
      choice.spacing = f;
      return choice;
    }
  }
  return choice;
}

StrideChoice chooseFrameStride(const Dataset& dataset, const AutoStrideConfig& config) {
  return chooseFrameStride(posesOf(dataset), config);
}

}  // namespace og
