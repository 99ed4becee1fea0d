// octree-graph perceive DATASET --out DIR: class-agnostic masks (+ CLIP features) per frame.
// octree-graph oracle SCAN: simulated perception for a labelled scan.
// octree-graph perception-info PATH: check and summarise perception .npz files.
#include "command.hpp"
#include "og/perception/oracle.hpp"
#include "og/perception/perception_format.hpp"
#include "og/perception/perception_summary.hpp"
#include "og/perception/segmenter_perception.hpp"

namespace og::cli {
namespace {

std::function<int()> setupPerceive(CLI::App& app, GlobalOptions& global) {
  auto r = std::make_shared<PerceiveRequest>();
  app.add_option("dataset", r->dataset, "Scan folder in any layout `octree-graph info` reads")->required();
  app.add_option("--segmenter", r->segmenter,
                 "Mask source: builtin (class-agnostic RGB-D segmenter, no weights; docs/segmenter.md) or "
                 "torchscript:FILE (an exported mask model, docs/perception-models.md)");
  app.add_option("--segmenter-config", r->segmenter_config,
                 "JSON file of RgbdSegmenterConfig fields for the builtin segmenter");
  app.add_option("--clip", r->clip,
                 "CLIP model folder (clip.json + TorchScript files, tools/export_clip.py): "
                 "adds a visual feature per mask. Without it masks and scores only");
  app.add_option("--stride", r->stride, "Use every n-th frame");
  app.add_option("--threads", r->threads,
                 "Threads: frames segmented at once (builtin) and CLIP/TorchScript threads (0 = all cores)");
  app.add_option("--width", r->width, "Read frames at this width (with --height; 0 = own)");
  app.add_option("--height", r->height, "Read frames at this height");
  app.add_option("--overlays", r->overlays,
                 "Also write DIR/<frame id>.png: the masks coloured over the colour image");
  app.add_flag("--float32", r->float32, "Store features as float32 (default float16)");
  app.add_flag("--unpacked", r->unpacked, "Store masks as bool arrays (default np.packbits bits)");
  app.add_option("--out", r->out,
                 "Output folder of <frame id>.npz + perception.json (replaced whole on success, untouched on error)")
      ->required();
  app.footer(
      "Writes one .npz per frame in the perception format (docs/perception-format.md): masks, scores, and with "
      "--clip the features; perception.json records the source, the segmenter config and the per-frame counts. "
      "Use the folder with `octree-graph build DATASET --perception DIR --clip MODEL_DIR`, or run perception "
      "inline with `build --perception builtin --clip MODEL_DIR`.");
  return [r, &global] {
    Progress progress(Progress::Options{.quiet = global.quiet});
    return printUnlessQuiet(global, describePerceive(*r, perceiveDataset(*r, &progress)));
  };
}

const Registrar perceive_command{{"perceive",
                                  "Segment every frame of a scan (built-in RGB-D segmenter or a TorchScript model), "
                 "optionally with CLIP features, into perception .npz files", 39, setupPerceive}};

struct OracleOptions {
  std::string scan;
  TextEncoderKind encoder = TextEncoderKind::Auto;
  std::filesystem::path data_dir;
  OracleConfig config;
  bool float32 = false, unpacked = false;
};

std::function<int()> setupOracle(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<OracleOptions>();
  app.footer(
      "Writes SCAN/perception/<id>.npz for every SCAN/instance/<id>.png (the perception format of "
      "docs/perception-format.md) and SCAN/perception/oracle.json. Masks come from the ground-truth instance images "
      "with a seeded error model (misses, splits, merges, boundary noise, spurious masks); features are text "
      "embeddings of the classes in SCAN/gt/objects.json plus noise. An existing perception folder is replaced.");
  app.add_option("scan", o->scan, "Scan folder with instance/ and gt/objects.json")->required()
      ->check(CLI::ExistingDirectory);
  addConfigOption(app, o->config, "JSON file with OracleConfig fields (error rates, noise levels)")
      ->check(CLI::ExistingFile);
  app.add_option("--seed", o->config.seed, "Random seed (overrides the config's)");
  addTextEncoderOptions(app, o->encoder, o->data_dir,
                        "Text encoder for class features: auto (the CLIP table when --data has it, else hash), "
                        "table, hash");
  app.add_flag("--float32", o->float32, "Store features as float32 (default float16)");
  app.add_flag("--unpacked", o->unpacked, "Store masks as bool arrays (default np.packbits bits)");
  return [o, &global] {
    checkOptions(o->config);
    const auto encoder = makeTextEncoder(o->encoder, o->data_dir);
    Progress progress(Progress::Options{.quiet = global.quiet});
    const PerceptionWriteOptions write{.packed_masks = !o->unpacked, .float16 = !o->float32};
    const OracleSummary s = writeOraclePerception(o->scan, o->config, *encoder, &progress, write);
    if (!global.quiet)
      std::cout << fmt::format("oracle perception: {} frames, {} detections ({:.1f} per frame), text encoder {} ({}-d; "
                               "{}), seed {}\nwrote {}\n",
                               s.frames, s.detections, s.frames ? static_cast<double>(s.detections) / s.frames : 0.0,
                               s.encoder, encoder->dim(), textEncoderReason(o->encoder, o->data_dir), o->config.seed,
                               (std::filesystem::path(o->scan) / "perception").string());
    return 0;
  };
}

std::function<int()> setupPerceptionInfo(CLI::App& app, GlobalOptions&) {
  struct Options {
    std::string path;
    int width = 0, height = 0;
  };
  auto o = std::make_shared<Options>();
  app.footer(
      "Reads every <frame id>.npz of a folder (or one file) with the same checks the pipeline applies "
      "(docs/perception-format.md) and prints counts, sizes and dimensions. Exit code 2 names the first bad file "
      "and member.");
  app.add_option("path", o->path, "A perception folder or one .npz file")->required();
  app.add_option("--width", o->width, "Expected mask width (0 = any)");
  app.add_option("--height", o->height, "Expected mask height (0 = any)");
  return [o] {
    std::cout << summarizePerceptionFiles(o->path, o->width, o->height).text();
    return 0;
  };
}

const Registrar oracle_command{
    {"oracle", "Simulate perception (masks, features, captions) for a labelled scan from its instance images", 40,
     setupOracle}};
const Registrar perception_info_command{
    {"perception-info", "Check perception .npz files and summarise them", 41, setupPerceptionInfo}};

}  // namespace
}  // namespace og::cli
