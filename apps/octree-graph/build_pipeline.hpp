#pragma once
// `octree-graph build`: dataset + perception → instance map, labels, Octree-Graph, report.
// The demo runs the same function.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace og::cli {

/// What to build and where (the command's options).
struct BuildRequest {
  std::filesystem::path dataset;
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
  std::string preset;       ///< mapping preset; empty = the config's, else "scannet"
  std::string config_file;  ///< JSON build config (docs/cli.md#build)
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
  std::optional<int> stride;  ///< overrides the config's frame stride
  std::filesystem::path data_dir;  ///< shared data (the CLIP table)
  std::filesystem::path out;
  bool quiet = false;
};

/// What a build produced.
struct BuildResult {
  nlohmann::json report;  ///< also written to OUT/report.json
  std::string summary;    ///< human-readable lines
};

/// Runs the whole build and commits OUT atomically (nothing is left behind on an error).
/// Throws InputError for bad input.
BuildResult runBuild(const BuildRequest& request);

}  // namespace og::cli
