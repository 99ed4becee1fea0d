// octree-graph perceive DATASET --out DIR: class-agnostic masks (+ CLIP features) per frame.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include "command.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/clip_model.hpp"
#include "og/perception/segmenter_perception.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

struct PerceiveRequest {
  std::string dataset;
  std::string segmenter = "builtin";
  std::string segmenter_config;
  std::string clip;
  int stride = 1;
  int threads = 0;
  int width = 0, height = 0;
  std::string overlays;
  bool float32 = false, unpacked = false;
  std::string out;
};

int runPerceive(const PerceiveRequest& r, const GlobalOptions& global) {
  if (r.stride < 1) throw InputError("--stride must be >= 1");
  if (r.threads < 0) throw InputError("--threads must be >= 0 (0 = all cores)");
  if ((r.width == 0) != (r.height == 0) || r.width < 0 || r.height < 0)
    throw InputError("--width and --height must be given together and be positive");
  if (!isSegmenterSpec(r.segmenter))
    throw InputError("unknown segmenter '" + r.segmenter + "' (use builtin or torchscript:FILE)");
  if (!fs::is_directory(r.dataset)) throw InputError(r.dataset, "dataset folder not found");
  const bool builtin = r.segmenter == "builtin";
  if (!r.segmenter_config.empty() && !builtin)
    throw InputError("--segmenter-config applies to --segmenter builtin only");
  RgbdSegmenterConfig seg_config;
  if (!r.segmenter_config.empty())
    seg_config = loadConfig<RgbdSegmenterConfig>(loadJsonFile(r.segmenter_config),
                                                 r.segmenter_config);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = r.threads == 0 ? cores : r.threads;

  DatasetOptions dopt;
  dopt.stride = r.stride;
  dopt.width = r.width;
  dopt.height = r.height;
  const std::unique_ptr<Dataset> dataset = openDataset(r.dataset, dopt);
  if (dataset->frameCount() == 0) throw InputError(r.dataset, "the dataset has no frames");

  std::shared_ptr<const ClipImageEncoder> encoder;
  if (!r.clip.empty()) {
    loadClipModelInfo(r.clip);  // names a missing folder or clip.json, with or without libtorch
    ClipRuntimeConfig clip_config;
    clip_config.threads = threads;
    encoder = std::make_shared<ClipImageEncoder>(r.clip, clip_config);
  }
  PerceiveOptions options;
  options.workers = builtin ? threads : 1;
  options.write.packed_masks = !r.unpacked;
  options.write.float16 = !r.float32;
  options.overlays = r.overlays;
  options.metadata = {{"dataset", fs::absolute(r.dataset).lexically_normal().string()},
                      {"stride", r.stride},
                      {"segmenter_spec", r.segmenter},
                      {"clip_model_dir", r.clip.empty() ? nlohmann::json()
                                                        : nlohmann::json(fs::absolute(r.clip)
                                                                             .lexically_normal()
                                                                             .string())}};
  if (builtin) options.metadata["segmenter_config"] = toJson(seg_config);
  Progress progress(Progress::Options{.quiet = global.quiet});
  const std::string spec = r.segmenter;
  const PerceiveSummary s = writeSegmenterPerception(
      *dataset, [&] { return makeSegmenter(spec, seg_config, threads); }, encoder, r.out, options,
      &progress);
  if (!global.quiet) {
    std::cout << fmt::format(
        "perceive: {} frames (stride {}), {} masks ({:.1f} per frame, {}..{}), {}\n"
        "segment {:.2f} s, encode {:.2f} s, write {:.2f} s\nwrote {}{}\n",
        s.frames, r.stride, s.masks, static_cast<double>(s.masks) / s.frames, s.min_masks,
        s.max_masks,
        encoder ? fmt::format("{}-d CLIP features ({})", s.dim, encoder->info().name)
                : std::string("no features (give --clip MODEL_DIR for CLIP features)"),
        s.seconds_segment, s.seconds_encode, s.seconds_write, r.out,
        r.overlays.empty() ? std::string() : ", overlays in " + r.overlays);
  }
  return 0;
}

const Registrar perceive_command{
    {"perceive", "Segment every frame of a scan (built-in RGB-D segmenter or a TorchScript model), "
                 "optionally with CLIP features, into perception .npz files",
     39, [](CLI::App& app, const GlobalOptions& global) {
       auto r = std::make_shared<PerceiveRequest>();
       app.add_option("dataset", r->dataset,
                      "Scan folder in any layout `octree-graph info` reads")
           ->required();
       app.add_option("--segmenter", r->segmenter,
                      "Mask source: builtin (class-agnostic RGB-D segmenter, no weights; "
                      "docs/segmenter.md) or torchscript:FILE (an exported mask model, "
                      "docs/perception-models.md)")
           ->capture_default_str();
       app.add_option("--segmenter-config", r->segmenter_config,
                      "JSON file of RgbdSegmenterConfig fields for the builtin segmenter");
       app.add_option("--clip", r->clip,
                      "CLIP model folder (clip.json + TorchScript files, tools/export_clip.py): "
                      "adds a visual feature per mask. Without it masks and scores only");
       app.add_option("--stride", r->stride, "Use every n-th frame")->capture_default_str();
       app.add_option("--threads", r->threads,
                      "Threads: frames segmented at once (builtin) and CLIP/TorchScript threads "
                      "(0 = all cores)")
           ->capture_default_str();
       app.add_option("--width", r->width, "Read frames at this width (with --height; 0 = own)");
       app.add_option("--height", r->height, "Read frames at this height");
       app.add_option("--overlays", r->overlays,
                      "Also write DIR/<frame id>.png: the masks coloured over the colour image");
       app.add_flag("--float32", r->float32, "Store features as float32 (default float16)");
       app.add_flag("--unpacked", r->unpacked,
                    "Store masks as bool arrays (default np.packbits bits)");
       app.add_option("--out", r->out,
                      "Output folder of <frame id>.npz + perception.json (replaced whole on "
                      "success, untouched on error)")
           ->required();
       app.footer(
           "Writes one .npz per frame in the perception format (docs/perception-format.md): "
           "masks, scores, and with --clip the features; perception.json records the source, "
           "the segmenter config and the per-frame counts. Use the folder with `octree-graph "
           "build DATASET --perception DIR --clip MODEL_DIR`, or run perception inline with "
           "`build --perception builtin --clip MODEL_DIR`.");
       return [r, &global] { return runPerceive(*r, global); };
     }}};

}  // namespace
}  // namespace og::cli
