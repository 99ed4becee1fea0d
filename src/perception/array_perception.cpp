#include "og/perception/array_perception.hpp"

#include <fmt/format.h>

#include "og/core/error.hpp"

namespace og {

ArrayPerception::ArrayPerception(std::map<std::string, FrameDetections> frames, std::string name)
    : frames_(std::move(frames)), name_(std::move(name)) {
  std::optional<std::size_t> dim;
  for (const auto& [id, d] : frames_) {
    const std::string where = fmt::format("{}: frame {}", name_, id);
    if (d.scores.size() != d.masks.size())
      throw InputError(where, fmt::format("{} scores for {} masks", d.scores.size(), d.masks.size()));
    if (d.features.rows() != d.masks.size())
      throw InputError(where, fmt::format("{} feature rows for {} masks", d.features.rows(), d.masks.size()));
    for (const MaskImage& m : d.masks)
      if (m.width() != d.masks[0].width() || m.height() != d.masks[0].height())
        throw InputError(where, "masks of different sizes");
    if (!d.masks.empty()) {
      if (dim && *dim != d.features.dim())
        throw InputError(where, fmt::format("features of dimension {}, other frames have {}", d.features.dim(), *dim));
      dim = d.features.dim();
    }
  }
}

FrameDetections ArrayPerception::detect(const Frame& frame) {
  const auto it = frames_.find(frame.id);
  if (it == frames_.end()) return {};
  const FrameDetections& d = it->second;
  if (!d.masks.empty() && (d.masks[0].width() != frame.depth.width() || d.masks[0].height() != frame.depth.height()) &&
      frame.depth.width() > 0)
    throw InputError(fmt::format("{}: frame {}", name_, frame.id),
                     fmt::format("masks are {}×{}, the frame is {}×{}", d.masks[0].width(), d.masks[0].height(),
                                 frame.depth.width(), frame.depth.height()));
  return d;
}

}  // namespace og
