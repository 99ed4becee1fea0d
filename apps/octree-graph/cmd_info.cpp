// octree-graph info DATASET: what a dataset folder holds, as the readers see it.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "command.hpp"
#include "og/core/progress.hpp"
#include "og/io/dataset.hpp"

namespace og::cli {
namespace {

struct InfoArgs {
  std::string dataset;
  int stride = 1;
  bool json = false;
  bool no_fuse = false;
  std::string format;
  double voxel = 0.02;
};

nlohmann::json vectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

int runInfo(const InfoArgs& args, const GlobalOptions& global) {
  DatasetOptions options;
  options.stride = args.stride;
  options.format = args.format;
  options.fusion_voxel = args.voxel;
  const auto ds = openDataset(args.dataset, options);

  // Trajectory over the frames with a finite pose.
  const std::size_t n = ds->frameCount();
  std::size_t finite = 0;
  double length = 0;
  Eigen::AlignedBox3d box;
  std::optional<Eigen::Vector3d> previous;
  for (std::size_t i = 0; i < n; ++i) {
    const Pose p = ds->pose(i);
    if (!p.isFinite()) continue;
    ++finite;
    const Eigen::Vector3d c = p.translation();
    if (previous) length += (c - *previous).norm();
    previous = c;
    box.extend(c);
  }

  const bool given = ds->hasSceneCloud();
  const PointCloud* cloud = nullptr;
  if (given || !args.no_fuse) {
    Progress progress(Progress::Options{.quiet = global.quiet || args.json});
    cloud = &ds->sceneCloud(&progress);
  }
  const auto gt = ds->groundTruth();
  std::size_t instances = 0, classes_present = 0;
  if (gt) {
    instances = std::set<std::uint32_t>(gt->instance.begin(), gt->instance.end()).size();
    instances -= std::count(gt->instance.begin(), gt->instance.end(), 0u) > 0 ? 1 : 0;
    std::set<std::uint32_t> s(gt->semantic.begin(), gt->semantic.end());
    s.erase(0);
    classes_present = s.size();
  }
  const Intrinsics k = ds->intrinsics();

  if (args.json) {
    nlohmann::json j;
    j["dataset"] = ds->path().string();
    j["format"] = ds->format();
    j["frames"] = n;
    j["stride"] = args.stride;
    j["width"] = k.width;
    j["height"] = k.height;
    j["intrinsics"] = {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}};
    j["depth_scale"] = ds->depthScale();
    j["trajectory"] = {
        {"finite_poses", finite}, {"non_finite_poses", n - finite}, {"length", length}};
    if (finite) {
      j["trajectory"]["min"] = vectorJson(box.min());
      j["trajectory"]["max"] = vectorJson(box.max());
    }
    nlohmann::json sc;
    sc["source"] = given ? "given" : (cloud ? "fused" : "none");
    if (given) sc["file"] = ds->sceneCloudFile().string();
    if (!given && cloud) sc["voxel"] = args.voxel;
    if (cloud) {
      sc["points"] = cloud->size();
      if (!cloud->empty()) {
        const Box3f b = cloud->bounds();
        sc["min"] = vectorJson(b.min().cast<double>());
        sc["max"] = vectorJson(b.max().cast<double>());
      }
    }
    j["scene_cloud"] = sc;
    if (gt) {
      j["ground_truth"] = {{"instances", instances},
                           {"classes_present", classes_present},
                           {"class_table", gt->classes.size()}};
    } else {
      j["ground_truth"] = nullptr;
    }
    std::cout << j.dump(2) << "\n";
    return 0;
  }

  auto v3 = [](const Eigen::Vector3d& v) {
    return fmt::format("({:.3f}, {:.3f}, {:.3f})", v.x(), v.y(), v.z());
  };
  std::cout << fmt::format("dataset      {}\n", ds->path().string())
            << fmt::format("format       {}\n", ds->format())
            << fmt::format("frames       {}{}\n", n,
                           args.stride > 1 ? fmt::format(" (stride {})", args.stride) : "")
            << fmt::format("image size   {} × {}\n", k.width, k.height)
            << fmt::format("K            fx {:.4g}  fy {:.4g}  cx {:.4g}  cy {:.4g}\n", k.fx, k.fy,
                           k.cx, k.cy)
            << fmt::format("depth scale  {:g} units per metre\n", ds->depthScale());
  if (finite) {
    std::cout << fmt::format("trajectory   {:.3f} m over {} poses, camera centres {} to {}\n",
                             length, finite, v3(box.min()), v3(box.max()));
  } else {
    std::cout << "trajectory   no finite pose\n";
  }
  if (finite < n)
    std::cout << fmt::format("             {} frames with a non-finite pose\n", n - finite);
  if (cloud) {
    const std::string source = given ? fmt::format("given: {}", ds->sceneCloudFile().string())
                                     : fmt::format("fused from depth at {:g} cm", args.voxel * 100);
    std::cout << fmt::format("scene cloud  {} points ({})\n", cloud->size(), source);
    if (!cloud->empty()) {
      const Box3f b = cloud->bounds();
      std::cout << fmt::format("             bounds {} to {}\n", v3(b.min().cast<double>()),
                               v3(b.max().cast<double>()));
    }
  } else {
    std::cout << "scene cloud  none given (not fused: --no-fuse)\n";
  }
  if (gt) {
    std::cout << fmt::format("ground truth {} instances, {} classes present ({} in the table)\n",
                             instances, classes_present, gt->classes.size());
  } else {
    std::cout << "ground truth none\n";
  }
  return 0;
}

std::function<int()> setupInfo(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<InfoArgs>();
  app.description(
      "Show what a dataset folder holds: detected format, frames, image size, intrinsics, depth "
      "scale, trajectory length and bounds, scene cloud (given, or fused from depth) and ground "
      "truth. Formats: " +
      [] {
        std::string s;
        for (const auto& f : datasetFormats()) s += (s.empty() ? "" : ", ") + f;
        return s;
      }() +
      " (see docs/datasets.md).");
  app.add_option("DATASET", args->dataset, "Dataset folder (or a manifest .json file)")->required();
  app.add_option("--stride", args->stride, "Use every N-th frame")->check(CLI::PositiveNumber);
  app.add_flag("--json", args->json, "Print one JSON object instead of text");
  app.add_flag("--no-fuse", args->no_fuse,
               "Do not fuse a scene cloud from depth when the dataset has none (faster)");
  app.add_option("--format", args->format, "Force a reader instead of detecting one");
  app.add_option("--voxel", args->voxel, "Voxel size in metres for a fused scene cloud")
      ->check(CLI::PositiveNumber);
  return [args, &global] { return runInfo(*args, global); };
}

Registrar info_command{{"info", "Describe a dataset folder (format, frames, camera, trajectory, cloud)", 10,
               setupInfo}};

}  // namespace
}  // namespace og::cli
