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

namespace og {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Seconds summed over the threads of a pipeline.
class ThreadSeconds {
 public:
  void add(Clock::time_point start) {
    const double dt = since(start);
    std::lock_guard g(mutex_);
    total_ += dt;
  }
  double total() const { return total_; }

 private:
  std::mutex mutex_;
  double total_ = 0;
};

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
        {"merged", surfaces.merged}}},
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

namespace {

// The stored features of an instance's detections in one frame.
struct StoredView {
  std::vector<float> visual, caption_feature;
  std::string caption;
};

StoredView storedView(const Instance& inst, std::uint32_t frame,
                      const std::vector<DetectionRecord>& detections) {
  StoredView v;
  std::size_t nv = 0, nc = 0;
  for (std::uint32_t d : inst.detections) {
    const DetectionRecord& r = detections[d];
    if (r.frame != frame) continue;
    if (!r.feature.empty()) {
      if (v.visual.empty()) v.visual.assign(r.feature.size(), 0.0f);
      for (std::size_t k = 0; k < r.feature.size(); ++k) v.visual[k] += r.feature[k];
      ++nv;
    }
    if (!r.caption_feature.empty()) {
      if (v.caption_feature.empty()) v.caption_feature.assign(r.caption_feature.size(), 0.0f);
      for (std::size_t k = 0; k < r.caption_feature.size(); ++k)
        v.caption_feature[k] += r.caption_feature[k];
      ++nc;
    }
    if (v.caption.empty()) v.caption = r.caption;
  }
  if (nv > 1) normalize(v.visual);
  if (nc > 1) normalize(v.caption_feature);
  return v;
}

std::vector<float> meanOf(const std::vector<std::vector<float>>& rows) {
  std::vector<double> acc;
  std::size_t n = 0;
  for (const auto& r : rows) {
    if (r.empty()) continue;
    if (acc.empty()) acc.assign(r.size(), 0.0);
    if (r.size() != acc.size()) throw InputError("IFA: caption features differ in dimension");
    for (std::size_t k = 0; k < r.size(); ++k) acc[k] += r[k];
    ++n;
  }
  std::vector<float> out(acc.size());
  for (std::size_t k = 0; k < acc.size(); ++k) out[k] = static_cast<float>(acc[k] / n);
  return out;
}

}  // namespace

InstanceMap aggregateInstances(MergedScan merged, const FrameSequence& frames,
                               const PointCloud& scene, PerceptionSource& perception,
                               const MappingConfig& config, Progress* progress,
                               MappingReport* report) {
  config.validate();
  MappingReport local;
  MappingReport& rep = report ? *report : local;
  const auto t_start = Clock::now();
  const IfaConfig& ic = config.ifa;
  InstanceMap map;
  map.vertex_count = merged.vertex_count;
  map.frame_ids = merged.frame_ids;
  std::vector<Instance>& inst = merged.instances;
  const std::size_t count = inst.size();

  // Views per instance, ranked and cut.
  std::vector<std::vector<InstanceView>> views(count);
  if (ic.enabled) {
    std::map<std::uint32_t, std::vector<std::uint32_t>> by_frame;
    for (std::size_t i = 0; i < count; ++i)
      for (std::uint32_t f : inst[i].frames) by_frame[f].push_back(static_cast<std::uint32_t>(i));
    if (progress) progress->begin("ifa views", by_frame.size());
    const std::vector<std::pair<std::uint32_t, std::vector<std::uint32_t>>> todo(
        by_frame.begin(), by_frame.end());
    // Frames read (depth only) and projected ahead in parallel, views collected in order.
    struct FrameViews {
      Frame frame;
      std::vector<InstanceView> found;  // one per instance of the frame (visible 0 = none)
    };
    PipelineOptions po;
    po.parallel_read = frames.concurrentReads();
    ThreadSeconds load_seconds, view_seconds;
    orderedPipeline<FrameViews>(
        todo.size(), po,
        [&](std::size_t k) {
          const auto t0 = Clock::now();
          FrameViews fv;
          if (merged.visibility.has(todo[k].first)) return fv;  // seen in the lifting pass
          fv.frame = frames.frame(todo[k].first, FrameParts::depthOnly());
          load_seconds.add(t0);
          return fv;
        },
        [&](std::size_t k, FrameViews& fv) {
          const auto t0 = Clock::now();
          const Frame& frame = fv.frame;
          const auto& ids = todo[k].second;
          fv.found.resize(ids.size());
          const bool stored = merged.visibility.has(todo[k].first);
          if (stored || (frame.pose.isFinite() && !frame.depth.empty()))
            for (std::size_t q = 0; q < ids.size(); ++q) {
              const FrameVisibility vis =
                  stored ? merged.visibility.restrict(todo[k].first, inst[ids[q]].vertices)
                         : projectVisible(scene.positions, inst[ids[q]].vertices, frame.pose,
                                          frame.K, frame.depth, config.lift.depth_tolerance);
              if (vis.size() == 0) continue;
              std::vector<Eigen::Vector2i> px;
              px.reserve(vis.size());
              const auto w = static_cast<std::uint32_t>(vis.width);
              for (std::uint32_t p : vis.pixels)
                px.emplace_back(static_cast<int>(p % w), static_cast<int>(p / w));
              fv.found[q] = {todo[k].first, static_cast<std::uint32_t>(vis.size()),
                             convexHull(std::move(px))};
            }
          fv.frame = {};
          view_seconds.add(t0);
        },
        [&](std::size_t k, FrameViews& fv) {
          const auto& ids = todo[k].second;
          for (std::size_t q = 0; q < ids.size(); ++q)
            if (fv.found[q].visible > 0) views[ids[q]].push_back(std::move(fv.found[q]));
          if (progress) progress->advance();
        });
    rep.seconds.ifa_load += load_seconds.total();
    rep.seconds.ifa_views += view_seconds.total();
    for (const auto& [f, ids] : todo) rep.visibility_frames += merged.visibility.has(f) ? 1 : 0;
    rep.visibility_bytes = merged.visibility.bytes();
    if (progress) progress->finish();
    for (auto& v : views) v = selectViews(std::move(v), ic.view_fraction);
  }

  // Per-view features (kept order) of the surviving instances.
  const bool extract = ic.enabled && ic.reextract && perception.canExtract();
  std::vector<std::vector<std::vector<float>>> vis_rows(count), cap_rows(count);
  std::vector<std::vector<std::string>> captions(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t nv = views[i].size();
    vis_rows[i].resize(nv);
    cap_rows[i].resize(nv);
    captions[i].resize(nv);
  }
  std::vector<std::vector<std::uint8_t>> filled(count);
  for (std::size_t i = 0; i < count; ++i) filled[i].assign(views[i].size(), 0);
  if (extract) {
    std::map<std::uint32_t, std::vector<std::pair<std::uint32_t, std::uint32_t>>> by_frame;
    for (std::size_t i = 0; i < count; ++i)
      for (std::size_t s = 0; s < views[i].size(); ++s)
        by_frame[views[i][s].frame].push_back(
            {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(s)});
    if (progress) progress->begin("ifa features", by_frame.size());
    // Frames read, view masks drawn and features extracted ahead (one batched call per frame);
    // a source that is not thread-safe gets one pipeline thread, so its calls come in order.
    using Slots = std::vector<std::pair<std::uint32_t, std::uint32_t>>;
    const std::vector<std::pair<std::uint32_t, Slots>> todo(by_frame.begin(), by_frame.end());
    struct FrameMasks {
      Frame frame;
      std::vector<MaskImage> masks;
      std::vector<std::optional<RegionFeatures>> features;
    };
    const FrameParts parts = perception.needsColor() ? FrameParts::all() : FrameParts::depthOnly();
    PipelineOptions po;
    po.parallel_read = frames.concurrentReads();
    if (!perception.concurrentDetect()) po.threads = 1;  // the model keeps its own threads
    ThreadSeconds load_seconds, feature_seconds;
    orderedPipeline<FrameMasks>(
        todo.size(), po,
        [&](std::size_t k) {
          const auto t0 = Clock::now();
          FrameMasks fm;
          fm.frame = frames.frame(todo[k].first, parts);
          load_seconds.add(t0);
          return fm;
        },
        [&](std::size_t k, FrameMasks& fm) {
          const auto t0 = Clock::now();
          const int W = fm.frame.depth.empty() ? fm.frame.K.width : fm.frame.depth.width();
          const int H = fm.frame.depth.empty() ? fm.frame.K.height : fm.frame.depth.height();
          for (const auto& [i, s] : todo[k].second)
            fm.masks.push_back(fillConvexPolygon(views[i][s].hull, W, H));
          fm.features = perception.extractBatch(fm.frame, fm.masks);
          feature_seconds.add(t0);
        },
        [&](std::size_t k, FrameMasks& fm) {
          const Slots& slots = todo[k].second;
          if (fm.features.size() != slots.size())
            throw std::logic_error("extractBatch returned " + std::to_string(fm.features.size()) +
                                   " results for " + std::to_string(slots.size()) + " masks");
          for (std::size_t q = 0; q < slots.size(); ++q) {
            const auto [i, s] = slots[q];
            auto& rf = fm.features[q];
            if (!rf || rf->visual.empty()) continue;
            normalize(rf->visual);
            normalize(rf->caption_feature);
            vis_rows[i][s] = std::move(rf->visual);
            cap_rows[i][s] = std::move(rf->caption_feature);
            captions[i][s] = std::move(rf->caption);
            filled[i][s] = 1;
            ++rep.views_extracted;
          }
          if (progress) progress->advance();
        });
    rep.seconds.ifa_load += load_seconds.total();
    rep.seconds.ifa_features += feature_seconds.total();
    if (progress) progress->finish();
  }

  auto t = Clock::now();
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < count; ++i) {
    if (ic.enabled && views[i].empty()) {
      ++rep.instances_without_views;
      continue;
    }
    kept.push_back(i);
    for (std::size_t s = 0; s < views[i].size(); ++s) {
      if (filled[i][s]) continue;
      StoredView sv = storedView(inst[i], views[i][s].frame, merged.detections);
      vis_rows[i][s] = std::move(sv.visual);
      cap_rows[i][s] = std::move(sv.caption_feature);
      captions[i][s] = std::move(sv.caption);
      ++rep.views_stored;
    }
    rep.views += views[i].size();
  }

  // Aggregation.
  std::vector<std::vector<float>> visual(kept.size()), caption_feat(kept.size());
  std::vector<std::vector<float>> instance_visual;  // at ic.instance_temperature, when on
  const bool second_temperature =
      ic.enabled && ic.variant != "paper" && ic.instance_temperature > 0;
  if (ic.enabled) {
    std::vector<FeatureMatrix> vm(kept.size()), cm(kept.size());
    bool have_visual = true, have_caption = true;
    for (std::size_t k = 0; k < kept.size(); ++k) {
      const std::size_t i = kept[k];
      std::vector<std::vector<float>> vr, cr;
      for (const auto& r : vis_rows[i])
        if (!r.empty()) vr.push_back(r);
      for (const auto& r : cap_rows[i])
        if (!r.empty()) cr.push_back(r);
      have_visual = have_visual && !vr.empty();
      have_caption = have_caption && !cr.empty();
      try {
        vm[k] = FeatureMatrix::fromRows(vr);
        cm[k] = FeatureMatrix::fromRows(cr);
      } catch (const std::invalid_argument&) {
        throw InputError("IFA: view features of one instance differ in dimension");
      }
    }
    std::size_t vdim = 0;
    for (const auto& m : vm)
      if (!m.empty()) vdim = m.dim();
    for (const auto& m : vm)
      if (!m.empty() && m.dim() != vdim)
        throw InputError("IFA: view features differ in dimension between instances");
    if (have_visual && !kept.empty() && second_temperature) {
      const double temperatures[] = {ic.temperature, ic.instance_temperature};
      auto both = aggregateViewFeatures(vm, ic, temperatures);
      visual = std::move(both[0]);
      instance_visual = std::move(both[1]);
    } else if (have_visual && !kept.empty()) {
      visual = aggregateViewFeatures(vm, ic);
    } else {
      visual = meanViewFeatures(vm);
    }
    if (ic.variant == "paper" && have_caption && !kept.empty()) {
      caption_feat = aggregateViewFeatures(cm, ic);
      for (std::size_t k = 0; k < kept.size(); ++k) {
        if (visual[k].size() != caption_feat[k].size()) continue;
        for (std::size_t d = 0; d < visual[k].size(); ++d)
          visual[k][d] = 0.5f * (visual[k][d] + caption_feat[k][d]);
      }
    } else {
      for (std::size_t k = 0; k < kept.size(); ++k) caption_feat[k] = meanOf(cap_rows[kept[k]]);
    }
  } else {
    for (std::size_t k = 0; k < kept.size(); ++k) {
      const Instance& in = inst[kept[k]];
      visual[k] = in.feature_sum;
      normalize(visual[k]);
      std::vector<std::vector<float>> cr;
      for (std::uint32_t d : in.detections) cr.push_back(merged.detections[d].caption_feature);
      caption_feat[k] = meanOf(cr);
    }
  }

  map.instances.reserve(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    Instance& in = inst[kept[k]];
    MapInstance m;
    m.vertices = std::move(in.vertices);
    m.detection_counts = std::move(in.counts);
    m.feature = std::move(visual[k]);
    if (!instance_visual.empty()) m.instance_feature = std::move(instance_visual[k]);
    m.caption_feature = std::move(caption_feat[k]);
    m.merge_feature = in.feature_sum;
    normalize(m.merge_feature);
    m.frames = in.frames;
    m.detection_sizes = in.detection_sizes;
    m.merge_count = in.merge_count;
    m.centred_count = in.centred_count;
    if (ic.enabled) {
      for (const auto& v : views[kept[k]]) m.views.push_back(v.frame);
      for (const auto& c : captions[kept[k]])
        if (!c.empty()) {
          m.caption = c;
          break;
        }
    } else {
      m.views = in.frames;
      for (std::uint32_t d : in.detections)
        if (!merged.detections[d].caption.empty()) {
          m.caption = merged.detections[d].caption;
          break;
        }
    }
    map.instances.push_back(std::move(m));
  }
  rep.instances = map.instances.size();
  rep.seconds.ifa_features += since(t);
  rep.seconds.total += since(t_start);
  return map;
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
