#include "og/mapping/mapping.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <memory>
#include <mutex>

#include "og/core/error.hpp"
#include "og/core/ordered_pipeline.hpp"
#include "og/core/progress.hpp"
#include "og/mapping/ifa.hpp"
#include "stage_seconds.hpp"

namespace og {
namespace {

using mapping_detail::Clock;
using mapping_detail::since;
using mapping_detail::ThreadSeconds;

std::string frameName(const Frame& f) {
  return "frame " + (f.id.empty() ? std::to_string(f.index) : f.id);
}

std::vector<float> unitRow(const FeatureMatrix& m, std::size_t row) {
  if (m.empty()) return {};
  std::vector<float> v(m.row(row).begin(), m.row(row).end());
  normalize(v);
  return v;
}

// The detections must describe this frame.
void checkDetectionShapes(const Frame& frame, const FrameDetections& d) {
  const std::string where = frameName(frame);
  const std::size_t m = d.size();
  for (std::size_t i = 0; i < m; ++i)
    if (d.masks[i].width() != frame.depth.width() || d.masks[i].height() != frame.depth.height())
      throw InputError(where + ": mask " + std::to_string(i) + " is " +
                       std::to_string(d.masks[i].width()) + "×" +
                       std::to_string(d.masks[i].height()) + ", the frame is " +
                       std::to_string(frame.depth.width()) + "×" +
                       std::to_string(frame.depth.height()));
  if (!d.scores.empty() && d.scores.size() != m)
    throw InputError(where + ": " + std::to_string(d.scores.size()) + " scores for " +
                     std::to_string(m) + " masks");
  if (!d.features.empty() && d.features.rows() != m)
    throw InputError(where + ": " + std::to_string(d.features.rows()) + " feature rows for " +
                     std::to_string(m) + " masks");
  if (!d.captions.empty() && d.captions.size() != m)
    throw InputError(where + ": " + std::to_string(d.captions.size()) + " captions for " +
                     std::to_string(m) + " masks");
  if (!d.caption_features.empty() && d.caption_features.rows() != m)
    throw InputError(where + ": " + std::to_string(d.caption_features.rows()) +
                     " caption feature rows for " + std::to_string(m) + " masks");
}

// Feature dimensions stay the same across frames.
void checkDetectionDims(const Frame& frame, const FrameDetections& d, std::size_t& dim,
                        std::size_t& caption_dim) {
  const std::string where = frameName(frame);
  const std::size_t m = d.size();
  if (m == 0) return;
  const std::size_t fd = d.features.empty() ? 0 : d.features.dim();
  if (dim == SIZE_MAX) dim = fd;
  if (fd != dim)
    throw InputError(where + ": features have dimension " + std::to_string(fd) +
                     ", earlier frames " + std::to_string(dim));
  if (!d.caption_features.empty()) {
    if (caption_dim == SIZE_MAX) caption_dim = d.caption_features.dim();
    if (d.caption_features.dim() != caption_dim)
      throw InputError(where + ": caption features have dimension " +
                       std::to_string(d.caption_features.dim()) + ", earlier frames " +
                       std::to_string(caption_dim));
  }
}

void checkFrameGeometry(const Frame& f) {
  if (f.depth.empty()) throw InputError(frameName(f) + ": no depth image");
  if (!(f.K.fx > 0 && f.K.fy > 0 && std::isfinite(f.K.fx) && std::isfinite(f.K.fy) &&
        std::isfinite(f.K.cx) && std::isfinite(f.K.cy)))
    throw InputError(frameName(f) + ": intrinsics are not valid");
}

void checkScene(const PointCloud& scene) {
  for (const auto& p : scene.positions)
    if (!p.allFinite()) throw InputError("scene cloud: a vertex is not finite");
}

// One clusterer per distinct eps.
class Clusterers {
 public:
  Clusterers(std::span<const Eigen::Vector3f> points, std::size_t max_bytes,
             double max_neighbours)
      : points_(points), max_bytes_(max_bytes), max_neighbours_(max_neighbours) {}
  const SceneClusterer& get(double eps) {
    auto& c = map_[eps];
    if (!c) c = std::make_unique<SceneClusterer>(points_, eps, max_bytes_, max_neighbours_);
    return *c;
  }
  std::size_t bytes() const {
    std::size_t b = 0;
    for (const auto& [eps, c] : map_) b += c->graphBytes();
    return b;
  }

 private:
  std::span<const Eigen::Vector3f> points_;
  std::size_t max_bytes_;
  double max_neighbours_;
  std::map<double, std::unique_ptr<SceneClusterer>> map_;
};

nlohmann::json loopJson(const MergeLoopReport& r) {
  return {{"merged_per_iteration", r.merged},
          {"iterations", r.merged.size()},
          {"instances_after", r.instances_after}};
}

}  // namespace

nlohmann::json MappingReport::toJson() const {
  nlohmann::json heavy = nlohmann::json::array();
  for (const auto& h : heavy_merges)
    heavy.push_back({{"frame", h.frame},
                     {"instances_before", h.instances_before},
                     {"after_cleanup", h.after_cleanup},
                     {"exclusive_dropped", h.exclusive_dropped},
                     {"undersegment_deleted", h.undersegment_deleted},
                     {"centred_set", h.centred_set},
                     {"rest_set", h.rest_set},
                     {"loop_centred", loopJson(h.loop_centred)},
                     {"loop_rest", loopJson(h.loop_rest)},
                     {"loop_all", loopJson(h.loop_all)},
                     {"instances_after", h.instances_after}});
  return {
      {"seconds",
       {{"index", seconds.index},
        {"load", seconds.load},
        {"lift", seconds.lift},
        {"merge", seconds.merge},
        {"lift_merge", seconds.lift_merge},
        {"post", seconds.post},
        {"ifa_load", seconds.ifa_load},
        {"ifa_views", seconds.ifa_views},
        {"ifa_features", seconds.ifa_features},
        {"total", seconds.total}}},
      {"vertices", vertices},
      {"frames",
       {{"total", frames},
        {"bad_pose", frames_bad_pose},
        {"without_masks", frames_without_masks},
        {"without_segments", frames_without_segments}}},
      {"masks",
       {{"seen", lift.masks},
        {"low_score", lift.low_score},
        {"border", lift.border},
        {"small", lift.small},
        {"denoised", lift.denoised}}},
      {"segments", lift.segments},
      {"light_merge",
       {{"merged", light_merged}, {"created", light_created}, {"bridging", light_bridging}}},
      {"group_interval", group_interval},
      {"heavy_merges", heavy},
      {"instances",
       {{"before_post", instances_before_post},
        {"after_post", instances_after_post},
        {"without_views", instances_without_views},
        {"final", instances}}},
      {"views", {{"total", views}, {"extracted", views_extracted}, {"stored", views_stored}}},
      {"visibility_cache", {{"frames", visibility_frames}, {"bytes", visibility_bytes}}},
      {"surface_merge",
       {{"surfaces", surfaces.surfaces},
        {"floor_pieces", surfaces.floor_pieces},
        {"floor_merges", surfaces.floor_merges},
        {"contact_merges", surfaces.contact_merges},
        {"walled_off", surfaces.walled_off},
        {"merged", surfaces.merged},
        {"peeled", surfaces.peeled},
        {"peeled_from", surfaces.peeled_from}}},
      {"neighbour_graph_bytes", neighbour_graph_bytes},
      {"warnings", warnings},
  };
}

MergedScan mergeScan(const FrameSequence& frames, const PointCloud& scene,
                     PerceptionSource& perception, const MappingConfig& config,
                     Progress* progress, MappingReport* report) {
  config.validate();
  MappingReport local;
  MappingReport& rep = report ? *report : local;
  const auto t_start = Clock::now();
  checkScene(scene);
  MergedScan out;
  out.vertex_count = scene.size();
  const std::size_t n_frames = frames.frameCount();
  out.frame_ids.resize(n_frames);
  rep.vertices = scene.size();
  rep.frames = n_frames;
  if (scene.empty()) {
    rep.warnings.push_back("scene cloud is empty: no instances");
    out.visible_count.clear();
    return out;
  }

  const LiftConfig& lc = config.lift;
  const CgsmConfig& cc = config.cgsm;
  auto t = Clock::now();
  Clusterers clusterers(scene.positions,
                        static_cast<std::size_t>(cc.neighbour_graph_max_mb * 1024.0 * 1024.0),
                        cc.neighbour_graph_max_neighbours);
  const SceneClusterer* lift_clusterer = lc.denoise ? &clusterers.get(lc.denoise_eps) : nullptr;
  const SceneClusterer& denoise = clusterers.get(cc.denoise_eps);
  const SceneClusterer& component =
      cc.final_largest_component ? clusterers.get(cc.component_eps) : denoise;
  rep.neighbour_graph_bytes = clusterers.bytes();
  const VertexRuns runs(scene.positions);
  rep.seconds.index += since(t);
  Cgsm cgsm(scene.size(), cc, denoise, component, n_frames);
  if (config.ifa.enabled)
    out.visibility = VisibilityStore(
        static_cast<std::size_t>(config.ifa.visibility_cache_mb * 1024.0 * 1024.0));
  const std::size_t interval = groupInterval(n_frames, cc);
  rep.group_interval = interval;
  std::size_t dim = SIZE_MAX, caption_dim = SIZE_MAX;
  if (progress) progress->begin("lift+merge", n_frames);
  // Frames are read, perceived and lifted ahead on the worker threads (a bounded window) and
  // merged strictly in order, so results equal a serial loop's for any thread count.
  struct Work {
    Frame frame;
    FrameDetections det;
    bool usable = false;
    MaskSelection sel;
    FrameVisibility vis;
    std::vector<LiftedSegment> segs;
    LiftStats stats;
  };
  const FrameParts parts = perception.needsColor() ? FrameParts::all() : FrameParts::depthOnly();
  PipelineOptions po;
  po.parallel_read = frames.concurrentReads() && perception.concurrentDetect();
  // A source that is not thread-safe (a model) runs on one pipeline thread, outside any active
  // parallel region, so that its own threads (libtorch's OpenMP) and lifting's inner parallel
  // loops keep every core.
  if (!perception.concurrentDetect()) po.threads = 1;
  ThreadSeconds load_seconds, lift_seconds;
  t = Clock::now();
  orderedPipeline<Work>(
      n_frames, po,
      [&](std::size_t idx) {
        const auto t0 = Clock::now();
        Work w;
        w.frame = frames.frame(idx, parts);
        if (w.frame.pose.isFinite()) {
          checkFrameGeometry(w.frame);
          w.det = perception.detect(w.frame);
          w.usable = true;
        }
        load_seconds.add(t0);
        return w;
      },
      [&](std::size_t, Work& w) {
        if (!w.usable) return;
        const auto t0 = Clock::now();
        checkDetectionShapes(w.frame, w.det);
        w.sel = selectMasks(w.det, lc, &w.stats);
        if (!w.sel.masks.empty()) {
          w.vis = projectVisible(scene.positions, runs, w.frame.pose, w.frame.K, w.frame.depth,
                                 lc.depth_tolerance);
          w.segs = liftSelected(w.det, w.sel, w.vis, lc, lift_clusterer, &w.stats);
        }
        // Only ids, features and the lifted vertices go on to the merge.
        w.det.masks = {};
        w.frame.depth = {};
        w.frame.color = {};
        lift_seconds.add(t0);
      },
      [&](std::size_t idx, Work& w) {
        const auto t0 = Clock::now();
        out.frame_ids[idx] = w.frame.id;
        if (progress) progress->advance();
        if (!w.usable) {
          ++rep.frames_bad_pose;
          rep.warnings.push_back(frameName(w.frame) + ": pose is not finite; frame skipped");
          return;
        }
        checkDetectionDims(w.frame, w.det, dim, caption_dim);
        rep.lift.masks += w.stats.masks;
        rep.lift.low_score += w.stats.low_score;
        rep.lift.border += w.stats.border;
        rep.lift.small += w.stats.small;
        rep.lift.denoised += w.stats.denoised;
        rep.lift.segments += w.stats.segments;
        if (w.sel.masks.empty()) {
          ++rep.frames_without_masks;
        } else {
          cgsm.observe(w.vis.vertices, static_cast<std::uint32_t>(idx));
          if (w.segs.empty())
            ++rep.frames_without_segments;
          else
            out.visibility.add(static_cast<std::uint32_t>(idx), w.vis);
        }
        if (!w.segs.empty()) {
          std::vector<Instance> instances;
          instances.reserve(w.segs.size());
          for (auto& sg : w.segs) {
            DetectionRecord rec;
            rec.frame = static_cast<std::uint32_t>(idx);
            rec.mask = sg.mask;
            rec.feature = unitRow(w.det.features, sg.mask);
            if (!w.det.captions.empty()) rec.caption = w.det.captions[sg.mask];
            rec.caption_feature = unitRow(w.det.caption_features, sg.mask);
            instances.push_back(makeSegment(std::move(sg.vertices), rec.feature,
                                            static_cast<std::uint32_t>(idx), sg.centred,
                                            static_cast<std::uint32_t>(out.detections.size())));
            out.detections.push_back(std::move(rec));
          }
          const LightMergeStats ls = cgsm.lightMerge(std::move(instances), w.vis.vertices);
          rep.light_merged += ls.merged;
          rep.light_created += ls.created;
          rep.light_bridging += ls.bridging;
        }
        if (isGroupBoundary(idx, n_frames, interval) &&
            (!w.segs.empty() || cc.merge_on_empty_frames))
          rep.heavy_merges.push_back(cgsm.heavyMerge(idx));
        rep.seconds.merge += since(t0);
      });
  rep.seconds.load += load_seconds.total();
  rep.seconds.lift += lift_seconds.total();
  rep.seconds.lift_merge += since(t);
  if (progress) progress->finish();

  t = Clock::now();
  rep.instances_before_post = cgsm.finish();
  rep.instances_after_post = cgsm.instances().size();
  out.visible_count.assign(cgsm.visibleCount().begin(), cgsm.visibleCount().end());
  out.instances = cgsm.takeInstances();
  if (config.surfaces.enabled) {
    rep.surfaces = mergeSurfaces(out.instances, scene.positions, estimateFloorHeight(scene.positions),
                                 config.surfaces);
    rep.instances_after_post = out.instances.size();
  }
  rep.seconds.post += since(t);
  rep.seconds.total += since(t_start);
  return out;
}

InstanceMap buildInstanceMap(const FrameSequence& frames, const PointCloud& scene,
                             PerceptionSource& perception, const MappingConfig& config,
                             Progress* progress, MappingReport* report) {
  MergedScan merged = mergeScan(frames, scene, perception, config, progress, report);
  return aggregateInstances(std::move(merged), frames, scene, perception, config, progress,
                            report);
}

InstanceMap buildInstanceMap(const Dataset& dataset, PerceptionSource& perception,
                             const MappingConfig& config, Progress* progress,
                             MappingReport* report) {
  const DatasetFrames frames(dataset);
  return buildInstanceMap(frames, dataset.sceneCloud(progress), perception, config, progress,
                          report);
}

}  // namespace og
