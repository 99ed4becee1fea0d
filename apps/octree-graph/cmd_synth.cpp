// octree-graph synth: a procedural indoor scene rendered to a labelled RGB-D scan.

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

struct SynthOptions : ScanOutputOptions {
  std::optional<std::string> preset;
};

int runSynth(const SynthOptions& o, const GlobalOptions& global) {
  SynthScanConfig config;
  if (!o.config_file.empty()) config = loadConfig<SynthScanConfig>(loadJsonFile(o.config_file), o.config_file);
  if (o.preset) config.scene.preset = *o.preset;
  if (o.seed) config.scene.seed = *o.seed;
  if (o.frames) config.max_frames = *o.frames;
  if (o.noise) config.noise.enabled = true;
  checkOptions(config, o.config_file.empty() ? std::string("synth options") : o.config_file);
  const std::string scene = sceneNameOf(o.out);
  const auto encoder = scanEncoder(o);
  Progress progress(Progress::Options{.quiet = global.quiet});
  AtomicDirectory dir(o.out);
  ScanSummary s = writeSynthScan(config, dir.path(), scene, &progress);
  return finishScan(std::move(s), dir, o, encoder.get(), config.scene.seed, progress, global);
}

Command synthCommand() {
  return {"synth", "Generate a labelled synthetic RGB-D scan: procedural rooms, rendered frames, ground truth", 20,
          [](CLI::App& app, const GlobalOptions& global) {
            auto o = std::make_shared<SynthOptions>();
            app.description(
                "Generates a seeded procedural indoor scene (rooms with doors and windows, 20+ "
                "ScanNet200 object classes), renders RGB, depth and instance images along a camera "
                "path that scans every room, and writes OUT in the ScanNet export layout with "
                "ground truth (scene cloud, segs/aggregation, gt/objects.json, gt/free_space.json) "
                "and oracle perception (perception/). The same preset and seed give byte-identical "
                "files. See docs/synth.md.");
            addScanOutputOptions(app, *o, "Random seed of scene, path and sensor noise (default 1)",
                                 "JSON file with SynthScanConfig fields (scene, camera, trajectory, noise, …)");
            app.add_option("--preset", o->preset, "small (1 room, ~15 objects), medium (2 rooms, ~40), large (3 rooms, ~120)")
                ->check(CLI::IsMember({"small", "medium", "large"}));
            return [o, &global] { return runSynth(*o, global); };
          }};
}

Registrar synth_command{synthCommand()};

}  // namespace
}  // namespace og::cli
