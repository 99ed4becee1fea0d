#pragma once
// What a scan saw at floor level: a planar grid of observed floor, ground the camera travelled
// over, and observed obstacles, stored with the Octree-Graph so that ground planning depends
// neither on which instances the merge made of the floor nor on which objects it missed
// (docs/planning.md#free-space).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "og/core/config.hpp"
#include "og/core/image.hpp"
#include "og/core/camera.hpp"
#include "og/core/point_cloud.hpp"
#include "og/core/pose.hpp"

namespace og {

/// A cell's state.
enum class FloorCell : std::uint8_t {
  Unknown = 0,    ///< nothing seen there
  Observed = 1,   ///< scene points or depth pixels lie on the floor there, no point in the band
  Traversed = 2,  ///< the camera passed over it (the scan was carried there), no obstacle seen
  Occupied = 3,   ///< scene points lie in the obstacle band above it
};

/// Row-major planar grid over the scan's footprint at the floor height.
struct FloorLayer {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< xy corner of cell (0, 0)
  double resolution = 0.05;                          ///< cell size, metres
  int width = 0, height = 0;
  double floor_z = 0.0;  ///< the floor height the layer was made at
  std::vector<FloorCell> cells;  ///< width · height

  bool empty() const noexcept { return cells.empty(); }
  /// The cell containing world point (x, y), or nullopt outside the layer.
  std::optional<std::size_t> cellAt(double x, double y) const;
  FloorCell at(int x, int y) const { return cells[static_cast<std::size_t>(y) * width + x]; }
  std::size_t count(FloorCell state) const;
  friend bool operator==(const FloorLayer&, const FloorLayer&) = default;
};

/// How the layer is made.
struct FloorLayerConfig {
  bool enabled = true;
  double resolution = 0.05;  ///< cell size, metres (the planner's default)
  std::optional<double> floor_z;  ///< default: estimateFloorHeight of the scene cloud
  double below = 0.10;  ///< floor points lie up to this below floor_z, metres
  double above = 0.05;  ///< … and below floor_z + this (the planner's min_height)
  /// Points from floor_z + above up to floor_z + max_height are obstacles (the planner's band).
  double max_height = 1.9;
  double camera_radius = 0.20;  ///< ground within this of a camera's footprint is traversed
  /// Cameras this far above the floor count as carried over the ground there (hand-held or
  /// robot-mounted); higher ones (a drone) do not.
  double max_camera_height = 2.2;
  /// Depth pixels landing on the floor (within [floor_z − below, floor_z + above)) make Unknown
  /// and Traversed cells Observed: a decimated mesh holds few vertices on flat floor, but the
  /// sensor saw it there.
  bool depth_floor = true;
  int depth_frame_step = 4;     ///< … from every this many (strided) frames
  int depth_pixel_step = 4;     ///< … every this many pixels in x and y
  double depth_max_range = 4.0;  ///< depth beyond this (metres) is not used

  template <class V>
  void fields(V& v) {
    v("enabled", enabled);
    v("resolution", resolution);
    v("floor_z", floor_z);
    v("below", below);
    v("above", above);
    v("max_height", max_height);
    v("camera_radius", camera_radius);
    v("max_camera_height", max_camera_height);
    v("depth_floor", depth_floor);
    v("depth_frame_step", depth_frame_step);
    v("depth_pixel_step", depth_pixel_step);
    v("depth_max_range", depth_max_range);
  }
  void validate() const;
};

/// The layer of a scan: cells holding scene points in [floor_z + above, floor_z + max_height]
/// are Occupied; otherwise cells holding points within [floor_z − below, floor_z + above) are
/// Observed; otherwise cells within camera_radius of a camera position (below
/// max_camera_height) are Traversed. The grid spans the cloud's and the cameras' xy bounds. Throws
/// InputError for a cloud without finite points or a layer over 50 million cells.
FloorLayer buildFloorLayer(std::span<const Eigen::Vector3f> points,
                           std::span<const Eigen::Vector3d> camera_positions,
                           const FloorLayerConfig& config = {});

/// Marks the cells where every `depth_pixel_step`-th pixel of one depth frame (metres, 0 = none;
/// `K` its intrinsics, `camera_to_world` its pose) lands within [floor_z − below, floor_z +
/// above) as Observed, unless Occupied (a scene point in the band always wins). Depths beyond
/// `depth_max_range`, points outside the layer and non-finite poses are skipped.
void observeFloorInDepth(FloorLayer& layer, const DepthImage& depth, const Intrinsics& K,
                         const Pose& camera_to_world, const FloorLayerConfig& config = {});

/// A top-down picture of the layer, `scale` × `scale` pixels per cell, north (+y) up: unknown
/// black, observed floor light green, traversed blue, occupied red.
ColorImage floorLayerImage(const FloorLayer& layer, int scale = 4);

}  // namespace og
