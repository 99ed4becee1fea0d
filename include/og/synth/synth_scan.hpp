#pragma once
// Whole labelled scans without a camera: a generated scene or a labelled cloud, rendered along a
// planned trajectory and written in the scan layout (docs/synth.md).
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "og/core/camera.hpp"
#include "og/core/config.hpp"
#include "og/synth/depth_noise.hpp"
#include "og/synth/free_space.hpp"
#include "og/synth/labelled_cloud.hpp"
#include "og/synth/render.hpp"
#include "og/synth/scene_generator.hpp"
#include "og/synth/trajectory.hpp"

namespace og {

class Progress;

/// Image size and intrinsics. fx…cy are for 640×480 (ScanNet-like depth camera) and are scaled
/// to width × height.
struct CameraConfig {
  int width = 640, height = 480;
  double fx = 577.59, fy = 577.59, cx = 319.5, cy = 239.5;

  template <class V>
  void fields(V& v) {
    v("width", width);
    v("height", height);
    v("fx", fx);
    v("fy", fy);
    v("cx", cx);
    v("cy", cy);
  }
  void validate() const {
    configCheck(width >= 8 && height >= 8 && width <= 8192 && height <= 8192, "camera size must be in [8, 8192]");
    configCheck(fx > 0 && fy > 0, "camera focal lengths must be > 0");
  }
  /// K at width × height.
  Intrinsics intrinsics() const;
};

/// `octree-graph synth`: scene, camera, trajectory and sensor settings.
struct SynthScanConfig {
  SceneConfig scene;
  CameraConfig camera;
  TrajectoryConfig trajectory;
  DepthNoiseConfig noise;
  FreeSpaceConfig free_space;
  double cloud_spacing = 0.02;  ///< scene-cloud sample spacing, m
  int max_frames = 0;           ///< frames to write, spread over the trajectory (0 = all)
  int jpeg_quality = 95;
  bool write_mesh = true;       ///< gt/mesh.ply: triangles with a per-vertex "instance"
  /// Keep only scene-cloud points that some frame sees (within observed_tolerance of the
  /// rendered depth), as in a real reconstruction; false keeps every sampled surface point.
  bool observed_only = true;
  double observed_tolerance = 0.03;  ///< m

  template <class V>
  void fields(V& v) {
    v("scene", scene);
    v("camera", camera);
    v("trajectory", trajectory);
    v("noise", noise);
    v("free_space", free_space);
    v("cloud_spacing", cloud_spacing);
    v("max_frames", max_frames);
    v("jpeg_quality", jpeg_quality);
    v("write_mesh", write_mesh);
    v("observed_only", observed_only);
    v("observed_tolerance", observed_tolerance);
  }
  void validate() const;
};

/// `octree-graph render-cloud`: camera, trajectory and splatting settings.
struct CloudScanConfig {
  CameraConfig camera;
  TrajectoryConfig trajectory;
  SplatConfig splat;
  DepthNoiseConfig noise;
  FreeSpaceConfig free_space;
  std::uint64_t seed = 0;
  int max_frames = 0;
  int jpeg_quality = 95;
  /// Keep only input points that some frame sees (within observed_tolerance of the splatted
  /// depth): the scan's cloud and ground truth then hold what its frames can show.
  bool observed_only = true;
  double observed_tolerance = 0.05;  ///< m

  template <class V>
  void fields(V& v) {
    v("camera", camera);
    v("trajectory", trajectory);
    v("splat", splat);
    v("noise", noise);
    v("free_space", free_space);
    v("seed", seed);
    v("max_frames", max_frames);
    v("jpeg_quality", jpeg_quality);
    v("observed_only", observed_only);
    v("observed_tolerance", observed_tolerance);
  }
  void validate() const;
};

/// What a scan holds and how long it took.
struct ScanSummary {
  std::string scene;
  std::size_t rooms = 0;
  std::size_t objects = 0;    ///< annotated instances that are not wall, floor or ceiling
  std::size_t instances = 0;  ///< all annotated instances
  std::map<std::string, std::size_t> objects_per_class;
  std::size_t frames = 0, vertices = 0;
  std::size_t covered = 0;        ///< instances with ≥ coverage_pixels pixels in some frame
  std::vector<std::string> unseen;  ///< "label id" of the other instances
  double coverage_pixels = 100;   ///< at 640×480, scaled with the image area
  double seconds = 0;
  std::map<std::string, double> stage_seconds;

  nlohmann::json toJson() const;
  /// A few human-readable lines.
  std::string text() const;
};

/// Generates the scene, renders it and writes the scan into `folder` (which must exist and be
/// empty) with file prefix `scene`. Frames render in parallel (OpenMP).
ScanSummary writeSynthScan(const SynthScanConfig& config, const std::filesystem::path& folder,
                           const std::string& scene, Progress* progress = nullptr);

/// Renders a labelled cloud by point splatting along a loop through its free floor and writes
/// the scan (scene cloud = the input points, ground truth = its labels) into `folder`.
ScanSummary writeCloudScan(const LabelledCloud& cloud, const CloudScanConfig& config,
                           const std::filesystem::path& folder, const std::string& scene,
                           Progress* progress = nullptr);

}  // namespace og
