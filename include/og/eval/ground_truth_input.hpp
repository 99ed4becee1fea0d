#pragma once
// Reading per-vertex ground truth and predictions for evaluation from the layouts people have.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "og/io/dataset.hpp"

namespace og {

/// Integers per vertex from .npy (shape (N) or (N,1), any integer or bool dtype; floats only
/// when integral) or text (.txt: one integer per line, the ScanNet benchmark format).
/// Throws InputError for a missing file, another shape, a non-integral value or another type.
std::vector<std::int64_t> readPerVertexValues(const std::filesystem::path& file);
/// readPerVertexValues as ids: negative values are 0 (none); InputError naming the file for
/// values beyond uint32.
std::vector<std::uint32_t> readPerVertexIds(const std::filesystem::path& file);

/// One integer per line (the ScanNet benchmark's text format; surrounding blanks and a final
/// empty line allowed). Throws InputError naming the file and line for an empty line or a
/// non-integer.
std::vector<std::int64_t> readIntegerLines(const std::filesystem::path& file);
/// Vertex positions from .npy (float/double (N, ≥3): the first three columns, e.g. ScanNet
/// *_vert_all.npy) or .ply. Throws InputError for a missing file, bad shape or non-finite value.
std::vector<Eigen::Vector3f> readVertexPositions(const std::filesystem::path& file);

/// Ground truth of one scene; arrays a source lacks are empty.
struct SceneGroundTruth {
  std::string scene;
  std::string source;                      ///< what was read, for messages
  std::vector<Eigen::Vector3f> positions;  ///< vertex positions (for the k-NN fill)
  std::vector<std::uint32_t> instance;     ///< instance id per vertex, 0 = unannotated
  std::vector<std::uint32_t> semantic;     ///< class id per vertex, 0 = none
  std::vector<ClassInfo> classes;          ///< the source's own class table, if it has one
  /// NYU40 class id per vertex when the source maps its classes to NYU40 (a ScanNet scan's
  /// labels table); the 20-class ScanNet evaluation scores against these.
  std::vector<std::uint32_t> nyu40;
  /// Vertices: the length of the first non-empty array.
  std::size_t vertexCount() const;
};

/// The scenes in a ground-truth folder: names with a `<scene>_ins_label_all.npy` or
/// `<scene>_sem_label_all.npy` array, or with a benchmark `<scene>.txt`; sorted.
std::vector<std::string> groundTruthScenes(const std::filesystem::path& folder);

/// Loads ground truth from `path`:
/// - a folder of ScanNet-style arrays `<scene>_ins_label_all.npy`, `<scene>_sem_label_all.npy`
///   and optionally `<scene>_vert_all.npy` (positions);
/// - a ScanNet benchmark instance file `<scene>.txt` (class·1000 + instance per line; semantic
///   = value / 1000), or a folder of them;
/// - a dataset folder that openDataset reads (scene = folder name): its scene cloud and
///   groundTruth().
/// `scene` picks the scene in a folder of arrays or benchmark files (empty: the only one).
/// Negative ids read as 0. Throws InputError naming what is missing or inconsistent.
SceneGroundTruth loadSceneGroundTruth(const std::filesystem::path& path,
                                      const std::string& scene = {});

}  // namespace og
