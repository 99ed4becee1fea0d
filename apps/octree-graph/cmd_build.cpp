// octree-graph build: a posed RGB-D scan + 2D perception → 3D instances and the Octree-Graph.
#include <cstdlib>
#include <iostream>

#include "command.hpp"
#include "og/pipeline/build_scene.hpp"

namespace og::cli {
namespace {

Registrar build_command{
    {"build", "Build 3D instances and the Octree-Graph from a scan and its 2D perception", 10,
     [](CLI::App& app, const GlobalOptions& global) {
       auto r = std::make_shared<BuildRequest>();
       auto out = std::make_shared<std::filesystem::path>();
       auto data_dir = std::make_shared<std::string>(defaultDataDir());
       auto stride = std::make_shared<int>(0);
       app.add_option("dataset", r->dataset,
                      "Scan folder in any layout `octree-graph info` reads (ScanNet, Replica, TUM, "
                      "Redwood, HM3D, manifest)")
           ->required();
       app.add_option("--perception", r->perception,
                      "Per-frame masks and features: a folder of .npz files "
                      "(docs/perception-format.md), 'oracle' for simulated perception from a "
                      "synthetic scan's ground truth, or a live segmenter run on every frame: "
                      "'builtin' (RGB-D segmenter, docs/segmenter.md) or 'torchscript:FILE' (a "
                      "mask model), both with --clip. Default: DATASET/perception");
       app.add_option("--clip", r->clip,
                      "CLIP model folder (clip.json, tools/export_clip.py): its text tower "
                      "encodes the vocabulary (instead of --encoder) and, with a live segmenter, "
                      "its image tower gives the masks and IFA views their features");
       app.add_option("--threads", r->threads, "CLIP / TorchScript threads (0 = all cores)")
           ->capture_default_str();
       app.add_option("--oracle-config", r->oracle_config,
                      "With --perception oracle: 'perfect' (no errors) or a JSON error model; "
                      "default: the one in DATASET/perception/oracle.json, else the defaults");
       app.add_option("--preset", r->preset,
                      "Mapping preset: improved (default: keeps floors whole, keeps touching "
                      "objects apart, docs/mapping.md#improved), scannet (the authors' ScanNet "
                      "merge, bit for bit) or replica (the authors' Replica merge)");
       app.add_option("--config", r->config_file,
                      "JSON build config: stride, width, height, vocabulary, encoder, and "
                      "'mapping', 'graph' and 'segmenter' (builtin segmenter) sections "
                      "(docs/cli.md#build)");
       app.add_option("--stride", *stride, "Use every n-th frame (default 5, the official value)");
       app.add_option("--vocabulary", r->vocabulary,
                      "Label vocabulary: scannet200 (default), scannet20, nyu40, replica, a "
                      "class-table .tsv or a .txt with one class name per line");
       app.add_option("--semantic-vocabulary", r->semantic_vocabulary,
                      "Vocabulary of vertex_labels.npy (same forms as --vocabulary); default: "
                      "scannet20 for a scannet200 build under the paper protocol, else the "
                      "label vocabulary");
       app.add_option("--protocol", r->protocol,
                      "Evaluation protocol the outputs follow: paper (the authors' evaluation, "
                      "default) or benchmark (docs/evaluation.md#protocols)");
       app.add_option("--encoder", r->encoder,
                      "Text encoder for the vocabulary: auto, table (CLIP ViT-B table) or hash. "
                      "Default: the one recorded in the perception folder's oracle.json, else auto");
       app.add_option("--data", *data_dir, "Shared data folder (the CLIP text table)")
           ->capture_default_str();
       app.add_option("--out", *out,
                      "Output folder (replaced whole on success, untouched on error)")
           ->required();
       app.footer(
           "Writes OUT/instances.npz (the instance map), vertex_labels.npy, "
           "vertex_instances.npy and vertex_visibility.npy (per scene vertex), instances.ply (coloured by instance), "
           "pred/ and pred_agnostic/ (ScanNet benchmark layout, for `octree-graph eval "
           "instance|semantic --pred` and `eval instance --class-agnostic --pred`), "
           "scene.ogx (the Octree-Graph) and report.json (per-stage time and peak memory, "
           "counts). See docs/mapping.md.");
       return [r, out, data_dir, stride, &global] {
         r->data_dir = *data_dir;
         if (*stride != 0) r->stride = *stride;
         r->quiet = global.quiet;
         const SceneBuild built = buildScene(*r);
         const nlohmann::json report = writeSceneOutputs(built, *out);
         if (!global.quiet) std::cout << describeSceneBuild(built, report, *out);
         return 0;
       };
     }}};

}  // namespace
}  // namespace og::cli
