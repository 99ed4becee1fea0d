#pragma once
// A posed RGB-D sequence held in memory — what a dataset folder holds, without the files (the
// Python module builds scenes from NumPy arrays through it).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "og/core/frame.hpp"
#include "og/core/point_cloud.hpp"
#include "og/io/dataset.hpp"

namespace og {

struct ArrayScan {
  std::vector<DepthImage> depth;  ///< metres, 0 = no measurement; one per frame, all one size
  std::vector<ColorImage> color;  ///< none, or one per frame of the depth's size
  std::vector<Pose> poses;        ///< camera-to-world, one per frame (a non-finite pose: skipped)
  Intrinsics K;                   ///< of the depth images (width/height 0: theirs)
  std::optional<PointCloud> scene_cloud;  ///< the scene cloud; none: fused from depth
  std::vector<std::string> frame_ids;     ///< frame names; empty: "0", "1", … (before stride)
  std::string name = "arrays";            ///< the dataset's path(), which names the scene
};

/// The Dataset of in-memory frames: every options.stride-th frame; a fused cloud uses
/// options.fusion_voxel and max_fusion_depth. InputError for arrays that disagree (counts, image
/// sizes, ids), a non-positive K or options it cannot apply (width, height, depth_scale,
/// scene_cloud, format).
std::unique_ptr<Dataset> makeArrayDataset(ArrayScan scan, const DatasetOptions& options = {});

}  // namespace og
