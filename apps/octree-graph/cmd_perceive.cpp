// octree-graph perceive DATASET --out DIR: class-agnostic masks (+ CLIP features) per frame.
#include <iostream>

#include "command.hpp"
#include "og/core/progress.hpp"
#include "og/perception/segmenter_perception.hpp"

namespace og::cli {
namespace {

int runPerceive(const PerceiveRequest& r, const GlobalOptions& global) {
  Progress progress(Progress::Options{.quiet = global.quiet});
  const PerceiveSummary s = perceiveDataset(r, &progress);
  if (!global.quiet) std::cout << describePerceive(r, s);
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
