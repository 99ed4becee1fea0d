// octree-graph synth: a procedural indoor scene rendered to a labelled RGB-D scan.
// octree-graph render-cloud: a labelled point cloud (e.g. ScanNet vertices) rendered to a scan.
#include "command.hpp"
#include "og/synth/make_scan.hpp"

namespace og::cli {
namespace {

template <class Config>
struct ScanArgs {
  std::string cloud;  ///< render-cloud's input
  ScanOutput output;
  Config config;
};

/// The options both commands share (`seed`, --frames and --noise set the config's fields) and
/// their action: `make(args, progress)` writes the scan and returns its summary.
template <class Config, class Make>
std::function<int()> addScanOptions(CLI::App& app, GlobalOptions& global, std::shared_ptr<ScanArgs<Config>> a,
                                    std::uint64_t& seed, const std::string& config_help, Make make) {
  ScanOutput& o = a->output;
  app.add_option("--out", o.out, "Output scan folder (replaced when it exists); its name is the scene name")
      ->required();
  addConfigOption(app, a->config, config_help)->check(CLI::ExistingFile);
  app.add_option("--seed", seed, "Random seed of the scene, path, sensor noise and oracle");
  app.add_option("--frames", a->config.max_frames, "Number of frames, spread evenly over the path (0 = all)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--noise", a->config.noise.enabled,
               "Simulate depth sensor noise (axial noise, quantisation, drop-outs)");
  app.add_flag_callback("--no-perception", [&o] { o.perception = false; }, "Do not run the oracle perception");
  addTextEncoderOptions(app, o.encoder, o.data_dir, "Text encoder of the oracle: auto, table, hash");
  app.add_option("--report", o.report, "Write the summary as JSON to this file");
  return [a, &global, make, what = app.get_name() + " options"] {
    checkOptions(a->config, what);
    Progress progress(Progress::Options{.quiet = global.quiet});
    return printUnlessQuiet(global, make(*a, &progress));
  };
}

std::function<int()> setupSynth(CLI::App& app, GlobalOptions& global) {
  auto a = std::make_shared<ScanArgs<SynthScanConfig>>();
  app.description(
      "Generates a seeded procedural indoor scene (rooms with doors and windows, 20+ ScanNet200 object classes), "
      "renders RGB, depth and instance images along a camera path that scans every room, and writes OUT in the "
      "ScanNet export layout with ground truth (scene cloud, segs/aggregation, gt/objects.json, gt/free_space.json) "
      "and oracle perception (perception/). The same preset and seed give byte-identical files. See docs/synth.md.");
  app.add_option("--preset", a->config.scene.preset,
                 "small (1 room, ~15 objects), medium (2 rooms, ~40), large (3 rooms, ~120)")
      ->check(CLI::IsMember({"small", "medium", "large"}));
  return addScanOptions(app, global, a, a->config.scene.seed,
                        "JSON file with SynthScanConfig fields (scene, camera, trajectory, noise, …)",
                        [](const auto& s, Progress* p) { return makeSynthScan(s.config, s.output, p); });
}

std::function<int()> setupRenderCloud(CLI::App& app, GlobalOptions& global) {
  auto a = std::make_shared<ScanArgs<CloudScanConfig>>();
  app.description(
      "Plans a camera path through the free floor of a labelled point cloud, renders RGB, depth and instance images "
      "by z-buffered point splatting, and writes OUT in the ScanNet export layout: the scene cloud is the input "
      "points, ground truth comes from its labels (NYU40 ids mapped to ScanNet200 names, see docs/synth.md), plus "
      "oracle perception (perception/).");
  app.add_option("cloud", a->cloud,
                 "<name>_vert_all.npy (with <name>_ins_label_all.npy and <name>_sem_label_all.npy beside it) or a "
                 "PLY with instance and NYU40 label vertex properties")->required();
  return addScanOptions(app, global, a, a->config.seed,
                        "JSON file with CloudScanConfig fields (camera, trajectory, splat, …)",
                        [](const auto& s, Progress* p) { return makeCloudScan(s.cloud, s.config, s.output, p); });
}

Registrar synth_command{
    {"synth", "Generate a labelled synthetic RGB-D scan: procedural rooms, rendered frames, ground truth", 20,
     setupSynth}};
Registrar render_cloud_command{
    {"render-cloud", "Render a labelled point cloud (ScanNet vertices) into a labelled RGB-D scan", 21,
     setupRenderCloud}};

}  // namespace
}  // namespace og::cli
