#pragma once
// Class-agnostic 2D mask sources: the built-in RGB-D segmenter and TorchScript mask models.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "og/core/frame.hpp"
#include "og/core/image.hpp"

namespace og {

/// Masks of one frame with a confidence each, in the frame's size (1 inside).
struct SegmentedMasks {
  std::vector<MaskImage> masks;
  std::vector<float> scores;
  std::size_t size() const noexcept { return masks.size(); }
};

/// Turns a frame into class-agnostic masks. Implementations: RgbdSegmenter (built in),
/// TorchScriptSegmenter (a user's exported model, docs/perception-models.md).
class Segmenter {
 public:
  virtual ~Segmenter() = default;
  virtual std::string name() const = 0;
  /// Masks of the frame; none for an empty frame. Safe to call from one thread at a time.
  virtual SegmentedMasks segment(const Frame& frame) = 0;
};

/// Loads a TorchScript mask model (contract in docs/perception-models.md): forward takes
/// uint8 (1,3,H,W) RGB and returns (masks (M,H,W) bool/float, scores (M,) float).
/// InputError when the file is missing or not such a model, or when built without libtorch.
std::unique_ptr<Segmenter> loadTorchScriptSegmenter(const std::filesystem::path& file,
                                                   int threads = 0);

}  // namespace og
