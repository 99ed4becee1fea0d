#include "og/perception/perception_summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "og/core/error.hpp"
#include "og/perception/perception_format.hpp"

namespace fs = std::filesystem;

namespace og {

PerceptionFilesSummary summarizePerceptionFiles(const fs::path& path, int width, int height) {
  std::vector<fs::path> files;
  if (fs::is_directory(path)) {
    for (const auto& e : fs::directory_iterator(path))
      if (e.is_regular_file() && e.path().extension() == ".npz") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(path, "no .npz files");
  } else if (fs::is_regular_file(path)) {
    files.push_back(path);
  } else {
    throw InputError(path, "no such file or folder");
  }
  PerceptionFilesSummary s;
  s.files = files.size();
  s.min_masks = SIZE_MAX;
  for (const auto& f : files) {
    const FrameDetections d = readPerceptionFrame(f, width, height);
    s.masks += d.size();
    s.empty_frames += d.size() == 0;
    s.min_masks = std::min(s.min_masks, d.size());
    s.max_masks = std::max(s.max_masks, d.size());
    s.low_scores += static_cast<std::size_t>(std::count_if(d.scores.begin(), d.scores.end(), [](float v) { return v < 0.5f; }));
    s.captions += d.captions.size();
    if (d.size() == 0) continue;
    if (s.width == 0) {
      s.width = d.masks[0].width();
      s.height = d.masks[0].height();
    } else if (d.masks[0].width() != s.width || d.masks[0].height() != s.height) {
      throw InputError(f, fmt::format("masks are {}×{}, earlier files have {}×{}", d.masks[0].width(),
                                      d.masks[0].height(), s.width, s.height));
    }
    if (d.features.rows()) s.feature_dim = d.features.dim();
    if (d.caption_features.rows()) s.caption_dim = d.caption_features.dim();
  }
  return s;
}

std::string PerceptionFilesSummary::text() const {
  return fmt::format(
      "{} file(s) valid: {} masks ({:.1f} per frame, {}..{}), {} frame(s) without masks, "
      "{} scores < 0.5\nmasks {}×{}, features {}-d, {} captions, caption features {}-d\n",
      files, masks, static_cast<double>(masks) / double(files), min_masks, max_masks, empty_frames, low_scores, width,
      height, feature_dim, captions, caption_dim);
}

}  // namespace og
