#include "og/eval/instance_ap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "og/core/config.hpp"
#include "og/core/error.hpp"

namespace og {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Match {
  std::size_t other = 0;  // pred (global) index for a GT, GT (scene-local) index for a pred
  std::size_t intersection = 0;
};

struct GtInst {
  std::size_t label = 0;  // slot in the evaluated class list
  std::size_t vert_count = 0;
  std::vector<Match> matched_pred;  // in prediction order
};

struct PredInst {
  std::size_t label = 0;
  std::size_t vert_count = 0;
  double confidence = 0.0;
  std::size_t void_intersection = 0;
  std::vector<Match> matched_gt;  // in GT order
};

struct SceneMatches {
  std::vector<GtInst> gts;                          // instance-id order
  std::vector<std::vector<std::size_t>> gt_by_label;    // label → GT indices
  std::vector<std::vector<std::size_t>> pred_by_label;  // label → global pred indices
};

double overlapOf(std::size_t intersection, std::size_t gt_count, std::size_t pred_count) {
  return static_cast<double>(intersection) /
         static_cast<double>(gt_count + pred_count - intersection);
}

}  // namespace

void InstanceEvalConfig::validate() const {
  configCheck(min_region_size >= 0, "min_region_size must be >= 0");
  configCheck(agnostic_ground_truth == "paper" || agnostic_ground_truth == "benchmark",
              "agnostic_ground_truth must be \"paper\" or \"benchmark\"");
}

const std::vector<double>& evaluatorOverlaps() {
  // numpy's arange fills start + i * (x[1] - x[0]) with x[1] = start + step.
  static const std::vector<double> overlaps = [] {
    const double start = 0.5, delta = (start + 0.05) - start;
    std::vector<double> o;
    for (int i = 0; i < 9; ++i) o.push_back(start + i * delta);
    o.push_back(0.25);
    return o;
  }();
  return overlaps;
}

double evaluatorAveragePrecision(std::span<const double> scores,
                                 std::span<const std::uint8_t> is_true,
                                 std::size_t hard_false_negatives) {
  if (scores.size() != is_true.size())
    throw std::invalid_argument("evaluatorAveragePrecision: scores and flags differ in length");
  const std::size_t n = scores.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return scores[a] < scores[b]; });
  std::vector<double> sorted(n);
  std::vector<std::size_t> cumsum(n);
  std::size_t running = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sorted[i] = scores[order[i]];
    running += is_true[order[i]] != 0 ? 1 : 0;
    cumsum[i] = running;
  }
  std::vector<std::size_t> unique_first;  // first index of each distinct score
  for (std::size_t i = 0; i < n; ++i)
    if (i == 0 || sorted[i] != sorted[i - 1]) unique_first.push_back(i);
  const std::size_t num_true = n > 0 ? cumsum[n - 1] : 0;
  std::vector<double> precision(unique_first.size() + 1), recall(unique_first.size() + 1);
  for (std::size_t r = 0; r < unique_first.size(); ++r) {
    const std::size_t idx = unique_first[r];
    const std::size_t below = idx > 0 ? cumsum[idx - 1] : 0;
    const double tp = static_cast<double>(num_true - below);
    const double fp = static_cast<double>(n - idx) - tp;
    const double fn = static_cast<double>(below + hard_false_negatives);
    precision[r] = tp / (tp + fp);
    recall[r] = tp / (tp + fn);
  }
  // The artificial first point of the curve.
  precision.back() = 1.0;
  recall.back() = 0.0;
  // stepWidths = convolve([r0, r0, r1, …, rU, 0], [-0.5, 0, 0.5], 'valid').
  std::vector<double> padded;
  padded.reserve(recall.size() + 2);
  padded.push_back(recall.front());
  padded.insert(padded.end(), recall.begin(), recall.end());
  padded.push_back(0.0);
  double ap = 0.0;
  for (std::size_t j = 0; j < precision.size(); ++j)
    ap += precision[j] * (0.5 * padded[j] - 0.5 * padded[j + 2]);
  return ap;
}

namespace {

// The evaluated classes (labels) and each class id's slot among them.
struct EvaluatedLabels {
  std::vector<ClassInfo> labels;
  std::unordered_map<std::uint32_t, std::size_t> slot_of_class;
  bool class_agnostic = false;

  // The slot of a class id; nullopt for a class outside the evaluation.
  std::optional<std::size_t> of(std::uint32_t class_id) const {
    if (class_agnostic) return 0;
    auto it = slot_of_class.find(class_id);
    if (it == slot_of_class.end()) return std::nullopt;
    return it->second;
  }
};

bool isExcluded(const InstanceEvalConfig& config, const std::string& name) {
  return std::find(config.exclude_classes.begin(), config.exclude_classes.end(), name) !=
         config.exclude_classes.end();
}

// One "object" label when class-agnostic, else the table's classes less the excluded ones.
EvaluatedLabels evaluatedLabels(const ClassTable& table, const InstanceEvalConfig& config) {
  EvaluatedLabels e;
  e.class_agnostic = config.class_agnostic;
  if (config.class_agnostic) {
    e.labels.push_back({0, "object"});
  } else {
    for (const auto& c : table.classes())
      if (!isExcluded(config, c.name)) e.labels.push_back(c);
  }
  for (std::size_t l = 0; l < e.labels.size(); ++l) e.slot_of_class.emplace(e.labels[l].id, l);
  return e;
}

// A result with one named, still empty entry per evaluated class.
InstanceApResult emptyResult(std::size_t scenes, const std::vector<ClassInfo>& labels) {
  InstanceApResult result;
  result.scenes = scenes;
  result.classes.resize(labels.size());
  for (std::size_t l = 0; l < labels.size(); ++l) {
    result.classes[l].id = labels[l].id;
    result.classes[l].name = labels[l].name;
  }
  return result;
}

// The authors' class-agnostic ground truth: gt_ids % 1000 + 2000, so every id (the
// unannotated 0 included) is an instance of the one class. Shifted by one here, as 0
// means "no instance" below; the order of the ids is kept.
std::vector<std::uint32_t> paperAgnosticIds(std::span<const std::uint32_t> gt_instance) {
  std::vector<std::uint32_t> ids(gt_instance.size());
  for (std::size_t v = 0; v < gt_instance.size(); ++v) ids[v] = gt_instance[v] % 1000 + 1;
  return ids;
}

// The label of GT instance `id`; nullopt when its class is outside the evaluation (void).
std::optional<std::size_t> gtLabel(const InstanceScene& scene, std::uint32_t id,
                                   bool paper_agnostic, const EvaluatedLabels& labels,
                                   const ClassTable& table, const InstanceEvalConfig& config) {
  if (paper_agnostic) return 0;
  if (config.class_agnostic) {
    // Every instance of an evaluated class (an unknown class counts): excluded ones are void.
    std::optional<std::size_t> label = 0;
    auto it = scene.gt_class.find(id);
    if (it != scene.gt_class.end() && table.contains(it->second) &&
        isExcluded(config, table.nameOf(it->second)))
      label.reset();
    return label;
  }
  if (auto it = scene.gt_class.find(id); it != scene.gt_class.end()) return labels.of(it->second);
  return std::nullopt;
}

// Adds the scene's evaluated GT instances to m in instance-id order; returns per vertex its GT
// index or -1 (void).
std::vector<std::int64_t> collectGroundTruth(const InstanceScene& scene,
                                             std::span<const std::uint32_t> gt_ids,
                                             bool paper_agnostic, const EvaluatedLabels& labels,
                                             const ClassTable& table,
                                             const InstanceEvalConfig& config, SceneMatches& m) {
  std::map<std::uint32_t, std::size_t> counts;
  for (auto id : gt_ids)
    if (id != 0) ++counts[id];
  std::unordered_map<std::uint32_t, std::size_t> gt_index;
  for (const auto& [id, count] : counts) {
    const std::optional<std::size_t> label =
        gtLabel(scene, id, paper_agnostic, labels, table, config);
    if (!label) continue;  // a class outside the evaluation: its vertices are void
    gt_index.emplace(id, m.gts.size());
    m.gt_by_label[*label].push_back(m.gts.size());
    m.gts.push_back({*label, count, {}});
  }
  std::vector<std::int64_t> gt_of_vertex(gt_ids.size(), -1);
  for (std::size_t v = 0; v < gt_ids.size(); ++v) {
    auto it = gt_index.find(gt_ids[v]);
    if (it != gt_index.end()) gt_of_vertex[v] = static_cast<std::int64_t>(it->second);
  }
  return gt_of_vertex;
}

// Appends the scene's kept predictions to `preds`, each with its intersections with the GT
// instances of its label (recorded on both sides) and with void.
void matchPredictionsToGroundTruth(const InstanceScene& scene,
                                   const std::vector<std::int64_t>& gt_of_vertex,
                                   const EvaluatedLabels& labels, std::size_t min_size,
                                   SceneMatches& m, std::vector<PredInst>& preds) {
  const std::size_t nv = gt_of_vertex.size();
  std::vector<std::size_t> inter(m.gts.size(), 0);
  std::vector<std::size_t> touched;
  for (std::size_t k = 0; k < scene.predictions.size(); ++k) {
    const InstancePrediction& p = scene.predictions[k];
    const auto label = labels.of(p.class_id);
    if (!label) continue;
    if (p.vertices.size() < min_size) continue;
    if (!p.vertices.empty() && p.vertices[p.vertices.size() - 1] >= nv)
      throw InputError("scene " + scene.name + ": prediction " + std::to_string(k) +
                       " has vertex " + std::to_string(p.vertices[p.vertices.size() - 1]) +
                       " but the scene has " + std::to_string(nv) + " vertices");
    PredInst pi;
    pi.label = *label;
    pi.vert_count = p.vertices.size();
    pi.confidence = p.confidence;
    touched.clear();
    for (VertexId v : p.vertices) {
      const std::int64_t g = gt_of_vertex[v];
      if (g < 0) {
        ++pi.void_intersection;
        continue;
      }
      const auto gu = static_cast<std::size_t>(g);
      if (m.gts[gu].label != *label) continue;
      if (inter[gu]++ == 0) touched.push_back(gu);
    }
    std::sort(touched.begin(), touched.end());  // GT order
    const std::size_t global = preds.size();
    for (std::size_t gu : touched) {
      pi.matched_gt.push_back({gu, inter[gu]});
      m.gts[gu].matched_pred.push_back({global, inter[gu]});
      inter[gu] = 0;
    }
    m.pred_by_label[*label].push_back(global);
    preds.push_back(std::move(pi));
  }
}

// One scene's GT instances and predictions, matched (assign_instances_for_scan); the
// predictions are appended to `preds`, which all scenes share.
SceneMatches assignInstances(const InstanceScene& scene, const EvaluatedLabels& labels,
                             const ClassTable& table, const InstanceEvalConfig& config,
                             std::size_t min_size, std::vector<PredInst>& preds) {
  SceneMatches m;
  m.gt_by_label.resize(labels.labels.size());
  m.pred_by_label.resize(labels.labels.size());
  const bool paper_agnostic = config.class_agnostic && config.agnostic_ground_truth == "paper";
  std::vector<std::uint32_t> paper_ids;
  if (paper_agnostic) paper_ids = paperAgnosticIds(scene.gt_instance);
  const std::span<const std::uint32_t> gt_ids =
      paper_agnostic ? std::span<const std::uint32_t>(paper_ids) : scene.gt_instance;
  const std::vector<std::int64_t> gt_of_vertex =
      collectGroundTruth(scene, gt_ids, paper_agnostic, labels, table, config, m);
  matchPredictionsToGroundTruth(scene, gt_of_vertex, labels, min_size, m, preds);
  return m;
}

// Adds a scene's kept predictions and large enough GT instances to the per-class counts.
void countInstances(const SceneMatches& m, std::size_t min_size, InstanceApResult& result) {
  for (std::size_t l = 0; l < result.classes.size(); ++l) {
    result.classes[l].predictions += m.pred_by_label[l].size();
    for (std::size_t g : m.gt_by_label[l])
      if (m.gts[g].vert_count >= min_size) ++result.classes[l].gt_instances;
  }
}

// The scored true and false positives of one class at one overlap, over all scenes.
struct PrecisionRecallInput {
  std::vector<double> y_score;
  std::vector<std::uint8_t> y_true;
  std::size_t hard_fn = 0;
  bool has_gt = false, has_pred = false;
};

// A scene's GT instances of the label with at least min_size vertices.
std::vector<std::size_t> evaluatedGts(const SceneMatches& m, std::size_t label,
                                      std::size_t min_size) {
  std::vector<std::size_t> gts;
  for (std::size_t g : m.gt_by_label[label])
    if (m.gts[g].vert_count >= min_size) gts.push_back(g);
  return gts;
}

// Matches each GT instance to the unvisited predictions overlapping it by more than th: the
// first is a true positive, the lower score of any further one a false positive, none a hard
// false negative.
void addGroundTruthMatches(const SceneMatches& m, const std::vector<std::size_t>& gts,
                           const std::vector<PredInst>& preds, double th,
                           std::vector<char>& visited, PrecisionRecallInput& in) {
  std::vector<std::uint8_t> cur_true(gts.size(), 1), cur_match(gts.size(), 0);
  std::vector<double> cur_score(gts.size(), -std::numeric_limits<double>::infinity());
  for (std::size_t gi = 0; gi < gts.size(); ++gi) {
    const GtInst& gt = m.gts[gts[gi]];
    bool found = false;
    for (const Match& mp : gt.matched_pred) {
      if (visited[mp.other]) continue;
      const PredInst& pred = preds[mp.other];
      if (overlapOf(mp.intersection, gt.vert_count, pred.vert_count) <= th) continue;
      if (cur_match[gi]) {
        // A second match: the lower score becomes a false positive.
        const double hi = std::max(cur_score[gi], pred.confidence);
        const double lo = std::min(cur_score[gi], pred.confidence);
        cur_score[gi] = hi;
        cur_true.push_back(0);
        cur_score.push_back(lo);
        cur_match.push_back(1);
      } else {
        found = true;
        cur_match[gi] = 1;
        cur_score[gi] = pred.confidence;
        visited[mp.other] = 1;
      }
    }
    if (!found) ++in.hard_fn;
  }
  for (std::size_t i = 0; i < cur_true.size(); ++i)
    if (cur_match[i]) {
      in.y_true.push_back(cur_true[i]);
      in.y_score.push_back(cur_score[i]);
    }
}

// Unmatched predictions are false positives unless they mostly cover void/small GT.
void addUnmatchedPredictions(const SceneMatches& m, const std::vector<std::size_t>& label_preds,
                             const std::vector<PredInst>& preds, double th, std::size_t min_size,
                             PrecisionRecallInput& in) {
  for (std::size_t p : label_preds) {
    const PredInst& pred = preds[p];
    bool found_gt = false;
    for (const Match& mg : pred.matched_gt)
      if (overlapOf(mg.intersection, m.gts[mg.other].vert_count, pred.vert_count) > th) {
        found_gt = true;
        break;
      }
    if (found_gt) continue;
    std::size_t num_ignore = pred.void_intersection;
    for (const Match& mg : pred.matched_gt)
      if (m.gts[mg.other].vert_count < min_size) num_ignore += mg.intersection;
    const double proportion_ignore =
        static_cast<double>(num_ignore) / static_cast<double>(pred.vert_count);
    if (proportion_ignore <= th) {
      in.y_true.push_back(0);
      in.y_score.push_back(pred.confidence);
    }
  }
}

// One class's AP at overlap threshold th: NaN without GT, 0 with GT but no predictions.
// `visited` marks the predictions already matched at this threshold (by earlier classes too).
double apAtOverlap(const std::vector<SceneMatches>& matches, const std::vector<PredInst>& preds,
                   std::size_t label, double th, std::size_t min_size,
                   std::vector<char>& visited) {
  PrecisionRecallInput in;
  for (const SceneMatches& m : matches) {
    const std::vector<std::size_t> gts = evaluatedGts(m, label, min_size);
    in.has_gt = in.has_gt || !gts.empty();
    in.has_pred = in.has_pred || !m.pred_by_label[label].empty();
    addGroundTruthMatches(m, gts, preds, th, visited, in);
    addUnmatchedPredictions(m, m.pred_by_label[label], preds, th, min_size, in);
  }
  double ap = kNaN;
  if (in.has_gt && in.has_pred) {
    ap = evaluatorAveragePrecision(in.y_score, in.y_true, in.hard_fn);
  } else if (in.has_gt) {
    ap = 0.0;
  }
  return ap;
}

// Every class's AP at every evaluator overlap (evaluate_matches).
void evaluateMatches(const std::vector<SceneMatches>& matches, const std::vector<PredInst>& preds,
                     std::size_t min_size, InstanceApResult& result) {
  const auto& overlaps = evaluatorOverlaps();
  for (auto& c : result.classes) c.ap_per_overlap.assign(overlaps.size(), kNaN);
  std::vector<char> visited(preds.size());
  for (std::size_t oi = 0; oi < overlaps.size(); ++oi) {
    const double th = overlaps[oi];
    std::fill(visited.begin(), visited.end(), 0);
    for (std::size_t li = 0; li < result.classes.size(); ++li)
      result.classes[li].ap_per_overlap[oi] =
          apAtOverlap(matches, preds, li, th, min_size, visited);
  }
}

// Per-class AP (mean over 0.5:0.95), AP50, AP25 and their means over the classes with an AP
// (compute_averages).
void computeAverages(InstanceApResult& result) {
  const auto& overlaps = evaluatorOverlaps();
  double sum = 0.0, sum50 = 0.0, sum25 = 0.0;
  std::size_t counted = 0;
  for (auto& c : result.classes) {
    double s = 0.0;
    for (std::size_t oi = 0; oi + 1 < overlaps.size(); ++oi) s += c.ap_per_overlap[oi];
    c.ap = s / static_cast<double>(overlaps.size() - 1);
    c.ap50 = c.ap_per_overlap[0];
    c.ap25 = c.ap_per_overlap.back();
    if (std::isnan(c.ap)) continue;
    sum += c.ap;
    sum50 += c.ap50;
    sum25 += c.ap25;
    ++counted;
  }
  const double n = static_cast<double>(counted);
  result.ap = counted ? sum / n : kNaN;
  result.ap50 = counted ? sum50 / n : kNaN;
  result.ap25 = counted ? sum25 / n : kNaN;
}

}  // namespace

InstanceApResult evaluateInstances(std::span<const InstanceScene> scenes, const ClassTable& table,
                                   const InstanceEvalConfig& config) {
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw InputError(std::string("instance evaluation config: ") + e.what());
  }
  const auto min_size = static_cast<std::size_t>(config.min_region_size);
  const EvaluatedLabels labels = evaluatedLabels(table, config);
  InstanceApResult result = emptyResult(scenes.size(), labels.labels);
  std::vector<PredInst> preds;  // every scene's, in scene order
  std::vector<SceneMatches> matches(scenes.size());
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    matches[s] = assignInstances(scenes[s], labels, table, config, min_size, preds);
    countInstances(matches[s], min_size, result);
  }
  evaluateMatches(matches, preds, min_size, result);
  computeAverages(result);
  return result;
}

}  // namespace og
