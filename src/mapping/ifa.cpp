#include "og/mapping/ifa.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

#include "og/core/error.hpp"
#include "og/core/ordered_pipeline.hpp"
#include "og/core/progress.hpp"
#include "og/mapping/dbscan.hpp"
#include "og/mapping/lifting.hpp"
#include "og/mapping/mapping.hpp"
#include "stage_seconds.hpp"

namespace og {
namespace {

long long cross(const Eigen::Vector2i& o, const Eigen::Vector2i& a, const Eigen::Vector2i& b) {
  return static_cast<long long>(a.x() - o.x()) * (b.y() - o.y()) -
         static_cast<long long>(a.y() - o.y()) * (b.x() - o.x());
}

void drawLine(MaskImage& m, Eigen::Vector2i a, const Eigen::Vector2i& b) {
  const int dx = std::abs(b.x() - a.x()), sx = a.x() < b.x() ? 1 : -1;
  const int dy = -std::abs(b.y() - a.y()), sy = a.y() < b.y() ? 1 : -1;
  int err = dx + dy;
  while (true) {
    if (m.contains(a.x(), a.y())) m(a.x(), a.y()) = 1;
    if (a == b) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      a.x() += sx;
    }
    if (e2 <= dx) {
      err += dx;
      a.y() += sy;
    }
  }
}

std::vector<double> rowMean(const FeatureMatrix& f) {
  std::vector<double> m(f.dim(), 0.0);
  if (f.rows() == 0) return m;
  for (std::size_t r = 0; r < f.rows(); ++r) {
    const auto row = f.row(r);
    for (std::size_t k = 0; k < f.dim(); ++k) m[k] += row[k];
  }
  for (double& x : m) x /= static_cast<double>(f.rows());
  return m;
}

double dotFD(std::span<const float> a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += static_cast<double>(a[k]) * b[k];
  return s;
}

double dotDD(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += a[k] * b[k];
  return s;
}

// Σ_k softmax(scale · score)_k · f_k.
std::vector<float> weightedSum(const FeatureMatrix& f, const std::vector<double>& score,
                               double scale) {
  const double top = *std::max_element(score.begin(), score.end());
  std::vector<double> w(score.size());
  double total = 0;
  for (std::size_t k = 0; k < score.size(); ++k) total += (w[k] = std::exp(scale * (score[k] - top)));
  std::vector<double> acc(f.dim(), 0.0);
  for (std::size_t r = 0; r < f.rows(); ++r) {
    const auto row = f.row(r);
    for (std::size_t k = 0; k < f.dim(); ++k) acc[k] += w[r] / total * row[k];
  }
  return {acc.begin(), acc.end()};
}

}  // namespace

std::vector<Eigen::Vector2i> convexHull(std::vector<Eigen::Vector2i> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2i& a, const Eigen::Vector2i& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() <= 1) return pts;
  std::vector<Eigen::Vector2i> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  return hull;
}

MaskImage fillConvexPolygon(std::span<const Eigen::Vector2i> hull, int width, int height) {
  MaskImage m(width, height, 0);
  if (hull.empty()) return m;
  const std::size_t n = hull.size();
  if (n >= 3) {
    int ymin = hull[0].y(), ymax = hull[0].y();
    for (const auto& p : hull) {
      ymin = std::min(ymin, p.y());
      ymax = std::max(ymax, p.y());
    }
    ymin = std::max(ymin, 0);
    ymax = std::min(ymax, height - 1);
    for (int y = ymin; y <= ymax; ++y) {
      // The row's crossing of the convex polygon, from every edge that spans it.
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (std::size_t e = 0; e < n; ++e) {
        const Eigen::Vector2i& a = hull[e];
        const Eigen::Vector2i& b = hull[(e + 1) % n];
        if ((y < a.y() && y < b.y()) || (y > a.y() && y > b.y())) continue;
        if (a.y() == b.y()) {
          lo = std::min(lo, static_cast<double>(std::min(a.x(), b.x())));
          hi = std::max(hi, static_cast<double>(std::max(a.x(), b.x())));
        } else {
          const double x = a.x() + static_cast<double>(y - a.y()) * (b.x() - a.x()) /
                                       static_cast<double>(b.y() - a.y());
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
      }
      const int x0 = std::max(0, static_cast<int>(std::ceil(lo - 1e-9)));
      const int x1 = std::min(width - 1, static_cast<int>(std::floor(hi + 1e-9)));
      for (int x = x0; x <= x1; ++x) m(x, y) = 1;
    }
  }
  if (n == 2) {
    drawLine(m, hull[0], hull[1]);
  } else {
    for (std::size_t e = 0; e < n; ++e) drawLine(m, hull[e], hull[(e + 1) % n]);
  }
  return m;
}

std::vector<InstanceView> selectViews(std::vector<InstanceView> views, double fraction) {
  if (views.empty()) return views;
  // Stable ascending by count, then reversed: best first, ties later-first.
  std::stable_sort(views.begin(), views.end(), [](const InstanceView& a, const InstanceView& b) {
    return a.visible < b.visible;
  });
  std::reverse(views.begin(), views.end());
  const auto keep = std::max<std::size_t>(
      1, static_cast<std::size_t>(fraction * static_cast<double>(views.size())));
  views.resize(std::min(keep, views.size()));
  return views;
}

std::vector<double> viewCentre(const FeatureMatrix& views, double eps, std::size_t min_points) {
  if (views.rows() < min_points) return rowMean(views);  // no point can be core
  std::vector<std::vector<float>> rows(views.rows());
  for (std::size_t r = 0; r < views.rows(); ++r)
    rows[r].assign(views.row(r).begin(), views.row(r).end());
  const auto labels = dbscanCosine(rows, eps, min_points);
  const int best = largestCluster(labels);
  if (best < 0) return rowMean(views);
  std::vector<double> c(views.dim(), 0.0);
  std::size_t n = 0;
  for (std::size_t r = 0; r < views.rows(); ++r) {
    if (labels[r] != best) continue;
    ++n;
    const auto row = views.row(r);
    for (std::size_t k = 0; k < views.dim(); ++k) c[k] += row[k];
  }
  for (double& x : c) x /= static_cast<double>(n);
  return c;
}

std::vector<std::vector<float>> meanViewFeatures(std::span<const FeatureMatrix> views) {
  std::vector<std::vector<float>> out;
  out.reserve(views.size());
  for (const auto& v : views) {
    const auto m = rowMean(v);
    out.emplace_back(m.begin(), m.end());
  }
  return out;
}

std::vector<std::vector<float>> aggregateViewFeatures(std::span<const FeatureMatrix> views,
                                                      const IfaConfig& config) {
  const double temperature = config.temperature;
  return std::move(aggregateViewFeatures(views, config, std::span(&temperature, 1))[0]);
}

std::vector<std::vector<std::vector<float>>> aggregateViewFeatures(
    std::span<const FeatureMatrix> views, const IfaConfig& config,
    std::span<const double> temperatures) {
  const std::size_t count = views.size();
  std::vector<std::vector<std::vector<float>>> out(temperatures.size(),
                                                   std::vector<std::vector<float>>(count));
  if (count == 0) return out;
  const std::size_t dim = views[0].dim();
  for (const auto& v : views) {
    if (v.rows() == 0) throw std::invalid_argument("aggregateViewFeatures: an instance has no view");
    if (v.dim() != dim) throw std::invalid_argument("aggregateViewFeatures: dimensions differ");
  }
  std::vector<std::vector<double>> mean(count), centre(count);
#pragma omp parallel for schedule(dynamic) if (count > 4)
  for (long i = 0; i < static_cast<long>(count); ++i) {
    const auto& v = views[static_cast<std::size_t>(i)];
    mean[static_cast<std::size_t>(i)] = rowMean(v);
    centre[static_cast<std::size_t>(i)] =
        viewCentre(v, config.cluster_eps, static_cast<std::size_t>(config.cluster_min_points));
  }
  const bool paper = config.variant == "paper";
  const auto k = static_cast<std::size_t>(config.neighbour_fraction * static_cast<double>(count));
  if (!paper && (count < static_cast<std::size_t>(config.min_instances) || k == 0)) {
    // The official code takes a mean over no neighbours here (NaN); the plain mean instead.
    for (auto& at : out)
      for (std::size_t i = 0; i < count; ++i) at[i].assign(mean[i].begin(), mean[i].end());
    return out;
  }
  std::vector<double> norm(count);
  for (std::size_t i = 0; i < count; ++i) norm[i] = std::sqrt(dotDD(mean[i], mean[i]));
#pragma omp parallel for schedule(dynamic) if (count > 4)
  for (long ii = 0; ii < static_cast<long>(count); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    std::vector<std::size_t> nb;
    std::vector<double> sim(count);
    for (std::size_t j = 0; j < count; ++j) sim[j] = dotDD(mean[i], mean[j]);
    if (paper) {
      for (std::size_t j = 0; j < count; ++j) {
        if (j == i) continue;
        const double cs = norm[i] > 0 && norm[j] > 0 ? sim[j] / (norm[i] * norm[j]) : 0.0;
        if (cs >= config.neighbour_cosine) nb.push_back(j);
      }
    } else {
      for (std::size_t j = 0; j < count; ++j)
        if (j != i) nb.push_back(j);
      std::stable_sort(nb.begin(), nb.end(),
                       [&](std::size_t a, std::size_t b) { return sim[a] > sim[b]; });
      nb.resize(std::min(k, nb.size()));
    }
    const FeatureMatrix& f = views[i];
    std::vector<double> score(f.rows());
    for (std::size_t r = 0; r < f.rows(); ++r) {
      const auto row = f.row(r);
      double other = 0;
      for (std::size_t j : nb) other += dotFD(row, mean[j]);
      if (!paper && !nb.empty()) other /= static_cast<double>(nb.size());
      score[r] = dotFD(row, centre[i]) - other;
    }
    for (std::size_t t = 0; t < temperatures.size(); ++t)
      out[t][i] = weightedSum(f, score, paper ? 1.0 : temperatures[t]);
  }
  return out;
}

// ---------------------------------------------------------------- the IFA pass over a scan
// aggregateInstances (declared in mapping.hpp): views, their features, aggregation, the map.

namespace {

using mapping_detail::Clock;
using mapping_detail::since;
using mapping_detail::ThreadSeconds;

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

// Step 1: every instance's views (the frames that see it, with its visible pixels' hull),
// ranked and cut to ifa.view_fraction. Frames are read (depth only) and projected ahead in
// parallel, views collected in order; frames the lifting pass stored need no reading.
std::vector<std::vector<InstanceView>> instanceViews(const MergedScan& merged,
                                                     const FrameSequence& frames,
                                                     const PointCloud& scene,
                                                     const MappingConfig& config,
                                                     Progress* progress, MappingReport& rep) {
  const std::vector<Instance>& inst = merged.instances;
  std::vector<std::vector<InstanceView>> views(inst.size());
  std::map<std::uint32_t, std::vector<std::uint32_t>> by_frame;
  for (std::size_t i = 0; i < inst.size(); ++i)
    for (std::uint32_t f : inst[i].frames) by_frame[f].push_back(static_cast<std::uint32_t>(i));
  if (progress) progress->begin("ifa views", by_frame.size());
  const std::vector<std::pair<std::uint32_t, std::vector<std::uint32_t>>> todo(by_frame.begin(),
                                                                              by_frame.end());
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
  for (auto& v : views) v = selectViews(std::move(v), config.ifa.view_fraction);
  return views;
}

// Per-view features of every instance, in view order.
struct ViewFeatures {
  std::vector<std::vector<std::vector<float>>> visual, caption;  // [instance][view]
  std::vector<std::vector<std::string>> captions;
  std::vector<std::vector<std::uint8_t>> extracted;  // from the image region (else stored)

  explicit ViewFeatures(const std::vector<std::vector<InstanceView>>& views)
      : visual(views.size()), caption(views.size()), captions(views.size()), extracted(views.size()) {
    for (std::size_t i = 0; i < views.size(); ++i) {
      visual[i].resize(views[i].size());
      caption[i].resize(views[i].size());
      captions[i].resize(views[i].size());
      extracted[i].assign(views[i].size(), 0);
    }
  }
};

// Step 2: features extracted again from each view's region of its frame (the view's hull drawn
// as a mask), one batched call per frame; a source that is not thread-safe gets one pipeline
// thread, so its calls come in order.
void extractViewFeatures(ViewFeatures& out, const std::vector<std::vector<InstanceView>>& views,
                         const FrameSequence& frames, PerceptionSource& perception,
                         Progress* progress, MappingReport& rep) {
  std::map<std::uint32_t, std::vector<std::pair<std::uint32_t, std::uint32_t>>> by_frame;
  for (std::size_t i = 0; i < views.size(); ++i)
    for (std::size_t s = 0; s < views[i].size(); ++s)
      by_frame[views[i][s].frame].push_back(
          {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(s)});
  if (progress) progress->begin("ifa features", by_frame.size());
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
          out.visual[i][s] = std::move(rf->visual);
          out.caption[i][s] = std::move(rf->caption_feature);
          out.captions[i][s] = std::move(rf->caption);
          out.extracted[i][s] = 1;
          ++rep.views_extracted;
        }
        if (progress) progress->advance();
      });
  rep.seconds.ifa_load += load_seconds.total();
  rep.seconds.ifa_features += feature_seconds.total();
  if (progress) progress->finish();
}

// Step 3: the instances that keep at least one view (all of them with IFA off), their views
// not extracted again filled with the stored features of their detections in that frame.
std::vector<std::size_t> completeViews(ViewFeatures& vf,
                                       const std::vector<std::vector<InstanceView>>& views,
                                       const MergedScan& merged, const IfaConfig& ic,
                                       MappingReport& rep) {
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (ic.enabled && views[i].empty()) {
      ++rep.instances_without_views;
      continue;
    }
    kept.push_back(i);
    for (std::size_t s = 0; s < views[i].size(); ++s) {
      if (vf.extracted[i][s]) continue;
      StoredView sv = storedView(merged.instances[i], views[i][s].frame, merged.detections);
      vf.visual[i][s] = std::move(sv.visual);
      vf.caption[i][s] = std::move(sv.caption_feature);
      vf.captions[i][s] = std::move(sv.caption);
      ++rep.views_stored;
    }
    rep.views += views[i].size();
  }
  return kept;
}

// One visual and one caption feature per kept instance (and the instance-class feature at
// ifa.instance_temperature when on).
struct AggregatedFeatures {
  std::vector<std::vector<float>> visual, caption, instance_visual;
};

// Step 4: IFA over each kept instance's views, or, with IFA off, CGSM's feature sums and the
// mean caption feature of the detections.
AggregatedFeatures aggregateKept(const std::vector<std::size_t>& kept, const ViewFeatures& vf,
                                 const MergedScan& merged, const IfaConfig& ic) {
  AggregatedFeatures out;
  out.visual.resize(kept.size());
  out.caption.resize(kept.size());
  if (!ic.enabled) {
    for (std::size_t k = 0; k < kept.size(); ++k) {
      const Instance& in = merged.instances[kept[k]];
      out.visual[k] = in.feature_sum;
      normalize(out.visual[k]);
      std::vector<std::vector<float>> cr;
      for (std::uint32_t d : in.detections) cr.push_back(merged.detections[d].caption_feature);
      out.caption[k] = meanOf(cr);
    }
    return out;
  }
  const bool second_temperature = ic.variant != "paper" && ic.instance_temperature > 0;
  std::vector<FeatureMatrix> vm(kept.size()), cm(kept.size());
  bool have_visual = true, have_caption = true;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const std::size_t i = kept[k];
    std::vector<std::vector<float>> vr, cr;
    for (const auto& r : vf.visual[i])
      if (!r.empty()) vr.push_back(r);
    for (const auto& r : vf.caption[i])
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
    out.visual = std::move(both[0]);
    out.instance_visual = std::move(both[1]);
  } else if (have_visual && !kept.empty()) {
    out.visual = aggregateViewFeatures(vm, ic);
  } else {
    out.visual = meanViewFeatures(vm);
  }
  if (ic.variant == "paper" && have_caption && !kept.empty()) {
    out.caption = aggregateViewFeatures(cm, ic);
    for (std::size_t k = 0; k < kept.size(); ++k) {
      if (out.visual[k].size() != out.caption[k].size()) continue;
      for (std::size_t d = 0; d < out.visual[k].size(); ++d)
        out.visual[k][d] = 0.5f * (out.visual[k][d] + out.caption[k][d]);
    }
  } else {
    for (std::size_t k = 0; k < kept.size(); ++k) out.caption[k] = meanOf(vf.caption[kept[k]]);
  }
  return out;
}

// Step 5: the map's instances: vertices and counts from CGSM, features from step 4, views and
// the first caption of a view (with IFA off: every frame and the first detection caption).
void assembleInstances(InstanceMap& map, MergedScan& merged, const std::vector<std::size_t>& kept,
                       const std::vector<std::vector<InstanceView>>& views,
                       const ViewFeatures& vf, AggregatedFeatures features, const IfaConfig& ic) {
  map.instances.reserve(kept.size());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    Instance& in = merged.instances[kept[k]];
    MapInstance m;
    m.vertices = std::move(in.vertices);
    m.detection_counts = std::move(in.counts);
    m.feature = std::move(features.visual[k]);
    if (!features.instance_visual.empty()) m.instance_feature = std::move(features.instance_visual[k]);
    m.caption_feature = std::move(features.caption[k]);
    m.merge_feature = in.feature_sum;
    normalize(m.merge_feature);
    m.frames = in.frames;
    m.detection_sizes = in.detection_sizes;
    m.merge_count = in.merge_count;
    m.centred_count = in.centred_count;
    if (ic.enabled) {
      for (const auto& v : views[kept[k]]) m.views.push_back(v.frame);
      for (const auto& c : vf.captions[kept[k]])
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

  const std::vector<std::vector<InstanceView>> views =
      ic.enabled ? instanceViews(merged, frames, scene, config, progress, rep)
                 : std::vector<std::vector<InstanceView>>(merged.instances.size());
  ViewFeatures vf(views);
  if (ic.enabled && ic.reextract && perception.canExtract())
    extractViewFeatures(vf, views, frames, perception, progress, rep);
  const auto t = Clock::now();
  const std::vector<std::size_t> kept = completeViews(vf, views, merged, ic, rep);
  assembleInstances(map, merged, kept, views, vf, aggregateKept(kept, vf, merged, ic), ic);
  rep.instances = map.instances.size();
  rep.seconds.ifa_features += since(t);
  rep.seconds.total += since(t_start);
  return map;
}

}  // namespace og
