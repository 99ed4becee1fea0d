// octree-graph info DATASET: what a dataset folder holds, as the readers see it.
#include <iostream>

#include "command.hpp"
#include "og/core/progress.hpp"
#include "og/io/dataset_summary.hpp"

namespace og::cli {
namespace {

struct InfoArgs {
  std::string dataset, format;
  int stride = 1;
  bool json = false, no_fuse = false;
  double voxel = 0.02;
};

int runInfo(const InfoArgs& args, const GlobalOptions& global) {
  const auto ds = openDataset(args.dataset, {.stride = args.stride, .fusion_voxel = args.voxel, .format = args.format});
  Progress progress(Progress::Options{.quiet = global.quiet || args.json});
  const DatasetSummary s = summarizeDataset(*ds, args.stride, args.voxel, !args.no_fuse, &progress);
  std::cout << (args.json ? s.toJson().dump(2) + "\n" : s.text());
  return 0;
}

std::function<int()> setupInfo(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<InfoArgs>();
  std::string formats;
  for (const auto& f : datasetFormats()) formats += (formats.empty() ? "" : ", ") + f;
  app.description(
      "Show what a dataset folder holds: detected format, frames, image size, intrinsics, depth scale, trajectory "
      "length and bounds, scene cloud (given, or fused from depth) and ground truth. Formats: " +
      formats + " (see docs/datasets.md).");
  app.add_option("DATASET", args->dataset, "Dataset folder (or a manifest .json file)")->required();
  app.add_option("--stride", args->stride, "Use every N-th frame")->check(CLI::PositiveNumber);
  app.add_flag("--json", args->json, "Print one JSON object instead of text");
  app.add_flag("--no-fuse", args->no_fuse, "Do not fuse a scene cloud from depth when the dataset has none (faster)");
  app.add_option("--format", args->format, "Force a reader instead of detecting one");
  app.add_option("--voxel", args->voxel, "Voxel size in metres for a fused scene cloud")->check(CLI::PositiveNumber);
  return [args, &global] { return runInfo(*args, global); };
}

Registrar info_command{{"info", "Describe a dataset folder (format, frames, camera, trajectory, cloud)", 10, setupInfo}};

}  // namespace
}  // namespace og::cli
