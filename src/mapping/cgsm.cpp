#include "og/mapping/cgsm.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <deque>
#include <map>
#include <stdexcept>

#include "og/mapping/lifting.hpp"

namespace og {
namespace {

// The official ratios: float32 numerator / (float32 denominator + float32 epsilon).
struct Ratio {
  float eps;
  explicit Ratio(double e) : eps(static_cast<float>(e)) {}
  float operator()(std::size_t num, std::size_t den) const {
    return static_cast<float>(num) / (static_cast<float>(den) + eps);
  }
};

inline bool atLeast(float value, double threshold) {
  return value >= static_cast<float>(threshold);
}

double dotD(std::span<const float> a, std::span<const float> b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += static_cast<double>(a[k]) * b[k];
  return s;
}

// Norms of every instance's feature sum, for cosines of many pairs.
std::vector<double> featureNorms(std::span<const Instance> list) {
  std::vector<double> n(list.size());
  for (std::size_t i = 0; i < list.size(); ++i)
    n[i] = std::sqrt(dotD(list[i].feature_sum, list[i].feature_sum));
  return n;
}

float pairCosine(const Instance& a, const Instance& b, double na, double nb) {
  if (a.feature_sum.empty() && b.feature_sum.empty()) return 1.0f;
  if (a.feature_sum.size() != b.feature_sum.size())
    throw std::invalid_argument("CGSM: feature dimensions differ between instances");
  if (na == 0 || nb == 0) return 0.0f;
  return static_cast<float>(dotD(a.feature_sum, b.feature_sum) / (na * nb));
}


// Keeps list[i] for the indices in `keep` (ascending), in order.
std::vector<Instance> select(std::vector<Instance>& list, std::span<const std::uint32_t> keep) {
  std::vector<Instance> out;
  out.reserve(keep.size());
  for (std::uint32_t i : keep) out.push_back(std::move(list[i]));
  return out;
}

void eraseIndices(std::vector<Instance>& list, std::span<const std::uint32_t> drop) {
  std::vector<std::uint8_t> gone(list.size(), 0);
  for (std::uint32_t i : drop) gone[i] = 1;
  std::size_t w = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (gone[i]) continue;
    if (w != i) list[w] = std::move(list[i]);
    ++w;
  }
  list.resize(w);
}

}  // namespace

FrameVisibilityBits::FrameVisibilityBits(std::size_t vertex_count, std::size_t frame_count)
    : words_((frame_count + 63) / 64), frames_(frame_count), bits_(vertex_count * words_, 0) {}

void FrameVisibilityBits::add(std::span<const VertexId> visible, std::uint32_t frame) {
  if (frame >= frames_) throw std::out_of_range("FrameVisibilityBits::add: frame out of range");
  const std::size_t word = frame / 64;
  const std::uint64_t bit = std::uint64_t{1} << (frame % 64);
  for (VertexId v : visible) bits_[static_cast<std::size_t>(v) * words_ + word] |= bit;
}

std::vector<std::uint64_t> FrameVisibilityBits::mask(std::span<const std::uint32_t> frames) const {
  std::vector<std::uint64_t> m(words_, 0);
  for (std::uint32_t f : frames)
    if (f < frames_) m[f / 64] |= std::uint64_t{1} << (f % 64);
  return m;
}

std::uint32_t FrameVisibilityBits::countIn(VertexId v, std::span<const std::uint64_t> m) const {
  const std::uint64_t* b = bits_.data() + static_cast<std::size_t>(v) * words_;
  std::uint32_t n = 0;
  for (std::size_t w = 0; w < words_; ++w) n += static_cast<std::uint32_t>(std::popcount(b[w] & m[w]));
  return n;
}

bool FrameVisibilityBits::seenIn(VertexId v, std::span<const std::uint64_t> m) const {
  const std::uint64_t* b = bits_.data() + static_cast<std::size_t>(v) * words_;
  for (std::size_t w = 0; w < words_; ++w)
    if (b[w] & m[w]) return true;
  return false;
}

std::vector<std::vector<std::uint32_t>> connectedComponents(
    const std::vector<std::vector<std::uint32_t>>& adj) {
  const std::size_t n = adj.size();
  std::vector<std::vector<std::uint32_t>> out;
  std::vector<std::uint8_t> visited(n, 0);
  std::deque<std::uint32_t> queue;
  for (std::size_t i = 0; i < n; ++i) {
    if (visited[i]) continue;
    std::vector<std::uint32_t> cluster;
    visited[i] = 1;
    queue.push_back(static_cast<std::uint32_t>(i));
    while (!queue.empty()) {
      const std::uint32_t j = queue.front();
      queue.pop_front();
      cluster.push_back(j);
      for (std::uint32_t k : adj[j]) {
        if (!visited[k]) {
          visited[k] = 1;
          queue.push_back(k);
        }
      }
    }
    out.push_back(std::move(cluster));
  }
  return out;
}

std::size_t groupInterval(std::size_t frame_count, const CgsmConfig& config) {
  if (config.group_interval > 0) return static_cast<std::size_t>(config.group_interval);
  if (frame_count >= 100) return std::min(frame_count / 100 * 100 / 4, frame_count);
  return std::max<std::size_t>(1, frame_count / 4);
}

bool isGroupBoundary(std::size_t idx, std::size_t frame_count, std::size_t interval) {
  if (idx + 1 == frame_count) return true;
  return interval > 0 && idx != 0 && idx % interval == 0;
}

float featureCosine(std::span<const float> a, std::span<const float> b) {
  if (a.empty() && b.empty()) return 1.0f;
  if (a.size() != b.size()) throw std::invalid_argument("featureCosine: dimensions differ");
  const double na = std::sqrt(dotD(a, a)), nb = std::sqrt(dotD(b, b));
  if (na == 0 || nb == 0) return 0.0f;
  return static_cast<float>(dotD(a, b) / (na * nb));
}

std::size_t denoiseInstances(std::vector<Instance>& list, const SceneClusterer& clusterer,
                             std::size_t min_points, std::size_t min_cluster) {
  // Only ever called with the config's one (eps, min_points, min_cluster), so a set that came
  // out unchanged once comes out unchanged again: `denoise_stable` skips it.
  std::size_t changed = 0, work = 0;
  for (const Instance& inst : list)
    if (!inst.denoise_stable) work += inst.size();
#pragma omp parallel reduction(+ : changed) if (work > 20000)
  {
    SceneClusterer::Workspace ws;
#pragma omp for schedule(dynamic)
    for (long i = 0; i < static_cast<long>(list.size()); ++i) {
      Instance& inst = list[static_cast<std::size_t>(i)];
      if (inst.denoise_stable || inst.empty()) continue;
      const auto keep = largestClusterMask(clusterer, inst.vertices, min_points, min_cluster,
                                           false, ws);
      if (keep.empty()) {
        inst.denoise_stable = true;
      } else {
        keepVertices(inst, keep);
        ++changed;
      }
    }
  }
  return changed;
}

namespace {

// Drops vertices whose detection count / seen < ratio (single precision), with seen_in(inst)
// giving the vertex → visible-frame count each instance is measured against.
template <class SeenIn>
void filterByDetectionRatio(std::vector<Instance>& list, double ratio, const SeenIn& seen_in) {
  const float t = static_cast<float>(ratio);
  std::size_t work = 0;
  for (const Instance& inst : list) work += inst.size();
#pragma omp parallel for schedule(dynamic) if (work > 200000)
  for (long i = 0; i < static_cast<long>(list.size()); ++i) {
    Instance& inst = list[static_cast<std::size_t>(i)];
    const auto seen_count = seen_in(inst);
    std::vector<std::uint8_t> keep(inst.size());
    for (std::size_t k = 0; k < inst.size(); ++k) {
      const float seen = std::max(static_cast<float>(seen_count(inst.vertices[k])), 1e-6f);
      keep[k] = !(static_cast<float>(inst.counts[k]) / seen < t);
    }
    keepVertices(inst, keep);
  }
}

}  // namespace

void filterByVisibility(std::vector<Instance>& list, std::span<const std::uint32_t> vis,
                        double ratio) {
  filterByDetectionRatio(list, ratio, [&](const Instance&) {
    return [&](VertexId v) { return vis[v]; };
  });
}

void filterByOwnVisibility(std::vector<Instance>& list, const FrameVisibilityBits& bits,
                           double ratio) {
  filterByDetectionRatio(list, ratio, [&](const Instance& inst) {
    return [&bits, own = bits.mask(inst.frames)](VertexId v) { return bits.countIn(v, own); };
  });
}

void filterBySize(std::vector<Instance>& list, int min_vertices, bool median) {
  std::size_t w = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto size = static_cast<double>(list[i].size());
    bool keep = size > static_cast<double>(min_vertices);
    if (keep && median) keep = size > medianDetectionSize(list[i]);
    if (!keep) continue;
    if (w != i) list[w] = std::move(list[i]);
    ++w;
  }
  list.resize(w);
}

std::size_t keepSharedWithMostDetections(std::vector<Instance>& list, const CgsmConfig& c,
                                         std::size_t vertex_count, const SceneClusterer* denoise) {
  const auto min_points = static_cast<std::size_t>(c.denoise_min_points);
  const auto min_cluster = static_cast<std::size_t>(c.denoise_min_cluster);
  for (const Instance& inst : list)
    if (!inst.empty() && inst.vertices.ids().back() >= vertex_count)
      throw std::out_of_range("keepSharedWithMostDetections: vertex id out of range");
  VertexSetIndex holders(vertex_count);
  holders.rebuild(list);
  // The position of vertex v in the set of instance i (which holds it).
  const auto positionIn = [&](std::uint32_t i, VertexId v) {
    const auto ids = list[i].vertices.ids();
    return static_cast<std::size_t>(std::lower_bound(ids.begin(), ids.end(), v) - ids.begin());
  };
  const auto norms = featureNorms(list);
  std::map<std::pair<std::uint32_t, std::uint32_t>, bool> dissimilar;  // per holder pair
  const auto apart = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    if (const auto it = dissimilar.find(key); it != dissimilar.end()) return it->second;
    const bool d = pairCosine(list[a], list[b], norms[a], norms[b]) <=
                   static_cast<float>(c.bridge_cosine);
    dissimilar.emplace(key, d);
    return d;
  };
  std::vector<std::vector<std::uint8_t>> keep(list.size());
  std::size_t dropped = 0;
  // Each shared vertex once: its top holder (the first with the most detections there), then
  // the holders with fewer that are dissimilar to it give it up.
  std::vector<std::size_t> at;  // the vertex's position in each holder's set
  for (std::size_t v = 0; v < vertex_count; ++v) {
    const auto h = holders.setsOf(static_cast<VertexId>(v));
    if (h.size() < 2) continue;
    at.resize(h.size());
    std::size_t top = 0;
    for (std::size_t q = 0; q < h.size(); ++q) {
      at[q] = positionIn(h[q], static_cast<VertexId>(v));
      if (list[h[q]].counts[at[q]] > list[h[top]].counts[at[top]]) top = q;
    }
    const std::uint32_t best = list[h[top]].counts[at[top]];
    for (std::size_t q = 0; q < h.size(); ++q) {
      const std::uint32_t i = h[q];
      if (list[i].counts[at[q]] >= best || !apart(i, h[top])) continue;
      if (keep[i].empty()) keep[i].assign(list[i].size(), 1);
      keep[i][at[q]] = 0;
      ++dropped;
    }
  }
  SceneClusterer::Workspace ws;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (keep[i].empty()) continue;
    // What the given-up vertices cut off is not the instance's own either: it keeps its largest
    // piece (the clean-up's denoise). Its detections shrink with it, so the size filter's median
    // rule judges it as before.
    Instance& inst = list[i];
    const std::uint64_t before = inst.size();
    keepVertices(inst, keep[i]);
    if (denoise && !inst.empty()) {
      const auto piece = largestClusterMask(*denoise, inst.vertices, min_points, min_cluster,
                                            false, ws);
      if (!piece.empty()) keepVertices(inst, piece);
    }
    for (std::uint32_t& d : inst.detection_sizes)
      d = static_cast<std::uint32_t>(d * std::uint64_t{inst.size()} / before);
  }
  return dropped;
}

std::vector<std::uint32_t> undersegmentedInstances(std::span<const Instance> list,
                                                   const CgsmConfig& c,
                                                   std::size_t vertex_count) {
  std::vector<std::uint32_t> out;
  if (c.undersegment == "none" || list.empty()) return out;
  const bool variance = c.undersegment == "variance";
  const auto rows = pairwiseOverlaps(list, vertex_count);
  const auto norms = featureNorms(list);
  const Ratio ratio(c.ratio_epsilon);
  for (std::size_t i = 0; i < list.size(); ++i) {
    std::vector<std::uint32_t> contained;
    for (const Overlap& o : rows[i])
      if (atLeast(ratio(o.count, list[o.other].size()), c.contain_ratio))
        contained.push_back(o.other);
    // The official count includes i itself: "> 2" there is "≥ 2 others" here.
    if (contained.size() < static_cast<std::size_t>(c.min_contained)) continue;
    if (list[i].merge_count > static_cast<std::uint32_t>(c.max_merge_count)) continue;
    bool drop = false;
    if (!variance) {
      std::size_t dissimilar = 0;
      for (std::uint32_t j : contained) {
        const float cs = pairCosine(list[i], list[j], norms[i], norms[j]);
        if (cs <= static_cast<float>(c.contained_cosine)) ++dissimilar;
      }
      const float share = static_cast<float>(dissimilar) / static_cast<float>(contained.size());
      drop = share > static_cast<float>(c.dissimilar_share);
    } else {
      // Paper variant: spread of the contained instances' unit features, mean ‖f̂_j − mean‖².
      const std::size_t dim = list[i].feature_sum.size();
      if (dim > 0) {
        std::vector<double> mean(dim, 0.0);
        std::vector<std::vector<double>> unit;
        for (std::uint32_t j : contained) {
          std::vector<double> u(dim, 0.0);
          if (norms[j] > 0)
            for (std::size_t k = 0; k < dim; ++k) u[k] = list[j].feature_sum[k] / norms[j];
          for (std::size_t k = 0; k < dim; ++k) mean[k] += u[k];
          unit.push_back(std::move(u));
        }
        for (double& m : mean) m /= static_cast<double>(unit.size());
        double var = 0;
        for (const auto& u : unit)
          for (std::size_t k = 0; k < dim; ++k) var += (u[k] - mean[k]) * (u[k] - mean[k]);
        var /= static_cast<double>(unit.size());
        drop = var > c.variance_threshold;
      }
    }
    if (drop) out.push_back(static_cast<std::uint32_t>(i));
  }
  return out;
}

SplitResult splitCentred(std::span<const Instance> list, const CgsmConfig& c,
                         std::size_t vertex_count) {
  SplitResult out;
  if (list.empty()) return out;
  const auto rows = pairwiseOverlaps(list, vertex_count);
  const auto norms = featureNorms(list);
  const Ratio ratio(c.ratio_epsilon);
  std::vector<std::uint8_t> in_f(list.size(), 0);
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (list[k].centred_count == 0) continue;
    in_f[k] = 1;
    for (const Overlap& o : rows[k]) {
      const Instance& m = list[o.other];
      const float recall = ratio(o.count, m.size());
      const float precision = ratio(o.count, list[k].size());
      const float iou = ratio(o.count, list[k].size() + m.size() - o.count);
      if (!(atLeast(recall, c.split_overlap) || atLeast(precision, c.split_overlap))) continue;
      if (!atLeast(iou, c.split_iou)) continue;
      if (!atLeast(pairCosine(list[k], m, norms[k], norms[o.other]), c.split_cosine)) continue;
      in_f[o.other] = 1;
    }
  }
  for (std::size_t i = 0; i < list.size(); ++i)
    (in_f[i] ? out.centred : out.rest).push_back(static_cast<std::uint32_t>(i));
  return out;
}

MergeLoopReport runMergeLoop(std::vector<Instance>& list, const MergeLoopConfig& lc,
                             const CgsmConfig& c, const SceneClusterer* clusterer,
                             std::size_t vertex_count, const FrameVisibilityBits* visibility) {
  MergeLoopReport report;
  const bool co_observed = c.heavy_overlap == "co_observed";
  if (co_observed && (!visibility || visibility->empty()))
    throw std::invalid_argument("runMergeLoop: co-observed overlaps need the frame visibility");
  const auto co_min = static_cast<std::size_t>(c.co_observed_min);
  const Ratio ratio(c.ratio_epsilon);
  const float offset = static_cast<float>(c.weight_offset);
  double r = lc.recall, u = lc.iou, s = lc.cosine;
  int iteration = 0;
  while (true) {
    bool stop = true;
    const double rt = std::max(r, lc.recall_floor), ut = std::max(u, lc.iou_floor),
                 st = std::max(s, lc.cosine_floor);
    const auto rows = pairwiseOverlaps(list, vertex_count);
    const auto norms = featureNorms(list);
    std::vector<std::vector<std::uint64_t>> seen_by;  // frames of each instance, as masks
    if (co_observed) {
      seen_by.reserve(list.size());
      for (const Instance& inst : list) seen_by.push_back(visibility->mask(inst.frames));
    }
    // |a ∩ V_b|: the vertices of a that some frame of b saw.
    const auto coObserved = [&](std::size_t a, std::size_t b) {
      std::size_t n = 0;
      for (VertexId v : list[a].vertices) n += visibility->seenIn(v, seen_by[b]);
      return n;
    };
    std::vector<std::vector<std::uint32_t>> adj(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      for (const Overlap& o : rows[i]) {
        const std::size_t j = o.other;
        if (j <= i) continue;
        const float cs = pairCosine(list[i], list[j], norms[i], norms[j]);
        if (!atLeast(cs, st)) continue;
        float iou = ratio(o.count, list[i].size() + list[j].size() - o.count);
        float rij = ratio(o.count, list[i].size());
        float rji = ratio(o.count, list[j].size());
        if (co_observed) {  // on what each could have seen of the other
          const std::size_t aij = coObserved(i, j), aji = coObserved(j, i);
          const std::size_t uni = aij + aji - o.count;
          rij = aij >= co_min ? ratio(o.count, aij) : 0.0f;
          rji = aji >= co_min ? ratio(o.count, aji) : 0.0f;
          iou = uni >= co_min ? ratio(o.count, uni) : 0.0f;
        }
        if (lc.cosine_weighting) {
          const float w = cs + offset;
          iou *= w;
          rij *= w;
          rji *= w;
        }
        if (atLeast(rij, rt) || atLeast(rji, rt) || atLeast(iou, ut)) {
          adj[i].push_back(static_cast<std::uint32_t>(j));
          adj[j].push_back(static_cast<std::uint32_t>(i));
        }
      }
    }
    std::vector<std::vector<std::uint32_t>> groups;
    for (auto& comp : connectedComponents(adj))
      if (comp.size() > 1) groups.push_back(std::move(comp));
    std::size_t absorbed = 0;
    if (!groups.empty()) {
      stop = false;
      std::vector<Instance> merged;
      merged.reserve(groups.size());
      std::vector<std::uint8_t> gone(list.size(), 0);
      for (const auto& g : groups) {
        Instance m = list[g[0]];
        for (std::size_t k = 1; k < g.size(); ++k) mergeInto(m, list[g[k]]);
        for (std::uint32_t idx : g) gone[idx] = 1;
        absorbed += g.size() - 1;
        merged.push_back(std::move(m));
      }
      std::vector<std::uint32_t> drop;
      for (std::size_t i = 0; i < list.size(); ++i)
        if (gone[i]) drop.push_back(static_cast<std::uint32_t>(i));
      eraseIndices(list, drop);
      for (auto& m : merged) list.push_back(std::move(m));
    }
    report.merged.push_back(absorbed);
    r -= lc.recall_decay;
    u -= lc.iou_decay;
    s -= lc.cosine_decay;
    ++iteration;
    if (stop && iteration >= lc.min_iterations) break;
    if (lc.denoise) {
      if (!clusterer) throw std::invalid_argument("runMergeLoop: denoising needs a clusterer");
      denoiseInstances(list, *clusterer, static_cast<std::size_t>(c.denoise_min_points),
                       static_cast<std::size_t>(c.denoise_min_cluster));
    }
    filterBySize(list, c.min_vertices, c.median_filter);
  }
  report.instances_after = list.size();
  return report;
}

Cgsm::Cgsm(std::size_t vertex_count, const CgsmConfig& config, const SceneClusterer& denoise,
           const SceneClusterer& component, std::size_t frame_count)
    : vertex_count_(vertex_count),
      config_(config),
      denoise_(&denoise),
      component_(&component),
      index_(vertex_count),
      visible_count_(vertex_count, 0) {
  config_.validate();
  if (config_.visibility_frames == "own" || config_.heavy_overlap == "co_observed") {
    if (frame_count == 0)
      throw std::invalid_argument(
          "Cgsm: visibility_frames \"own\" and heavy_overlap \"co_observed\" need the frame count");
    frame_bits_ = FrameVisibilityBits(vertex_count, frame_count);
  }
}

void Cgsm::observe(std::span<const VertexId> visible, std::uint32_t frame) {
  for (VertexId v : visible) {
    if (v >= vertex_count_) throw std::out_of_range("Cgsm::observe: vertex id out of range");
    ++visible_count_[v];
  }
  if (!frame_bits_.empty()) frame_bits_.add(visible, frame);
}

std::vector<std::uint32_t> Cgsm::bridgedInstances(const Instance& seg, std::int64_t anchor,
                                                 std::span<const std::uint32_t> touched,
                                                 std::span<const std::uint32_t> inter,
                                                 std::span<const std::uint32_t> visible_in,
                                                 std::vector<double>& norms) const {
  // Instances the segment covers: at least bridge_cover of their visible part, and at least
  // bridge_min_vertices vertices.
  std::vector<std::uint32_t> covered;
  for (std::uint32_t b : touched) {
    const std::size_t n = inter[b];
    if (n >= static_cast<std::size_t>(config_.bridge_min_vertices) &&
        static_cast<double>(n) >= config_.bridge_cover * visible_in[b])
      covered.push_back(b);
  }
  std::vector<std::uint32_t> out;
  if (covered.size() < 2) return out;
  for (std::uint32_t b : covered)
    if (norms[b] < 0) norms[b] = std::sqrt(dotD(instances_[b].feature_sum, instances_[b].feature_sum));
  // Whether the segment covers b1 and b2 on mostly different vertices (not nested sets), with
  // features that differ: an alike pair may well be two pieces of one object the mask joins.
  const auto apart = [&](std::uint32_t b1, std::uint32_t b2) {
    if (pairCosine(instances_[b1], instances_[b2], norms[b1], norms[b2]) >
        static_cast<float>(config_.bridge_cosine))
      return false;
    std::size_t both = 0;
    for (VertexId v : seg.vertices) {
      const auto sets = index_.setsOf(v);
      both += std::find(sets.begin(), sets.end(), b1) != sets.end() &&
              std::find(sets.begin(), sets.end(), b2) != sets.end();
    }
    return 2 * both <= std::min(inter[b1], inter[b2]);
  };
  if (anchor >= 0) {
    for (std::uint32_t b : covered)
      if (b != anchor && apart(static_cast<std::uint32_t>(anchor), b)) out.push_back(b);
    return out;
  }
  for (std::size_t x = 0; x < covered.size(); ++x)
    for (std::size_t y = x + 1; y < covered.size(); ++y)
      if (apart(covered[x], covered[y])) return {covered[x], covered[y]};
  return out;
}

LightMergeStats Cgsm::lightMerge(std::vector<Instance> segments,
                                 std::span<const VertexId> visible) {
  LightMergeStats stats;
  if (segments.empty()) return stats;
  for (const Instance& s : segments)
    if (!s.empty() && s.vertices.ids().back() >= vertex_count_)
      throw std::out_of_range("Cgsm::lightMerge: vertex id out of range");
  if (instances_.empty()) {
    for (auto& s : segments) {
      index_.add(static_cast<std::uint32_t>(instances_.size()), s.vertices.ids());
      instances_.push_back(std::move(s));
    }
    stats.created = instances_.size();
    return stats;
  }
  const std::size_t k = instances_.size();
  // |B ∩ visible| of every instance B.
  std::vector<std::uint32_t> visible_in(k, 0);
  for (VertexId v : visible)
    for (std::uint32_t b : index_.setsOf(v)) ++visible_in[b];
  const Ratio ratio(config_.ratio_epsilon);
  std::vector<double> norms(k, -1.0);  // feature norms, computed for candidates only
  // Decide every segment against the frame-start instances (the official matrices).
  std::vector<std::int64_t> target(segments.size(), -1);
  std::vector<std::uint8_t> bridging(segments.size(), 0);  // dropped (bridge_guard)
  std::vector<std::vector<std::uint8_t>> carve(segments.size());  // vertices kept (bridge_guard)
  std::vector<std::uint32_t> inter(k, 0), touched;
  for (std::size_t a = 0; a < segments.size(); ++a) {
    const Instance& seg = segments[a];
    touched.clear();
    for (VertexId v : seg.vertices)
      for (std::uint32_t b : index_.setsOf(v))
        if (inter[b]++ == 0) touched.push_back(b);
    std::sort(touched.begin(), touched.end());
    const double na = std::sqrt(dotD(seg.feature_sum, seg.feature_sum));
    float best_iou = 0;
    for (std::uint32_t b : touched) {
      const std::size_t n = inter[b];
      const float iou = ratio(n, seg.size() + visible_in[b] - n);
      if (!atLeast(iou, config_.light_iou)) continue;
      const auto& fb = instances_[b].feature_sum;
      if (norms[b] < 0) norms[b] = std::sqrt(dotD(fb, fb));
      if (!atLeast(pairCosine(seg, instances_[b], na, norms[b]), config_.light_cosine)) continue;
      if (target[a] < 0 || iou > best_iou) {
        target[a] = b;
        best_iou = iou;
      }
    }
    if (config_.bridge_guard && touched.size() > 1) {
      const auto others = bridgedInstances(seg, target[a], touched, inter, visible_in, norms);
      if (!others.empty()) {
        ++stats.bridging;
        if (target[a] < 0) {
          bridging[a] = 1;  // two objects and neither matches: nothing to keep
        } else {
          // Keep the mask's evidence for its target, without the other objects' vertices.
          const auto tb = static_cast<std::uint32_t>(target[a]);
          std::vector<std::uint8_t> keep(seg.size(), 1);
          for (std::size_t q = 0; q < seg.size(); ++q) {
            const auto sets = index_.setsOf(seg.vertices[q]);
            if (std::find(sets.begin(), sets.end(), tb) != sets.end()) continue;
            for (std::uint32_t o : others)
              if (std::find(sets.begin(), sets.end(), o) != sets.end()) keep[q] = 0;
          }
          carve[a] = std::move(keep);
        }
      }
    }
    for (std::uint32_t b : touched) inter[b] = 0;
  }
  for (std::size_t a = 0; a < segments.size(); ++a)
    if (!carve[a].empty()) {
      keepVertices(segments[a], carve[a]);
      segments[a].detection_sizes = {static_cast<std::uint32_t>(segments[a].size())};
    }
  for (std::size_t a = 0; a < segments.size(); ++a) {
    if (target[a] < 0) continue;
    Instance& b = instances_[static_cast<std::size_t>(target[a])];
    const VertexSet added = setDifference(segments[a].vertices, b.vertices);
    mergeInto(b, segments[a]);
    index_.add(static_cast<std::uint32_t>(target[a]), added.ids());
    ++stats.merged;
  }
  for (std::size_t a = 0; a < segments.size(); ++a) {
    if (target[a] >= 0 || bridging[a]) continue;
    index_.add(static_cast<std::uint32_t>(instances_.size()), segments[a].vertices.ids());
    instances_.push_back(std::move(segments[a]));
    ++stats.created;
  }
  return stats;
}

HeavyMergeReport Cgsm::heavyMerge(std::size_t frame) {
  HeavyMergeReport rep;
  rep.frame = frame;
  rep.instances_before = instances_.size();
  const auto& c = config_;
  // A. clean-up.
  denoiseInstances(instances_, *denoise_, static_cast<std::size_t>(c.denoise_min_points),
                   static_cast<std::size_t>(c.denoise_min_cluster));
  if (c.visibility_frames == "own")
    filterByOwnVisibility(instances_, frame_bits_, c.visibility_ratio);
  else
    filterByVisibility(instances_, visible_count_, c.visibility_ratio);
  filterBySize(instances_, c.min_vertices, c.median_filter);
  if (c.exclusive_dissimilar) {
    rep.exclusive_dropped = keepSharedWithMostDetections(instances_, c, vertex_count_, denoise_);
    if (rep.exclusive_dropped > 0) filterBySize(instances_, c.min_vertices, c.median_filter);
  }
  rep.after_cleanup = instances_.size();
  // B. under-segment removal.
  const auto deleted = undersegmentedInstances(instances_, c, vertex_count_);
  eraseIndices(instances_, deleted);
  rep.undersegment_deleted = deleted.size();
  // C. split.
  const SplitResult split = splitCentred(instances_, c, vertex_count_);
  std::vector<Instance> centred = select(instances_, split.centred);
  std::vector<Instance> rest = select(instances_, split.rest);
  instances_.clear();
  rep.centred_set = centred.size();
  rep.rest_set = rest.size();
  // D, E, F.
  const FrameVisibilityBits* seen = frame_bits_.empty() ? nullptr : &frame_bits_;
  rep.loop_centred = runMergeLoop(centred, c.loop_centred, c, denoise_, vertex_count_, seen);
  rep.loop_rest = runMergeLoop(rest, c.loop_rest, c, denoise_, vertex_count_, seen);
  for (auto& inst : centred) rest.push_back(std::move(inst));
  rep.loop_all = runMergeLoop(rest, c.loop_all, c, denoise_, vertex_count_, seen);
  instances_ = std::move(rest);
  index_.rebuild(instances_);
  rep.instances_after = instances_.size();
  return rep;
}

std::size_t Cgsm::finish() {
  const std::size_t before = instances_.size();
  const auto& c = config_;
  if (c.final_denoise)
    denoiseInstances(instances_, *denoise_, static_cast<std::size_t>(c.denoise_min_points),
                     static_cast<std::size_t>(c.denoise_min_cluster));
  if (c.final_visibility_ratio > 0)
    filterByVisibility(instances_, visible_count_, c.final_visibility_ratio);
  if (c.final_largest_component) {
#pragma omp parallel if (instances_.size() > 1)
    {
      SceneClusterer::Workspace ws;
#pragma omp for schedule(dynamic)
      for (long i = 0; i < static_cast<long>(instances_.size()); ++i) {
        Instance& inst = instances_[static_cast<std::size_t>(i)];
        if (inst.empty()) continue;
        const auto keep = largestClusterMask(*component_, inst.vertices, 1, 1, true, ws);
        if (!keep.empty()) keepVertices(inst, keep);
      }
    }
  }
  std::size_t w = 0;
  for (std::size_t i = 0; i < instances_.size(); ++i) {
    if (instances_[i].size() <= static_cast<std::size_t>(c.final_min_vertices)) continue;
    if (w != i) instances_[w] = std::move(instances_[i]);
    ++w;
  }
  instances_.resize(w);
  index_.rebuild(instances_);
  return before;
}

std::vector<Instance> Cgsm::takeInstances() {
  std::vector<Instance> out = std::move(instances_);
  instances_.clear();
  index_.rebuild(instances_);
  return out;
}

}  // namespace og
