#pragma once
// The whole build as a library call: a scan and its 2D perception → the instance map, labels,
// the Octree-Graph and a report with per-stage time and memory. `octree-graph build`, the demo,
// the benchmarks and the tests run it in-process.
//
//   og::BuildRequest request;
//   request.dataset = "scans/room0";
//   og::SceneBuild built = og::buildScene(request);   // nothing written yet
//   og::writeSceneOutputs(built, "maps/room0");       // the folder appears whole
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "og/core/point_cloud.hpp"
#include "og/core/progress.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/mapping/instance_map.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/perception_source.hpp"
#include "og/perception/text_encoder.hpp"

namespace og {

/// What to build (the `build` command's options; docs/cli.md#build).
struct BuildRequest {
  std::filesystem::path dataset;  ///< a scan folder in any layout openDataset reads
  /// A perception folder of .npz files, "oracle" (live oracle on a synthetic scan; it can
  /// re-extract features for IFA), "builtin" or "torchscript:FILE" (a live segmenter; needs
  /// `clip`, which also re-extracts IFA features) or empty (DATASET/perception when it exists).
  std::string perception;
  /// CLIP model folder (clip.json): its text tower encodes the vocabulary, its image tower
  /// gives live segmenter masks their features. Empty = none.
  std::filesystem::path clip;
  int threads = 0;  ///< CLIP / TorchScript threads (0 = all cores)
  /// Oracle error model: empty (the perception folder's oracle.json when present, else the
  /// defaults), "perfect" (no errors) or a JSON file.
  std::string oracle_config;
  std::string preset;       ///< mapping preset; empty = the config's, else "improved"
  std::string config_file;  ///< JSON build config (docs/cli.md#build)
  /// The same config given as JSON (the Python module's dicts); used when config_file is empty.
  nlohmann::json config = nlohmann::json::object();
  /// Text encoder: empty = the one recorded in DATASET/perception/oracle.json, else "auto".
  std::string encoder;
  /// Vocabulary: scannet200, scannet20, nyu40, replica, a class-table .tsv or a .txt of names.
  /// Empty: the config's, else "replica" for the replica preset and "scannet200" otherwise.
  std::string vocabulary;
  /// Vocabulary of the per-vertex labels (same forms); empty: the config's, else the protocol's
  /// choice (scannet20 for a scannet200 build under the paper protocol, else `vocabulary`).
  std::string semantic_vocabulary;
  /// Evaluation protocol of pred/, pred_agnostic/ and vertex_labels.npy: "paper" or
  /// "benchmark"; empty: the config's, else "paper".
  std::string protocol;
  /// Overrides the config's frame stride; kAutoStride = chosen from the camera path
  /// (chooseFrameStride). Unset in both: auto with `improved`, the official 5 with the
  /// authors' presets (scannet, replica).
  std::optional<int> stride;
  std::filesystem::path data_dir;  ///< shared data (the CLIP table)
  bool quiet = false;              ///< no progress lines
  /// Receives the progress lines instead of the terminal (Progress::Options::callback).
  Progress::Callback progress{};
};

/// BuildRequest::stride (and the config's "stride": "auto"): pick the stride from the camera path.
inline constexpr int kAutoStride = 0;

/// Parses a stride as given on the command line or in a batch: "auto" or a positive integer.
/// Throws InputError naming `where` otherwise.
int parseStride(const std::string& text, const std::string& where);

/// What buildScene made, in memory.
struct SceneBuild {
  std::string scene_name;  ///< the dataset folder's name
  PointCloud scene;        ///< the scene cloud the instances index
  InstanceMap map;         ///< instances after IFA, labelled
  OctreeGraph graph;
  /// The encoder the vocabulary was encoded with: the one to query the graph with.
  std::shared_ptr<const TextEncoder> text_encoder;
  /// Class id (in the label vocabulary) and confidence of each instance prediction.
  std::vector<std::uint32_t> instance_classes;
  std::vector<double> instance_confidences;
  /// Class id of each instance in the semantic vocabulary (0 = unlabelled).
  std::vector<std::int32_t> semantic_classes;
  /// Class-agnostic predictions are the merged instances before IFA (the paper protocol), kept
  /// here; else they are the map's predictions.
  bool agnostic_before_ifa = false;
  std::vector<VertexSet> agnostic_instances;
  std::vector<std::uint32_t> vertex_visibility;  ///< frames that saw each scene vertex
  bool paint_in_map_order = false;  ///< how vertex labels resolve overlaps (the protocol's rule)
  /// The report so far: everything but the "write" stage, "outputs" and "seconds_total".
  nlohmann::json report;
  std::string perception_label;  ///< where the masks came from, for the summary
  std::string encoder_reason;    ///< why this text encoder, for the summary
  std::chrono::steady_clock::time_point started{};
};

/// Runs every stage of the build. Throws InputError for bad input (before the slow steps
/// wherever it can be told: models, perception folder, vocabulary, config).
SceneBuild buildScene(const BuildRequest& request);

/// The same stages on a dataset and a perception source the caller made (in-memory arrays,
/// makeArrayDataset, ArrayPerception): the request's settings apply (config, preset, vocabulary,
/// encoder, protocol, progress); its dataset, perception, stride and size do not, as the
/// dataset already has them. The scene is named after dataset.path().
SceneBuild buildScene(const Dataset& dataset, PerceptionSource& perception, const BuildRequest& settings);

/// Writes OUT/instances.npz, vertex_labels.npy, vertex_instances.npy, vertex_visibility.npy,
/// instances.ply, pred/, pred_agnostic/, scene.ogx and report.json, all or nothing (the folder
/// is replaced whole on success). Returns the full report (also OUT/report.json).
nlohmann::json writeSceneOutputs(const SceneBuild& build, const std::filesystem::path& out);

/// The human-readable lines `octree-graph build` prints for a written build.
std::string describeSceneBuild(const SceneBuild& build, const nlohmann::json& report,
                               const std::filesystem::path& out);

}  // namespace og
