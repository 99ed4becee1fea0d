// octree-graph render-cloud: a labelled point cloud (e.g. ScanNet vertices) rendered to a scan.

#include <filesystem>
#include <iostream>
#include <optional>

#include "command.hpp"
#include "scan_output.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/io/atomic_output.hpp"
#include "og/synth/synth_scan.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

struct RenderCloudOptions : ScanOutputOptions {
  std::string cloud;
};

int runRenderCloud(const RenderCloudOptions& o, const GlobalOptions& global) {
  CloudScanConfig config;
  if (!o.config_file.empty()) config = loadConfig<CloudScanConfig>(loadJsonFile(o.config_file), o.config_file);
  if (o.seed) config.seed = *o.seed;
  if (o.frames) config.max_frames = *o.frames;
  if (o.noise) config.noise.enabled = true;
  checkOptions(config, o.config_file.empty() ? std::string("render-cloud options") : o.config_file);
  const LabelledCloud cloud = readLabelledCloud(o.cloud);
  const std::string scene = sceneNameOf(o.out);
  const auto encoder = scanEncoder(o);
  Progress progress(Progress::Options{.quiet = global.quiet});
  AtomicDirectory dir(o.out);
  ScanSummary s = writeCloudScan(cloud, config, dir.path(), scene, &progress);
  return finishScan(std::move(s), dir, o, encoder.get(), config.seed, progress, global);
}

Command renderCloudCommand() {
  return {"render-cloud", "Render a labelled point cloud (ScanNet vertices) into a labelled RGB-D scan", 21,
          [](CLI::App& app, const GlobalOptions& global) {
            auto o = std::make_shared<RenderCloudOptions>();
            app.description(
                "Plans a camera path through the free floor of a labelled point cloud, renders RGB, "
                "depth and instance images by z-buffered point splatting, and writes OUT in the "
                "ScanNet export layout: the scene cloud is the input points, ground truth comes "
                "from its labels (NYU40 ids mapped to ScanNet200 names, see docs/synth.md), plus "
                "oracle perception (perception/).");
            app.add_option("cloud", o->cloud,
                           "<name>_vert_all.npy (with <name>_ins_label_all.npy and <name>_sem_label_all.npy "
                           "beside it) or a PLY with instance and NYU40 label vertex properties")
                ->required();
            addScanOutputOptions(app, *o, "Random seed of path, noise and oracle (default 0)",
                                 "JSON file with CloudScanConfig fields (camera, trajectory, splat, …)");
            return [o, &global] { return runRenderCloud(*o, global); };
          }};
}

Registrar render_cloud_command{renderCloudCommand()};

}  // namespace
}  // namespace og::cli
