#include "og/io/dataset_summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>
#include <vector>

#include "og/core/config.hpp"

namespace og {
namespace {

nlohmann::json vectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string v3(const Eigen::Vector3d& v) { return fmt::format("({:.3f}, {:.3f}, {:.3f})", v.x(), v.y(), v.z()); }

}  // namespace

DatasetSummary summarizeDataset(const Dataset& ds, int stride, double fusion_voxel, bool fuse, Progress* progress) {
  DatasetSummary s;
  s.path = ds.path().string();
  s.format = ds.format();
  s.frames = ds.frameCount();
  s.stride = stride;
  s.intrinsics = ds.intrinsics();
  s.depth_scale = ds.depthScale();
  std::optional<Eigen::Vector3d> previous;  // the trajectory over the frames with a finite pose
  std::vector<Pose> poses;
  poses.reserve(s.frames);
  for (std::size_t i = 0; i < s.frames; ++i) {
    const Pose& p = poses.emplace_back(ds.pose(i));
    if (!p.isFinite()) continue;
    ++s.finite_poses;
    const Eigen::Vector3d c = p.translation();
    if (previous) s.trajectory_length += (c - *previous).norm();
    previous = c;
    s.camera_box.extend(c);
  }
  s.spacing = chooseFrameStride(poses);
  const bool given = ds.hasSceneCloud();
  if (given || fuse) {
    const PointCloud& cloud = ds.sceneCloud(progress);
    s.cloud_source = given ? "given" : "fused";
    if (given) s.cloud_file = ds.sceneCloudFile().string();
    else s.fusion_voxel = fusion_voxel;
    s.cloud_points = cloud.size();
    if (!cloud.empty()) s.cloud_bounds = cloud.bounds();
  }
  if (const auto gt = ds.groundTruth()) {
    s.has_ground_truth = true;
    std::set<std::uint32_t> ids(gt->instance.begin(), gt->instance.end()), classes(gt->semantic.begin(), gt->semantic.end());
    ids.erase(0);
    classes.erase(0);
    s.gt_instances = ids.size();
    s.gt_classes_present = classes.size();
    s.gt_class_table = gt->classes.size();
  }
  return s;
}

nlohmann::json DatasetSummary::toJson() const {
  const Intrinsics& k = intrinsics;
  nlohmann::json j{{"dataset", path}, {"format", format}, {"frames", frames}, {"stride", stride},
                   {"width", k.width}, {"height", k.height},
                   {"intrinsics", {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}}},
                   {"depth_scale", depth_scale}};
  j["trajectory"] = {{"finite_poses", finite_poses}, {"non_finite_poses", frames - finite_poses},
                     {"length", trajectory_length},
                     {"spacing", og::toJson(spacing.per_frame)}};
  j["auto_stride"] = spacing.stride;
  if (finite_poses) {
    j["trajectory"]["min"] = vectorJson(camera_box.min());
    j["trajectory"]["max"] = vectorJson(camera_box.max());
  }
  nlohmann::json sc{{"source", cloud_source}};
  if (cloud_source == "given") sc["file"] = cloud_file;
  if (cloud_source == "fused") sc["voxel"] = fusion_voxel;
  if (cloud_source != "none") sc["points"] = cloud_points;
  if (cloud_bounds) {
    sc["min"] = vectorJson(cloud_bounds->min().cast<double>());
    sc["max"] = vectorJson(cloud_bounds->max().cast<double>());
  }
  j["scene_cloud"] = sc;
  j["ground_truth"] = has_ground_truth ? nlohmann::json{{"instances", gt_instances},
                                                        {"classes_present", gt_classes_present},
                                                        {"class_table", gt_class_table}}
                                       : nlohmann::json();
  return j;
}

std::string DatasetSummary::text() const {
  const Intrinsics& k = intrinsics;
  std::string out = fmt::format("dataset      {}\n", path) + fmt::format("format       {}\n", format) +
                    fmt::format("frames       {}{}\n", frames, stride > 1 ? fmt::format(" (stride {})", stride) : "") +
                    fmt::format("image size   {} × {}\n", k.width, k.height) +
                    fmt::format("K            fx {:.4g}  fy {:.4g}  cx {:.4g}  cy {:.4g}\n", k.fx, k.fy, k.cx, k.cy) +
                    fmt::format("depth scale  {:g} units per metre\n", depth_scale);
  out += finite_poses ? fmt::format("trajectory   {:.3f} m over {} poses, camera centres {} to {}\n", trajectory_length,
                                    finite_poses, v3(camera_box.min()), v3(camera_box.max()))
                      : std::string("trajectory   no finite pose\n");
  if (spacing.per_frame.pairs)
    out += fmt::format("             consecutive frames {:.1f} cm and {:.1f}° apart (median): `build --stride auto` "
                       "{}\n", spacing.per_frame.translation * 100, spacing.per_frame.rotation_deg,
                       stride > 1 ? fmt::format("would pick stride {} on these frames", spacing.stride)
                                  : fmt::format("picks stride {}", spacing.stride));
  if (finite_poses < frames) out += fmt::format("             {} frames with a non-finite pose\n", frames - finite_poses);
  if (cloud_source != "none") {
    const std::string source = cloud_source == "given" ? fmt::format("given: {}", cloud_file)
                                                       : fmt::format("fused from depth at {:g} cm", fusion_voxel * 100);
    out += fmt::format("scene cloud  {} points ({})\n", cloud_points, source);
    if (cloud_bounds)
      out += fmt::format("             bounds {} to {}\n", v3(cloud_bounds->min().cast<double>()),
                         v3(cloud_bounds->max().cast<double>()));
  } else {
    out += "scene cloud  none given (not fused: --no-fuse)\n";
  }
  out += has_ground_truth ? fmt::format("ground truth {} instances, {} classes present ({} in the table)\n", gt_instances,
                                        gt_classes_present, gt_class_table)
                          : std::string("ground truth none\n");
  return out;
}

DatasetSummary summarizeDataset(const std::filesystem::path& folder, const DatasetOptions& options, bool fuse,
                                Progress* progress) {
  return summarizeDataset(*openDataset(folder, options), options.stride, options.fusion_voxel, fuse, progress);
}

}  // namespace og
