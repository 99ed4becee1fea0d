#pragma once
// Posed RGB-D datasets in the layouts people have: one interface, readers auto-detected.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "og/core/frame.hpp"
#include "og/core/point_cloud.hpp"

namespace og {

class Progress;

/// How to read a dataset.
struct DatasetOptions {
  int stride = 1;              ///< take every stride-th frame
  int width = 0, height = 0;   ///< target image size (0 = the depth image's own); K is scaled
  std::optional<double> depth_scale{};  ///< raw depth units per metre (default per format)
  std::filesystem::path scene_cloud{};  ///< a PLY to use as scene cloud instead of the dataset's
  double fusion_voxel = 0.02;  ///< voxel size when a scene cloud must be fused from depth
  double max_fusion_depth = 0.0;  ///< ignore depth beyond this when fusing (0 = no limit)
  std::string format{};  ///< force a reader ("scannet", "tum", …); empty = detect
};

/// One class of a ground-truth table.
struct ClassInfo {
  std::uint32_t id = 0;
  std::string name;
};

/// Per-vertex ground truth of the scene cloud.
struct GroundTruth {
  std::vector<std::uint32_t> instance;  ///< instance id per vertex, 0 = unannotated
  std::vector<std::uint32_t> semantic;  ///< class id per vertex, 0 = none
  std::vector<ClassInfo> classes;       ///< the class table the semantic ids refer to
  /// NYU40 class id per vertex (0 = none) when the labels table maps its classes to NYU40
  /// (ScanNet's `nyu40id` column): the ground truth of the 20-class ScanNet evaluation.
  std::vector<std::uint32_t> nyu40;
};

/// A posed RGB-D sequence with an optional scene cloud and ground truth. Several formats
/// implement it; openDataset picks one from the folder's contents.
class Dataset {
 public:
  virtual ~Dataset() = default;
  /// "scannet", "replica", "tum", "redwood", "hm3d", "manifest".
  virtual std::string format() const = 0;
  virtual const std::filesystem::path& path() const = 0;
  /// Frames after stride.
  virtual std::size_t frameCount() const = 0;
  /// Frame i (0 ≤ i < frameCount()), images at the target size, depth in metres.
  /// Throws InputError for a missing or corrupt file.
  virtual Frame frame(std::size_t i) const = 0;
  /// Frame i with only the images `parts` asks for decoded. Safe to call from several threads.
  virtual Frame frame(std::size_t i, FrameParts parts) const { return keepParts(frame(i), parts); }
  /// Pose of frame i without loading images.
  virtual Pose pose(std::size_t i) const = 0;
  /// Intrinsics at the target size.
  virtual Intrinsics intrinsics() const = 0;
  virtual double depthScale() const = 0;
  /// True when the dataset ships a scene cloud/mesh (or options named one).
  virtual bool hasSceneCloud() const = 0;
  /// The PLY the scene cloud is read from; empty when it is fused from depth.
  virtual std::filesystem::path sceneCloudFile() const { return {}; }
  /// The given scene cloud, or one fused from the frames (computed once, then cached).
  virtual const PointCloud& sceneCloud(Progress* progress = nullptr) const = 0;
  /// Ground truth for the scene cloud, when the dataset has it.
  virtual std::optional<GroundTruth> groundTruth() const = 0;
};

/// Opens the dataset in `folder`, detecting its format. Throws InputError naming the folder and
/// what was looked for when no format matches, or naming the file that is wrong.
std::unique_ptr<Dataset> openDataset(const std::filesystem::path& folder,
                                     const DatasetOptions& options = {});

/// The format openDataset would pick for `folder` ("scannet", …), or empty when none matches.
std::string detectDatasetFormat(const std::filesystem::path& folder);

/// The scene name of a scan or output folder: its name (trailing slashes ignored). Throws
/// InputError for "", "." and "..".
std::string sceneNameOf(const std::filesystem::path& folder);

/// The scene mesh of a ScanNet-layout folder, as its reader finds it: <folder name>_vh_clean_2.ply,
/// else the only *_vh_clean_2.ply there; empty when there is none. InputError naming the folder
/// when several are present and none is named after it.
std::filesystem::path scanNetSceneMesh(const std::filesystem::path& folder);

/// The reader names in auto-detection order.
const std::vector<std::string>& datasetFormats();

/// Back-projects every frame's depth and averages points and colours per voxel. Frames with a
/// non-finite pose are skipped; points are ordered by voxel (deterministic for any thread count).
PointCloud fuseDepthFrames(const Dataset& dataset, double voxel, double max_depth = 0.0,
                           Progress* progress = nullptr);

}  // namespace og
