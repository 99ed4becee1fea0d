#pragma once
// Precomputed perception: a folder of <frame id>.npz files.
#include <filesystem>
#include <string>

#include "og/perception/perception_source.hpp"

namespace og {

/// PerceptionDirectory options.
struct PerceptionDirectoryOptions {
  /// Masks of another size than the frame are resized (nearest) instead of rejected.
  bool resize_masks = false;
};

/// Reads <folder>/<frame.id>.npz (frame.index when the id is empty). A frame without a file has
/// no detections; a corrupt file, or masks whose size is not the frame's, throw InputError.
class PerceptionDirectory : public PerceptionSource {
 public:
  /// Throws InputError when the folder does not exist or holds no .npz file.
  explicit PerceptionDirectory(std::filesystem::path folder,
                               PerceptionDirectoryOptions options = {});
  std::string name() const override { return "npz:" + folder_.string(); }
  FrameDetections detect(const Frame& frame) override;
  bool needsColor() const override { return false; }
  bool concurrentDetect() const override { return true; }
  /// The file read for a frame.
  std::filesystem::path fileFor(const Frame& frame) const;
  const std::filesystem::path& folder() const noexcept { return folder_; }

 private:
  std::filesystem::path folder_;
  PerceptionDirectoryOptions options_;
};

}  // namespace og
