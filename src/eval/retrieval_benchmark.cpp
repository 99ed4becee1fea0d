// Sr3D-style query generation from ground truth, and Acc@IoU evaluation.
#include "og/eval/retrieval_benchmark.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "og/core/error.hpp"
#include "og/query/room_walls.hpp"

namespace og {

namespace {

// splitmix64: small, seeded, the same on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n ? static_cast<std::size_t>(next() % n) : 0; }

 private:
  std::uint64_t state_;
};

Eigen::Vector2f xy(const Eigen::Vector3f& v) { return {v.x(), v.y()}; }

float xyOverlap(const Box3f& a, const Box3f& b) {
  const float ox = std::min(a.max().x(), b.max().x()) - std::max(a.min().x(), b.min().x());
  const float oy = std::min(a.max().y(), b.max().y()) - std::max(a.min().y(), b.min().y());
  return std::max(0.0f, ox) * std::max(0.0f, oy);
}

float centreDistance(const GroundTruthObject& a, const GroundTruthObject& b) {
  return (a.bbox.center() - b.bbox.center()).norm();
}

// Templates: {T} target, {A} (and {B}) anchors.
const std::vector<std::string>& templates(QueryRelation r) {
  static const std::map<QueryRelation, std::vector<std::string>> k{
      {QueryRelation::Closest,
       {"the {T} closest to the {A}", "find the {T} that is closest to the {A}",
        "choose the {T} that is nearest to the {A}", "select the {T} that is closer to the {A}"}},
      {QueryRelation::Farthest,
       {"the {T} farthest from the {A}", "find the {T} that is far from the {A}",
        "choose the {T} that is farthest away from the {A}"}},
      {QueryRelation::Between,
       {"the {T} between the {A} and the {B}",
        "choose the {T} that is in the middle of the {A} and the {B}",
        "find the {T} in between the {A} and the {B}"}},
      {QueryRelation::On,
       {"the {T} on the {A}", "select the {T} that is on top of the {A}",
        "find the {T} supported by the {A}"}},
      {QueryRelation::Under,
       {"the {T} under the {A}", "choose the {T} beneath the {A}",
        "select the {T} supporting the {A}"}},
      {QueryRelation::Above, {"the {T} above the {A}", "find the {T} that is over the {A}"}},
      {QueryRelation::Below, {"the {T} below the {A}", "find the {T} that is lower than the {A}"}},
      {QueryRelation::Left,
       {"the {T} to the left of the {A}", "find the {T} that is on the left side of the {A}"}},
      {QueryRelation::Right,
       {"the {T} to the right of the {A}", "find the {T} that is on the right side of the {A}"}},
      {QueryRelation::Front,
       {"the {T} in front of the {A}", "select the {T} that is at the front of the {A}"}},
      {QueryRelation::Behind,
       {"the {T} behind the {A}", "select the {T} that is at the back of the {A}"}},
      {QueryRelation::Near,
       {"the {T} next to the {A}", "find the {T} beside the {A}",
        "choose the {T} that is near the {A}"}},
      {QueryRelation::Inside, {"the {T} inside the {A}"}},
      {QueryRelation::Contains, {"the {T} that contains the {A}"}},
      {QueryRelation::Corner,
       {"the {T} in the corner", "find the {T} that is in the corner of the room",
        "choose the {T} closest to the corner"}},
      {QueryRelation::Middle,
       {"the {T} in the middle of the room", "select the {T} that is in the center of the room"}},
  };
  return k.at(r);
}

std::string fill(std::string text, const std::string& key, const std::string& value) {
  const auto at = text.find(key);
  if (at != std::string::npos) text.replace(at, key.size(), value);
  return text;
}

void clearUnknown(QueryPlan& plan) {
  plan.unknown = false;
  forEachSubPlan(plan, [](QueryPlan& sub) { clearUnknown(sub); });
}

struct Generator {
  const GroundTruthScene& scene;
  const QueryGeneratorConfig& c;
  RoomWalls walls;  // the ground truth's walls, for corner and middle

  bool supports(const GroundTruthObject& top, const GroundTruthObject& base) const {
    if (scene.has_support) return top.supported_by == base.id;
    const float area = (top.bbox.max().x() - top.bbox.min().x()) *
                       (top.bbox.max().y() - top.bbox.min().y());
    return std::abs(double(top.bbox.min().z()) - base.bbox.max().z()) <= c.support_gap &&
           top.bbox.center().z() > base.bbox.center().z() && area > 0 &&
           xyOverlap(top.bbox, base.bbox) >= c.support_overlap * area;
  }
  bool above(const GroundTruthObject& high, const GroundTruthObject& low) const {
    return double(high.bbox.min().z()) >= double(low.bbox.max().z()) - c.vertical_tolerance &&
           xyOverlap(high.bbox, low.bbox) > 0;
  }
  // Cosine of the horizontal offset x − y with dir; -2 when x and y are stacked (footprints
  // overlap and one is above the other) or, with `strict`, when their footprints overlap at all.
  float sideCos(const GroundTruthObject& x, const GroundTruthObject& y, const Eigen::Vector2f& dir,
                bool strict) const {
    if (xyOverlap(x.bbox, y.bbox) > 0) {
      const double tol = c.vertical_tolerance;
      const bool separated = double(x.bbox.min().z()) >= double(y.bbox.max().z()) - tol ||
                             double(x.bbox.max().z()) <= double(y.bbox.min().z()) + tol;
      if (strict || separated) return -2.0f;
    }
    const Eigen::Vector2f v = xy(x.bbox.center() - y.bbox.center());
    return v.norm() > 0 ? v.dot(dir) / v.norm() : -2.0f;
  }
  static float segmentCost(const GroundTruthObject& t, const GroundTruthObject& a,
                           const GroundTruthObject& b, bool* inside) {
    const Eigen::Vector2f p = xy(a.bbox.center()), q = xy(b.bbox.center()), x = xy(t.bbox.center());
    const Eigen::Vector2f s = q - p;
    const float len2 = s.squaredNorm();
    const float u = len2 > 0 ? (x - p).dot(s) / len2 : 0.0f;
    const float cost = (x - (p + std::clamp(u, 0.0f, 1.0f) * s)).norm();
    if (inside) *inside = u > 0 && u < 1 && cost <= 0.5f * std::sqrt(len2);
    return cost;
  }

  // The relation holds for t and for no distractor.
  bool valid(QueryRelation r, const GroundTruthObject& t, const std::vector<const GroundTruthObject*>& ds,
             const GroundTruthObject& a, const GroundTruthObject* b) const {
    const float m = static_cast<float>(c.distance_margin);
    auto none = [&](auto pred) {
      return std::none_of(ds.begin(), ds.end(), [&](const GroundTruthObject* d) { return pred(*d); });
    };
    switch (r) {
      case QueryRelation::Closest: {
        const float dt = centreDistance(t, a);
        return none([&](const GroundTruthObject& d) { return centreDistance(d, a) < dt + m; });
      }
      case QueryRelation::Farthest: {
        const float dt = centreDistance(t, a);
        return none([&](const GroundTruthObject& d) { return centreDistance(d, a) + m > dt; });
      }
      case QueryRelation::Between: {
        bool inside = false;
        const float ct = segmentCost(t, a, *b, &inside);
        return inside && none([&](const GroundTruthObject& d) {
                 return segmentCost(d, a, *b, nullptr) < ct + m;
               });
      }
      case QueryRelation::On:
        return supports(t, a) && none([&](const GroundTruthObject& d) { return supports(d, a); });
      case QueryRelation::Under:
        return supports(a, t) && none([&](const GroundTruthObject& d) { return supports(a, d); });
      case QueryRelation::Above:
        return above(t, a) && none([&](const GroundTruthObject& d) { return above(d, a); });
      case QueryRelation::Below:
        return above(a, t) && none([&](const GroundTruthObject& d) { return above(a, d); });
      case QueryRelation::Left:
      case QueryRelation::Right:
      case QueryRelation::Front:
      case QueryRelation::Behind: {
        const Eigen::Vector2f dir = r == QueryRelation::Left    ? Eigen::Vector2f(-1, 0)
                                    : r == QueryRelation::Right ? Eigen::Vector2f(1, 0)
                                    : r == QueryRelation::Front ? Eigen::Vector2f(0, -1)
                                                                : Eigen::Vector2f(0, 1);
        if (centreDistance(t, a) > c.max_direction_distance) return false;
        return sideCos(t, a, dir, true) >= c.direction_cos && none([&](const GroundTruthObject& d) {
                 return sideCos(d, a, dir, false) >= c.distractor_cos;
               });
      }
      case QueryRelation::Near: {
        const float dt = static_cast<float>(boxDistance(t.bbox, a.bbox));
        return dt <= c.near_distance && none([&](const GroundTruthObject& d) {
                 return boxDistance(d.bbox, a.bbox) < dt + m;
               });
      }
      case QueryRelation::Inside:
        return a.bbox.contains(t.bbox) &&
               none([&](const GroundTruthObject& d) { return a.bbox.contains(d.bbox); });
      case QueryRelation::Contains:
        return t.bbox.contains(a.bbox) &&
               none([&](const GroundTruthObject& d) { return d.bbox.contains(a.bbox); });
      case QueryRelation::Corner: {
        const float ct = walls.cornerDistance(t.bbox);
        return ct <= c.near_distance && none([&](const GroundTruthObject& d) {
                 return walls.cornerDistance(d.bbox) < ct + m;
               });
      }
      case QueryRelation::Middle: {
        const float mt = walls.wallDistance(t.bbox);
        return std::isfinite(mt) && none([&](const GroundTruthObject& d) {
                 return walls.wallDistance(d.bbox) + m > mt;
               });
      }
    }
    return false;
  }
};

}  // namespace

void QueryGeneratorConfig::validate() const {
  configCheck(max_queries >= 0, "max_queries must be >= 0");
  configCheck(max_per_relation >= 0, "max_per_relation must be >= 0");
  configCheck(!relations.empty(), "relations must not be empty");
  for (const auto& r : relations)
    configCheck(relationFromName(r).has_value(), "relations: unknown relation '" + r + "'");
  configCheck(distance_margin >= 0, "distance_margin must be >= 0");
  configCheck(near_distance >= 0, "near_distance must be >= 0");
  configCheck(direction_cos > -1 && direction_cos <= 1, "direction_cos must be in (-1, 1]");
  configCheck(distractor_cos <= direction_cos, "distractor_cos must be <= direction_cos");
  configCheck(max_direction_distance > 0, "max_direction_distance must be > 0");
  configCheck(support_gap >= 0, "support_gap must be >= 0");
  configCheck(support_overlap > 0 && support_overlap <= 1, "support_overlap must be in (0, 1]");
  configCheck(vertical_tolerance >= 0, "vertical_tolerance must be >= 0");
}

std::vector<std::string> sceneClassNames(const GroundTruthScene& scene) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& o : scene.objects)
    if (!canonicalNoun(o.label).empty() && seen.insert(canonicalNoun(o.label)).second)
      out.push_back(o.label);
  return out;
}

std::vector<BenchmarkQuery> generateQueries(const GroundTruthScene& scene,
                                            const QueryGeneratorConfig& config) {
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw InputError(std::string("query generator config: ") + e.what());
  }
  std::set<std::string> excluded;
  for (const auto& e : config.excluded_classes) excluded.insert(canonicalNoun(e));
  // Usable objects by class, in id order.
  std::vector<const GroundTruthObject*> objects;
  for (const auto& o : scene.objects)
    if (!o.bbox.isEmpty() && !canonicalNoun(o.label).empty() && !excluded.count(canonicalNoun(o.label)))
      objects.push_back(&o);
  std::sort(objects.begin(), objects.end(),
            [](const GroundTruthObject* a, const GroundTruthObject* b) { return a->id < b->id; });
  std::map<std::string, std::vector<const GroundTruthObject*>> by_class;
  for (const auto* o : objects) by_class[canonicalNoun(o->label)].push_back(o);
  std::vector<const GroundTruthObject*> targets, anchors;
  for (const auto* o : objects) {
    const auto n = by_class[canonicalNoun(o->label)].size();
    if (n >= 2) targets.push_back(o);
    if (n == 1) anchors.push_back(o);
  }

  std::vector<Box3f> wall_boxes;
  for (const auto& o : scene.objects)
    if (canonicalNoun(o.label) == "wall" && !o.bbox.isEmpty()) wall_boxes.push_back(o.bbox);
  const Generator gen{scene, config, RoomWalls::fromBoxes(wall_boxes)};
  std::vector<std::vector<BenchmarkQuery>> per_relation;
  for (std::size_t ri = 0; ri < config.relations.size(); ++ri) {
    const QueryRelation rel = *relationFromName(config.relations[ri]);
    Rng rng(config.seed * 0x100000001B3ull + ri + 1);
    std::vector<BenchmarkQuery> found;
    for (const auto* t : targets) {
      std::vector<const GroundTruthObject*> ds;
      for (const auto* d : by_class[canonicalNoun(t->label)])
        if (d != t) ds.push_back(d);
      auto add = [&](const GroundTruthObject* a, const GroundTruthObject* b) {
        BenchmarkQuery q;
        q.relation = rel;
        q.target_id = t->id;
        std::vector<QueryPlan> anchor_plans;
        if (a) {
          q.anchor_ids.push_back(a->id);
          anchor_plans.push_back(targetPlan(a->label));
        }
        if (b) {
          q.anchor_ids.push_back(b->id);
          anchor_plans.push_back(targetPlan(b->label));
        }
        for (const auto* d : ds) q.distractor_ids.push_back(d->id);
        q.plan = relationPlan(t->label, rel, std::move(anchor_plans));
        found.push_back(std::move(q));
      };
      if (isRoomRelation(rel)) {  // the walls are the reference
        if (gen.valid(rel, *t, ds, *t, nullptr)) add(nullptr, nullptr);
        continue;
      }
      for (std::size_t i = 0; i < anchors.size(); ++i) {
        const auto* a = anchors[i];
        if (rel == QueryRelation::Between) {
          for (std::size_t j = i + 1; j < anchors.size(); ++j)
            if (gen.valid(rel, *t, ds, *a, anchors[j])) add(a, anchors[j]);
        } else if (gen.valid(rel, *t, ds, *a, nullptr)) {
          add(a, nullptr);
        }
      }
    }
    // Shuffle (Fisher–Yates), cap, then pick a template per query.
    for (std::size_t i = found.size(); i > 1; --i) std::swap(found[i - 1], found[rng.below(i)]);
    if (config.max_per_relation > 0 && found.size() > static_cast<std::size_t>(config.max_per_relation))
      found.resize(static_cast<std::size_t>(config.max_per_relation));
    const auto& forms = templates(rel);
    for (auto& q : found) {
      std::string u = fill(forms[rng.below(forms.size())], "{T}", q.plan.target);
      if (!q.plan.anchors.empty()) u = fill(u, "{A}", q.plan.anchors[0].target);
      if (q.plan.anchors.size() > 1) u = fill(u, "{B}", q.plan.anchors[1].target);
      q.utterance = std::move(u);
    }
    per_relation.push_back(std::move(found));
  }
  // Relations take turns.
  std::vector<BenchmarkQuery> out;
  const std::size_t limit = config.max_queries > 0 ? static_cast<std::size_t>(config.max_queries)
                                                   : std::numeric_limits<std::size_t>::max();
  for (std::size_t round = 0; out.size() < limit; ++round) {
    bool any = false;
    for (auto& list : per_relation) {
      if (round < list.size() && out.size() < limit) {
        out.push_back(std::move(list[round]));
        any = true;
      }
    }
    if (!any) break;
  }
  return out;
}

float boxIoU(const Box3f& a, const Box3f& b) {
  if (a.isEmpty() || b.isEmpty() || !a.intersects(b)) return 0.0f;
  const double inter = a.intersection(b).volume();
  const double uni = double(a.volume()) + double(b.volume()) - inter;
  return uni > 0 ? static_cast<float>(inter / uni) : 0.0f;
}

RetrievalEvaluation evaluateRetrieval(const Retriever& retriever, const GroundTruthScene& scene,
                                      const std::vector<BenchmarkQuery>& queries) {
  std::vector<std::string> vocabulary = retriever.vocabulary();
  {
    std::set<std::string> seen;
    for (const auto& v : vocabulary) seen.insert(canonicalNoun(v));
    for (const auto& name : sceneClassNames(scene))
      if (seen.insert(canonicalNoun(name)).second) vocabulary.push_back(name);
  }
  const QueryParser parser(vocabulary);
  std::map<std::uint32_t, const GroundTruthObject*> by_id;
  for (const auto& o : scene.objects) by_id[o.id] = &o;

  // Whether the engine locates an anchor: its candidate set for the anchor's noun holds a node
  // on the anchor (cached per anchor; many queries share one).
  std::map<std::uint32_t, bool> anchor_found;
  auto locates = [&](std::uint32_t id, std::size_t k) {
    if (auto it = anchor_found.find(id); it != anchor_found.end()) return it->second;
    const auto anchor = by_id.find(id);
    if (anchor == by_id.end())
      throw InputError(scene.source, fmt::format("query {}: anchor id {} is not an object", k, id));
    bool found = false;
    try {
      for (const RankedNode& n : retriever.execute(targetPlan(anchor->second->label)).ranked)
        found = found || (n.candidate && boxIoU(n.bbox, anchor->second->bbox) >= kAnchorFoundIoU);
    } catch (const InputError&) {  // a noun the encoder cannot encode: not located
    }
    return anchor_found[id] = found;
  };

  RetrievalEvaluation ev;
  std::map<QueryRelation, RetrievalTally> tallies;
  for (std::size_t k = 0; k < queries.size(); ++k) {
    const BenchmarkQuery& q = queries[k];
    QueryEvaluation r;
    r.query = k;
    const auto target = by_id.find(q.target_id);
    if (target == by_id.end())
      throw InputError(scene.source, fmt::format("query {}: target id {} is not an object", k, q.target_id));
    for (const GraphNode& n : retriever.graph().nodes)
      r.best_iou = std::max(r.best_iou, boxIoU(n.bbox, target->second->bbox));
    for (const std::uint32_t a : q.anchor_ids) r.anchors_found = locates(a, k) && r.anchors_found;
    const ParseResult parsed = parser.parse(q.utterance);
    if (!parsed.ok()) {
      r.failure = "not understood: " + parsed.failure().reason;
    } else {
      r.parsed = true;
      QueryPlan plan = parsed.plan();
      clearUnknown(plan);
      r.plan_matches = plan == q.plan;
      try {
        const Answer answer = retriever.execute(parsed.plan());
        if (!answer.empty()) {
          r.answer_id = answer.best().id;
          r.iou = boxIoU(answer.best().bbox, target->second->bbox);
        } else {
          r.failure = "no answer";
        }
      } catch (const InputError& e) {
        r.failure = e.what();
      }
    }
    for (RetrievalTally* t : {&ev.overall, &tallies[q.relation]}) {
      ++t->queries;
      t->parsed += r.parsed;
      t->plan_matches += r.plan_matches;
      t->hits_010 += r.iou >= 0.1f;
      t->hits_025 += r.iou >= 0.25f;
      t->oracle_010 += r.best_iou >= 0.1f;
      t->oracle_025 += r.best_iou >= 0.25f;
      t->anchor_missing_010 += !r.anchors_found && r.best_iou >= 0.1f && r.iou < 0.1f;
      t->anchor_missing_025 += !r.anchors_found && r.best_iou >= 0.25f && r.iou < 0.25f;
    }
    ev.results.push_back(std::move(r));
  }
  for (QueryRelation rel : allRelations())
    if (auto it = tallies.find(rel); it != tallies.end())
      ev.per_relation.emplace_back(std::string(relationName(rel)), it->second);
  return ev;
}

namespace {
nlohmann::json tallyJson(const RetrievalTally& t) {
  return {{"queries", t.queries},       {"parsed", t.parsed},   {"plan_matches", t.plan_matches},
          {"coverage", t.coverage()},   {"acc_010", t.acc010()}, {"acc_025", t.acc025()},
          {"hits_010", t.hits_010},     {"hits_025", t.hits_025},
          {"bound_010", t.bound010()},  {"bound_025", t.bound025()},
          {"anchored_bound_010", t.anchoredBound010()},
          {"anchored_bound_025", t.anchoredBound025()},
          {"anchor_missing_010", t.anchor_missing_010},
          {"anchor_missing_025", t.anchor_missing_025}};
}
}  // namespace

nlohmann::json toJson(const RetrievalEvaluation& ev, const std::vector<BenchmarkQuery>& queries) {
  nlohmann::json j;
  j["overall"] = tallyJson(ev.overall);
  j["per_relation"] = nlohmann::json::object();
  for (const auto& [name, t] : ev.per_relation) j["per_relation"][name] = tallyJson(t);
  j["queries"] = nlohmann::json::array();
  for (const QueryEvaluation& r : ev.results) {
    const BenchmarkQuery& q = queries.at(r.query);
    nlohmann::json e{{"utterance", q.utterance},
                     {"relation", relationName(q.relation)},
                     {"target_id", q.target_id},
                     {"anchor_ids", q.anchor_ids},
                     {"distractor_ids", q.distractor_ids},
                     {"parsed", r.parsed},
                     {"plan_matches", r.plan_matches},
                     {"iou", r.iou},
                     {"best_iou", r.best_iou},
                     {"anchors_found", r.anchors_found}};
    e["answer_id"] = r.answer_id ? nlohmann::json(*r.answer_id) : nlohmann::json(nullptr);
    if (!r.failure.empty()) e["failure"] = r.failure;
    j["queries"].push_back(std::move(e));
  }
  return j;
}

std::string formatRetrievalTable(const RetrievalEvaluation& ev) {
  std::string s = fmt::format("{:<10} {:>7} {:>8} {:>8} {:>9}   {:>16}   {:>16}\n", "relation",
                              "queries", "parsed", "Acc@0.1", "Acc@0.25", "bound 0.1 / 0.25",
                              "anchored 0.1 / 0.25");
  auto row = [&](const std::string& name, const RetrievalTally& t) {
    s += fmt::format("{:<10} {:>7} {:>7.0f}% {:>8.3f} {:>9.3f}   {:>7.3f} / {:.3f}   {:>10.3f} / {:.3f}\n",
                     name, t.queries, 100 * t.coverage(), t.acc010(), t.acc025(), t.bound010(),
                     t.bound025(), t.anchoredBound010(), t.anchoredBound025());
  };
  for (const auto& [name, t] : ev.per_relation) row(name, t);
  row("overall", ev.overall);
  return s;
}

}  // namespace og
