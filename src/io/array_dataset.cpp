#include "og/io/array_dataset.hpp"

#include <fmt/format.h>

#include <cmath>
#include <mutex>

#include "og/core/error.hpp"

namespace og {
namespace {

class ArrayDataset final : public Dataset {
 public:
  ArrayDataset(ArrayScan scan, const DatasetOptions& options) : scan_(std::move(scan)), options_(options), path_(scan_.name) {
    const std::string& where = scan_.name;
    const std::size_t n = scan_.depth.size();
    if (n == 0) throw InputError(where, "the dataset has no frames");
    if (scan_.poses.size() != n)
      throw InputError(where, fmt::format("{} poses for {} depth images", scan_.poses.size(), n));
    if (!scan_.color.empty() && scan_.color.size() != n)
      throw InputError(where, fmt::format("{} colour images for {} depth images", scan_.color.size(), n));
    if (!scan_.frame_ids.empty() && scan_.frame_ids.size() != n)
      throw InputError(where, fmt::format("{} frame ids for {} frames", scan_.frame_ids.size(), n));
    if (options.stride < 1) throw InputError(where, "stride must be at least 1");
    if (options.width || options.height || options.depth_scale || !options.scene_cloud.empty() ||
        !options.format.empty())
      throw InputError(where, "in-memory frames take only stride and the fusion settings of the dataset options");
    const int w = scan_.depth[0].width(), h = scan_.depth[0].height();
    if (w == 0 || h == 0) throw InputError(where, "the depth images are empty");
    for (std::size_t i = 0; i < n; ++i) {
      if (scan_.depth[i].width() != w || scan_.depth[i].height() != h)
        throw InputError(where, fmt::format("depth image {} is {}×{}, the first is {}×{}", i,
                                            scan_.depth[i].width(), scan_.depth[i].height(), w, h));
      if (!scan_.color.empty() && (scan_.color[i].width() != w || scan_.color[i].height() != h))
        throw InputError(where, fmt::format("colour image {} is {}×{}, the depth images are {}×{}", i,
                                            scan_.color[i].width(), scan_.color[i].height(), w, h));
    }
    Intrinsics& K = scan_.K;
    if (!(std::isfinite(K.fx) && std::isfinite(K.fy) && K.fx > 0 && K.fy > 0 && std::isfinite(K.cx) &&
          std::isfinite(K.cy)))
      throw InputError(where, "intrinsics must have positive finite focal lengths");
    if (K.width == 0 && K.height == 0) {
      K.width = w;
      K.height = h;
    } else if (K.width != w || K.height != h) {
      K = K.scaledTo(w, h);
    }
    if (scan_.frame_ids.empty())
      for (std::size_t i = 0; i < n; ++i) scan_.frame_ids.push_back(std::to_string(i));
    for (std::size_t i = 0; i < n; i += static_cast<std::size_t>(options.stride)) kept_.push_back(i);
    if (scan_.scene_cloud && scan_.scene_cloud->size() == 0) throw InputError(where, "the scene cloud is empty");
  }

  std::string format() const override { return "arrays"; }
  const std::filesystem::path& path() const override { return path_; }
  std::size_t frameCount() const override { return kept_.size(); }
  Frame frame(std::size_t i) const override { return frame(i, FrameParts::all()); }
  Frame frame(std::size_t i, FrameParts parts) const override {
    const std::size_t k = at(i);
    Frame f;
    f.index = i;
    f.id = scan_.frame_ids[k];
    f.pose = scan_.poses[k];
    f.K = scan_.K;
    if (parts.depth) f.depth = scan_.depth[k];
    if (parts.color) f.color = scan_.color.empty() ? ColorImage(scan_.K.width, scan_.K.height, Rgb8{128, 128, 128})
                                                   : scan_.color[k];
    return f;
  }
  Pose pose(std::size_t i) const override { return scan_.poses[at(i)]; }
  Intrinsics intrinsics() const override { return scan_.K; }
  double depthScale() const override { return 1.0; }  // metres already
  bool hasSceneCloud() const override { return scan_.scene_cloud.has_value(); }
  const PointCloud& sceneCloud(Progress* progress) const override {
    if (scan_.scene_cloud) return *scan_.scene_cloud;
    std::lock_guard lock(mutex_);
    if (!fused_) fused_ = fuseDepthFrames(*this, options_.fusion_voxel, options_.max_fusion_depth, progress);
    return *fused_;
  }
  std::optional<GroundTruth> groundTruth() const override { return std::nullopt; }

 private:
  std::size_t at(std::size_t i) const {
    if (i >= kept_.size())
      throw std::out_of_range(fmt::format("frame {} of a dataset of {} frames", i, kept_.size()));
    return kept_[i];
  }
  ArrayScan scan_;
  DatasetOptions options_;
  std::filesystem::path path_;
  std::vector<std::size_t> kept_;
  mutable std::mutex mutex_;
  mutable std::optional<PointCloud> fused_;
};

}  // namespace

std::unique_ptr<Dataset> makeArrayDataset(ArrayScan scan, const DatasetOptions& options) {
  return std::make_unique<ArrayDataset>(std::move(scan), options);
}

}  // namespace og
