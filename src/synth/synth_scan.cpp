#include "og/synth/synth_scan.hpp"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <exception>
#include <mutex>

#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/io/ply.hpp"
#include "og/synth/mesh.hpp"
#include "og/synth/rng.hpp"
#include "og/synth/scan_writer.hpp"

namespace fs = std::filesystem;

namespace og {

Intrinsics CameraConfig::intrinsics() const {
  Intrinsics K{fx, fy, cx, cy, 640, 480};
  return (width == 640 && height == 480) ? K : K.scaledTo(width, height);
}

void SynthScanConfig::validate() const {
  validateConfig(scene);
  validateConfig(camera);
  validateConfig(trajectory);
  validateConfig(noise);
  validateConfig(free_space);
  configCheck(cloud_spacing >= 0.005 && cloud_spacing <= 0.2, "cloud_spacing must be in [0.005, 0.2] m");
  configCheck(max_frames >= 0, "max_frames must be >= 0");
  configCheck(jpeg_quality >= 1 && jpeg_quality <= 100, "jpeg_quality must be in [1, 100]");
  configCheck(observed_tolerance > 0 && observed_tolerance <= 0.5,
              "observed_tolerance must be in (0, 0.5] m");
}

void CloudScanConfig::validate() const {
  validateConfig(camera);
  validateConfig(trajectory);
  validateConfig(splat);
  validateConfig(noise);
  validateConfig(free_space);
  configCheck(max_frames >= 0, "max_frames must be >= 0");
  configCheck(jpeg_quality >= 1 && jpeg_quality <= 100, "jpeg_quality must be in [1, 100]");
}

nlohmann::json ScanSummary::toJson() const {
  return {{"scene", scene},         {"rooms", rooms},         {"objects", objects},
          {"instances", instances}, {"objects_per_class", objects_per_class},
          {"frames", frames},       {"vertices", vertices},   {"covered_instances", covered}, {"unseen", unseen},
          {"coverage_pixels", coverage_pixels}, {"seconds", seconds}, {"stage_seconds", stage_seconds}};
}

std::string ScanSummary::text() const {
  std::string s = fmt::format("scene {}: {} room(s), {} objects ({} instances with structure), {} frames, {} vertices\n",
                              scene, rooms, objects, instances, frames, vertices);
  std::string classes;
  for (const auto& [name, n] : objects_per_class) classes += fmt::format("{}{} {}", classes.empty() ? "" : ", ", name, n);
  s += "objects per class: " + classes + "\n";
  std::string missing;
  for (const auto& u : unseen) missing += (missing.empty() ? "; not: " : ", ") + u;
  s += fmt::format("instances seen with >= {:.0f} px in some frame: {}/{} ({:.1f} %){}\n", coverage_pixels, covered, instances,
                   instances ? 100.0 * static_cast<double>(covered) / static_cast<double>(instances) : 0.0, missing);
  std::string stages;
  for (const auto& [name, sec] : stage_seconds) stages += fmt::format("{}{} {:.2f} s", stages.empty() ? "" : ", ", name, sec);
  s += fmt::format("time {:.2f} s ({})\n", seconds, stages);
  return s;
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Renders and writes the frames in parallel; returns the max per-instance pixel count.
/// Called with every rendered view before depth noise (may be empty).
using ViewObserver = std::function<void(const RenderedView&, const Pose&)>;

template <class Render>
std::vector<std::size_t> renderFrames(const fs::path& folder, const std::vector<Pose>& poses, std::size_t instances,
                                      const Intrinsics& K, const DepthNoiseConfig& noise, std::uint64_t seed,
                                      int jpeg_quality, Progress* progress, Render&& render,
                                      const ViewObserver& observe = {}) {
  std::vector<std::size_t> best(instances + 1, 0);
  std::mutex mutex;
  std::exception_ptr error;
  if (progress) progress->begin("render", poses.size());
  const long n = static_cast<long>(poses.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (long f = 0; f < n; ++f) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (error) continue;
    }
    try {
      RenderedView view = render(poses[static_cast<std::size_t>(f)]);
      if (observe) observe(view, poses[static_cast<std::size_t>(f)]);
      applyDepthNoise(view.depth, K, noise, deriveSeed(seed, static_cast<std::uint64_t>(f)));
      writeScanFrame(folder, static_cast<std::size_t>(f), view, poses[static_cast<std::size_t>(f)], jpeg_quality);
      std::vector<std::size_t> count(instances + 1, 0);
      for (auto id : view.instance.pixels())
        if (id <= instances) ++count[id];
      std::lock_guard<std::mutex> lock(mutex);
      for (std::size_t i = 0; i <= instances; ++i) best[i] = std::max(best[i], count[i]);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
    }
    if (progress) progress->advance();
  }
  if (progress) progress->finish();
  if (error) std::rethrow_exception(error);
  return best;
}

/// Marks the points a view sees: in the image, in front of the camera and within `tolerance` of
/// the rendered depth at their pixel.
void markObserved(const PointCloud& cloud, const RenderedView& view, const Intrinsics& K, const Pose& pose,
                  double tolerance, std::vector<std::atomic<std::uint8_t>>& observed) {
  const Pose to_camera = pose.inverse();
  const Eigen::Matrix3f R = to_camera.rotation().cast<float>();
  const Eigen::Vector3f t = to_camera.translation().cast<float>();
  const int w = view.depth.width(), h = view.depth.height();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (observed[i].load(std::memory_order_relaxed)) continue;
    const Eigen::Vector3f p = R * cloud.positions[i] + t;
    if (p.z() <= 0) continue;
    const int u = static_cast<int>(std::lround(K.fx * p.x() / p.z() + K.cx));
    const int v = static_cast<int>(std::lround(K.fy * p.y() / p.z() + K.cy));
    if (u < 0 || v < 0 || u >= w || v >= h) continue;
    const float d = view.depth(u, v);
    if (d > 0 && std::abs(p.z() - d) < tolerance) observed[i].store(1, std::memory_order_relaxed);
  }
}

/// The points with a set flag, labels kept.
LabelledCloud keepObserved(const LabelledCloud& cloud, const std::vector<std::atomic<std::uint8_t>>& observed) {
  LabelledCloud out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (!observed[i].load(std::memory_order_relaxed)) continue;
    out.cloud.positions.push_back(cloud.cloud.positions[i]);
    if (!cloud.cloud.colors.empty()) out.cloud.colors.push_back(cloud.cloud.colors[i]);
    if (!cloud.cloud.normals.empty()) out.cloud.normals.push_back(cloud.cloud.normals[i]);
    out.instance.push_back(cloud.instance[i]);
    out.class_id.push_back(cloud.class_id[i]);
  }
  return out;
}

void fillSummary(ScanSummary& s, const std::vector<ScanObjectInfo>& objects, const std::vector<std::size_t>& best,
                 const CameraConfig& cam) {
  s.instances = objects.size();
  s.coverage_pixels = 100.0 * cam.width * cam.height / (640.0 * 480.0);
  for (const auto& o : objects) {
    if (o.id < best.size() && static_cast<double>(best[o.id]) >= s.coverage_pixels) ++s.covered;
    else s.unseen.push_back(fmt::format("{} {}", o.label, o.id));
    if (o.label == "wall" || o.label == "floor" || o.label == "ceiling") continue;
    ++s.objects;
    ++s.objects_per_class[o.label];
  }
}

}  // namespace

ScanSummary writeSynthScan(const SynthScanConfig& config, const fs::path& folder, const std::string& scene_name,
                           Progress* progress) {
  validateConfig(config);
  const auto t0 = Clock::now();
  ScanSummary summary;
  summary.scene = scene_name;

  auto t = Clock::now();
  const Scene scene = generateScene(config.scene);
  summary.stage_seconds["generate"] = since(t);
  summary.rooms = scene.rooms.size();

  t = Clock::now();
  const RenderMesh mesh = sceneMesh(scene);
  LabelledCloud cloud = sampleSceneSurface(scene, config.cloud_spacing);
  ScanGroundTruth gt;
  gt.scene = scene_name;
  gt.free_space = sceneFreeSpace(scene, config.free_space);
  gt.free_volume = sceneFreeVolume(scene, config.free_space);
  const Intrinsics K = config.camera.intrinsics();
  writeScanIntrinsics(folder, K);
  if (config.write_mesh) {
    fs::create_directories(folder / "gt");
    writePly(folder / "gt" / "mesh.ply", toPly(mesh));
  }
  summary.stage_seconds["ground truth"] = since(t);

  t = Clock::now();
  std::vector<TrajectoryRegion> regions;
  for (const auto& r : scene.rooms) regions.push_back({r.min.cast<double>(), r.max.cast<double>()});
  std::vector<Pose> all = planTrajectory(gt.free_space, regions, config.trajectory, config.scene.seed);
  std::vector<Pose> poses;
  for (auto i : evenSubset(all.size(), static_cast<std::size_t>(config.max_frames))) poses.push_back(all[i]);
  if (poses.empty()) throw InputError("no camera trajectory: the scene has no free floor");

  std::vector<std::atomic<std::uint8_t>> observed(config.observed_only ? cloud.size() : 0);
  ViewObserver observe;
  if (config.observed_only)
    observe = [&](const RenderedView& view, const Pose& pose) {
      markObserved(cloud.cloud, view, K, pose, config.observed_tolerance, observed);
    };
  const auto best = renderFrames(folder, poses, scene.objects.size(), K, config.noise, config.scene.seed, config.jpeg_quality,
                                 progress, [&](const Pose& pose) { return rasterize(mesh, K, pose); }, observe);
  summary.stage_seconds["render"] = since(t);
  summary.frames = poses.size();

  t = Clock::now();
  if (config.observed_only) cloud = keepObserved(cloud, observed);
  summary.vertices = cloud.size();
  std::vector<std::size_t> vertex_count(scene.objects.size() + 1, 0);
  for (auto id : cloud.instance) ++vertex_count[id];
  for (const auto& o : scene.objects)
    gt.objects.push_back({o.id, o.label, o.class_id, o.bounds(), o.supported_by, o.room, vertex_count[o.id]});
  for (const auto& r : scene.rooms)
    gt.rooms.push_back({r.id, r.type, Box3f(Eigen::Vector3f(r.min.x(), r.min.y(), 0.0f), Eigen::Vector3f(r.max.x(), r.max.y(), r.height))});
  gt.source = {{"generator", "octree-graph synth"}, {"config", toJson(config)}, {"scene_name", scene.name}};
  writeScanGroundTruth(folder, gt, cloud);
  summary.stage_seconds["ground truth"] += since(t);
  fillSummary(summary, gt.objects, best, config.camera);
  summary.seconds = since(t0);
  return summary;
}

ScanSummary writeCloudScan(const LabelledCloud& input, const CloudScanConfig& config, const fs::path& folder,
                           const std::string& scene_name, Progress* progress) {
  validateConfig(config);
  const auto t0 = Clock::now();
  ScanSummary summary;
  summary.scene = scene_name;
  summary.rooms = 1;
  if (input.size() == 0) throw InputError("the cloud has no points");

  auto t = Clock::now();
  ScanGroundTruth gt;
  gt.scene = scene_name;
  gt.free_space = cloudFreeSpace(input, config.free_space);
  if (gt.free_space.freeCount() == 0) throw InputError("no free floor found in the cloud (is class 3 = floor labelled?)");
  gt.free_volume = cloudFreeVolume(input, gt.free_space.floor_z, config.free_space);
  const Intrinsics K = config.camera.intrinsics();
  writeScanIntrinsics(folder, K);
  summary.stage_seconds["ground truth"] = since(t);

  t = Clock::now();
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int y = 0; y < gt.free_space.height; ++y)
    for (int x = 0; x < gt.free_space.width; ++x)
      if (gt.free_space.free(x, y)) {
        lo = lo.cwiseMin(gt.free_space.center(x, y));
        hi = hi.cwiseMax(gt.free_space.center(x, y));
      }
  std::vector<Pose> all = planTrajectory(gt.free_space, {{lo, hi}}, config.trajectory, config.seed);
  const std::vector<float> radii = splatRadii(input.cloud, config.splat);
  std::vector<Pose> poses;
  for (auto i : evenSubset(all.size(), static_cast<std::size_t>(config.max_frames))) poses.push_back(all[i]);
  if (poses.empty()) throw InputError("no camera trajectory through the cloud's free floor");
  const std::size_t instances = objectsFromCloud(input).size();
  std::vector<std::atomic<std::uint8_t>> observed(config.observed_only ? input.size() : 0);
  ViewObserver observe;
  if (config.observed_only)
    observe = [&](const RenderedView& view, const Pose& pose) {
      markObserved(input.cloud, view, K, pose, config.observed_tolerance, observed);
    };
  const auto best = renderFrames(folder, poses, instances, K, config.noise, config.seed, config.jpeg_quality, progress,
                                 [&](const Pose& pose) { return splatPoints(input, K, pose, config.splat, radii); },
                                 observe);
  summary.stage_seconds["render"] = since(t);
  summary.frames = poses.size();

  t = Clock::now();
  const LabelledCloud cloud = config.observed_only ? keepObserved(input, observed) : input;
  if (cloud.size() == 0) throw InputError("no point of the cloud is seen by any frame");
  summary.vertices = cloud.size();
  gt.objects = objectsFromCloud(input);  // labels and boxes of the whole objects
  for (auto& o : gt.objects) o.vertices = 0;
  for (auto id : cloud.instance)
    if (id) ++gt.objects[id - 1].vertices;  // what the scan holds of them
  gt.rooms.push_back({0, "room", input.cloud.bounds()});
  gt.source = {{"generator", "octree-graph render-cloud"},
               {"config", toJson(config)},
               {"input_points", input.size()},
               {"observed_points", cloud.size()}};
  writeScanGroundTruth(folder, gt, cloud);
  summary.stage_seconds["ground truth"] += since(t);
  fillSummary(summary, gt.objects, best, config.camera);
  summary.seconds = since(t0);
  return summary;
}

}  // namespace og
