#pragma once
// Checks and counts a folder of perception .npz files (`octree-graph perception-info`).
#include <cstddef>
#include <filesystem>
#include <string>

namespace og {

struct PerceptionFilesSummary {
  std::size_t files = 0, masks = 0, empty_frames = 0, low_scores = 0, captions = 0;
  std::size_t min_masks = 0, max_masks = 0;  ///< per frame
  int width = 0, height = 0;                 ///< of the masks (0 when no frame has one)
  std::size_t feature_dim = 0, caption_dim = 0;

  std::string text() const;
};

/// Reads every <frame id>.npz of `path` (a folder, or one file) with the pipeline's checks
/// (readPerceptionFrame; `width`/`height` 0 = any size). InputError naming the first bad file and
/// member, a folder without .npz files, or masks whose size differs between files.
PerceptionFilesSummary summarizePerceptionFiles(const std::filesystem::path& path, int width = 0, int height = 0);

}  // namespace og
