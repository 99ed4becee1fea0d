// octree-graph demo: the whole pipeline on a synthetic scan it generates (og::runDemo).
// octree-graph info DATASET: what a dataset folder holds, as the readers see it.
// octree-graph build: a posed RGB-D scan + 2D perception → 3D instances and the Octree-Graph.
#include "command.hpp"
#include "og/io/dataset_summary.hpp"
#include "og/pipeline/build_scene.hpp"
#include "og/pipeline/demo.hpp"

namespace og::cli {
namespace {

std::function<int()> setupDemo(CLI::App& app, GlobalOptions&) {
  auto o = std::make_shared<DemoOptions>();
  o->data_dir = defaultDataDir();
  app.description(
      "Generates a synthetic labelled scan, builds its Octree-Graph, evaluates the instances against the ground "
      "truth, answers text queries and plans a path to a queried object. Needs no input.");
  app.add_option("--data", o->data_dir, "Shared data folder (CLIP text table)");
  app.add_option("--out", o->out, "Where to write outputs");
  app.add_option("--preset", o->preset, "Synthetic scene size: small, medium, large")
      ->check(CLI::IsMember({"small", "medium", "large"}));
  app.add_option("--seed", o->seed, "Scene seed");
  app.add_option("--frames", o->frames, "Frames of the scan (0 = the whole path)")->check(CLI::NonNegativeNumber);
  return [o] {
    runDemo(*o, std::cout);
    return 0;
  };
}

Registrar demo_command{{"demo", "Run the whole pipeline on a synthetic scan it generates and print the results",
                        1, setupDemo}};

struct InfoArgs {
  std::string dataset;
  DatasetOptions options;
  bool json = false, no_fuse = false;
};

std::function<int()> setupInfo(CLI::App& app, GlobalOptions& global) {
  auto args = std::make_shared<InfoArgs>();
  app.description(fmt::format(
      "Show what a dataset folder holds: detected format, frames, image size, intrinsics, depth scale, trajectory "
      "length and bounds, scene cloud (given, or fused from depth) and ground truth. Formats: {} (see "
      "docs/datasets.md).", fmt::join(datasetFormats(), ", ")));
  app.add_option("DATASET", args->dataset, "Dataset folder (or a manifest .json file)")->required();
  app.add_option("--stride", args->options.stride, "Use every N-th frame")->check(CLI::PositiveNumber);
  app.add_flag("--json", args->json, "Print one JSON object instead of text");
  app.add_flag("--no-fuse", args->no_fuse, "Do not fuse a scene cloud from depth when the dataset has none (faster)");
  app.add_option("--format", args->options.format, "Force a reader instead of detecting one");
  app.add_option("--voxel", args->options.fusion_voxel, "Voxel size in metres for a fused scene cloud")
      ->check(CLI::PositiveNumber);
  return [args, &global] {
    Progress progress(Progress::Options{.quiet = global.quiet || args->json});
    const DatasetSummary s = summarizeDataset(args->dataset, args->options, !args->no_fuse, &progress);
    std::cout << (args->json ? s.toJson().dump(2) + "\n" : s.text());
    return 0;
  };
}

Registrar info_command{{"info", "Describe a dataset folder (format, frames, camera, trajectory, cloud)",
                        10, setupInfo}};

std::function<int()> setupBuild(CLI::App& app, GlobalOptions& global) {
  auto r = std::make_shared<BuildRequest>();
  auto out = std::make_shared<std::filesystem::path>();
  r->data_dir = defaultDataDir();
  app.add_option("dataset", r->dataset,
                 "Scan folder in any layout `octree-graph info` reads (ScanNet, Replica, TUM, "
                 "Redwood, HM3D, manifest)")->required();
  app.add_option("--perception", r->perception,
                 "Per-frame masks and features: a folder of .npz files (docs/perception-format.md), 'oracle' "
                 "for simulated perception from a synthetic scan's ground truth, or a live segmenter run on "
                 "every frame: 'builtin' (RGB-D segmenter, docs/segmenter.md) or 'torchscript:FILE' (a mask "
                 "model), both with --clip. Default: DATASET/perception");
  app.add_option("--clip", r->clip,
                 "CLIP model folder (clip.json, tools/export_clip.py): its text tower "
                 "encodes the vocabulary (instead of --encoder) and, with a live segmenter, "
                 "its image tower gives the masks and IFA views their features");
  app.add_option("--threads", r->threads, "CLIP / TorchScript threads (0 = all cores)");
  app.add_option("--oracle-config", r->oracle_config,
                 "With --perception oracle: 'perfect' (no errors) or a JSON error model; "
                 "default: the one in DATASET/perception/oracle.json, else the defaults");
  app.add_option("--preset", r->preset,
                 "Mapping preset: improved (default: keeps floors whole, keeps touching "
                 "objects apart, docs/mapping.md#improved), scannet (the authors' ScanNet "
                 "merge, bit for bit) or replica (the authors' Replica merge)");
  app.add_option("--config", r->config_file,
                 "JSON build config: stride, width, height, vocabulary, encoder, and 'mapping', 'graph' and "
                 "'segmenter' (builtin segmenter) sections (docs/cli.md#build)");
  app.add_option_function<std::string>("--stride", [r](const std::string& v) { r->stride = parseStride(v, "--stride"); },
      "Every n-th frame, or 'auto' (default; 5 with the scannet and replica presets): the largest stride up to the "
      "official 5 that keeps used frames within 15 cm and 10 degrees (median)");
  app.add_option("--vocabulary", r->vocabulary,
                 "Label vocabulary: scannet200 (default), scannet20, nyu40, replica, a "
                 "class-table .tsv or a .txt with one class name per line");
  app.add_option("--semantic-vocabulary", r->semantic_vocabulary,
                 "Vocabulary of vertex_labels.npy (same forms as --vocabulary); default: scannet20 for a "
                 "scannet200 build under the paper protocol, else the label vocabulary");
  app.add_option("--protocol", r->protocol,
                 "Evaluation protocol the outputs follow: paper (the authors' evaluation, "
                 "default) or benchmark (docs/evaluation.md#protocols)");
  app.add_option("--encoder", r->encoder,
                 "Text encoder for the vocabulary: auto, table (CLIP ViT-B table) or hash. "
                 "Default: the one recorded in the perception folder's oracle.json, else auto");
  app.add_option("--data", r->data_dir, "Shared data folder (the CLIP text table)");
  app.add_option("--out", *out, "Output folder (replaced whole on success, untouched on error)")->required();
  app.footer(
      "Writes OUT/instances.npz (the instance map), vertex_labels.npy, vertex_instances.npy and "
      "vertex_visibility.npy (per scene vertex), instances.ply (coloured by instance), pred/ and pred_agnostic/ "
      "(ScanNet benchmark layout, for `octree-graph eval instance|semantic --pred` and `eval instance "
      "--class-agnostic --pred`), scene.ogx (the Octree-Graph) and report.json (per-stage time and peak memory, "
      "counts). See docs/mapping.md.");
  return [r, out, &global] {
    r->quiet = global.quiet;
    const SceneBuild built = buildScene(*r);
    return printUnlessQuiet(global, describeSceneBuild(built, writeSceneOutputs(built, *out), *out));
  };
}

Registrar build_command{{"build", "Build 3D instances and the Octree-Graph from a scan and its 2D perception",
                         10, setupBuild}};

}  // namespace
}  // namespace og::cli
