#pragma once
// Writes a scan folder in the ScanNet export layout plus ground truth (docs/synth.md).
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "og/core/camera.hpp"
#include "og/core/point_cloud.hpp"
#include "og/core/pose.hpp"
#include "og/synth/free_space.hpp"
#include "og/synth/labelled_cloud.hpp"
#include "og/synth/render.hpp"

namespace og {

/// One annotated instance of a scan.
struct ScanObjectInfo {
  std::uint32_t id = 0;  ///< instance id = objectId + 1
  std::string label;     ///< ScanNet200 class name
  std::uint32_t class_id = 0;
  Box3f bbox;
  std::uint32_t supported_by = 0;  ///< 0 = none or unknown
  int room = 0;
  std::size_t vertices = 0;  ///< scene-cloud vertices of the instance
};

/// A room of a scan (its floor rectangle and height).
struct ScanRoomInfo {
  int id = 0;
  std::string type;
  Box3f bounds;
};

/// Ground truth of a scan. objects[i].id == i + 1.
struct ScanGroundTruth {
  std::string scene;  ///< file name prefix, e.g. "synth_small_s1"
  std::vector<ScanObjectInfo> objects;
  std::vector<ScanRoomInfo> rooms;
  FloorGrid free_space;
  FreeVolume free_volume;  ///< for a flying agent; not written when empty
  nlohmann::json source;  ///< how the scan was made (stored in gt/objects.json)
};

/// Objects of a labelled cloud: one per instance id 1..K (ids must be 1..K), label = the most
/// frequent class of its points, bbox of its points, no support, room 0.
std::vector<ScanObjectInfo> objectsFromCloud(const LabelledCloud& cloud);

/// Writes <scene>_vh_clean_2.ply (binary, x y z red green blue), the segs/aggregation JSON pair,
/// scannetv2-labels.combined.tsv, gt/objects.json, gt/free_space.json and gt/free_volume.json into
/// `scan`.
void writeScanGroundTruth(const std::filesystem::path& scan, const ScanGroundTruth& gt,
                          const LabelledCloud& cloud);

/// intrinsic/intrinsic_depth.txt and intrinsic_color.txt (4×4, K top-left).
void writeScanIntrinsics(const std::filesystem::path& scan, const Intrinsics& K);

/// color/<i>.jpg, depth/<i>.png (uint16 mm), instance/<i>.png (uint16), pose/<i>.txt.
/// The folders must exist (writeScanIntrinsics creates them). Thread-safe for distinct i.
void writeScanFrame(const std::filesystem::path& scan, std::size_t index, const RenderedView& view,
                    const Pose& pose, int jpeg_quality = 95);

/// "r00 r01 r02 r03\n…" with 9 significant digits.
std::string matrixText(const Eigen::Matrix4d& m);

}  // namespace og
