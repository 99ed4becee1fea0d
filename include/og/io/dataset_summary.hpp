#pragma once
// What a dataset folder holds, as the readers see it (`octree-graph info`).
#include <Eigen/Geometry>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "og/io/dataset.hpp"
#include "og/io/frame_stride.hpp"

namespace og {

class Progress;

struct DatasetSummary {
  std::string path, format;
  std::size_t frames = 0;
  int stride = 1;
  Intrinsics intrinsics;
  double depth_scale = 0;
  std::size_t finite_poses = 0;
  double trajectory_length = 0;     ///< metres between consecutive finite camera centres
  Eigen::AlignedBox3d camera_box;   ///< of the finite camera centres
  StrideChoice spacing;             ///< camera spacing of the frames read, and `build`'s auto stride
  std::string cloud_source = "none";  ///< given, fused or none
  std::string cloud_file;             ///< the given cloud's file
  double fusion_voxel = 0;            ///< the fused cloud's voxel, metres
  std::size_t cloud_points = 0;
  std::optional<Box3f> cloud_bounds;
  bool has_ground_truth = false;
  std::size_t gt_instances = 0, gt_classes_present = 0, gt_class_table = 0;

  nlohmann::json toJson() const;
  std::string text() const;
};

/// Reads the poses, the scene cloud (fused from depth when the dataset has none and `fuse`; the
/// fusion reports to `progress`) and the ground truth's counts.
DatasetSummary summarizeDataset(const Dataset& dataset, int stride, double fusion_voxel, bool fuse,
                                Progress* progress = nullptr);
/// The same of the folder openDataset(folder, options) reads, with its stride and fusion voxel.
DatasetSummary summarizeDataset(const std::filesystem::path& folder, const DatasetOptions& options, bool fuse,
                                Progress* progress = nullptr);

}  // namespace og
