#include "og/query/retrieval.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <set>
#include <span>
#include <unordered_map>
#include <stdexcept>

#include "og/core/error.hpp"
#include "og/query/room_walls.hpp"

namespace og {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Between uses the best this many nodes of each anchor (pairs grow with its square).
constexpr std::size_t kMaxBetweenAnchors = 16;

// ---------------------------------------------------------------------------------------------
// Box geometry (horizontal = xy, z up)

float xyArea(const Box3f& b) {
  return std::max(0.0f, b.max().x() - b.min().x()) * std::max(0.0f, b.max().y() - b.min().y());
}

float xyOverlap(const Box3f& a, const Box3f& b) {
  const float ox = std::min(a.max().x(), b.max().x()) - std::max(a.min().x(), b.min().x());
  const float oy = std::min(a.max().y(), b.max().y()) - std::max(a.min().y(), b.min().y());
  return std::max(0.0f, ox) * std::max(0.0f, oy);
}

bool xyIntersect(const Box3f& a, const Box3f& b) {
  return a.min().x() <= b.max().x() && b.min().x() <= a.max().x() && a.min().y() <= b.max().y() &&
         b.min().y() <= a.max().y();
}

float xyDistance(const Box3f& a, const Box3f& b) {
  const float dx = std::max({0.0f, a.min().x() - b.max().x(), b.min().x() - a.max().x()});
  const float dy = std::max({0.0f, a.min().y() - b.max().y(), b.min().y() - a.max().y()});
  return std::hypot(dx, dy);
}

// Share of a's footprint over b's (a degenerate footprint: 1 when it lies within b's).
float footprintShare(const Box3f& a, const Box3f& b) {
  const float area = xyArea(a);
  if (area <= 0) return xyIntersect(a, b) ? 1.0f : 0.0f;
  return std::min(1.0f, xyOverlap(a, b) / area);
}

// Share of a's volume within b's (a degenerate box: 1 when it lies within b).
float volumeShare(const Box3f& a, const Box3f& b) {
  const float va = a.volume();
  if (!a.intersects(b)) return 0.0f;
  if (va <= 0) return b.contains(a) ? 1.0f : 0.0f;
  return std::min(1.0f, a.intersection(b).volume() / va);
}

Eigen::Vector2f xy(const Eigen::Vector3f& v) { return {v.x(), v.y()}; }

std::string fmtScore(float s) { return fmt::format("{:.3f}", s); }

// ---------------------------------------------------------------------------------------------

struct Candidate {
  std::uint32_t node = 0;
  float weight = 1;
  float semantic = 0;
  /// One of several guesses at one object (the top nodes by score when no node carries the
  /// label, a nested plan's answers), not one of the nodes that carry the label.
  bool alternative = false;
};

struct NodeSet {
  std::vector<Candidate> nodes;  // best first
  std::string how;               // one line: how the set was chosen
};

// A resolved plan node: ranked candidates with their weights as anchors.
struct Scored {
  RankedNode node;
  float weight = 1;
  bool alternative = false;  // as Candidate::alternative
};

struct Pair {
  float distance = 0;  // centres
  float surface = 0;   // octree leaves (when full)
  RelationSet rel;     // "t <rel> a" (when full)
  bool full = false;
};

struct Frame {
  Eigen::Vector2f right{1, 0};
  Eigen::Vector2f front{0, -1};  // from the anchor towards the viewer
  bool world = true;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

void RetrievalConfig::validate() const {
  configCheck(visual_weight >= 0 && visual_weight <= 1, "visual_weight must be in [0, 1]");
  configCheck(label_synonym_cosine > 0 && label_synonym_cosine <= 1,
              "label_synonym_cosine must be in (0, 1]");
  configCheck(max_candidates >= 1, "max_candidates must be >= 1");
  configCheck(score_margin >= 0, "score_margin must be >= 0");
  configCheck(score_temperature > 0, "score_temperature must be > 0");
  configCheck(anchor_candidates >= 1, "anchor_candidates must be >= 1");
  configCheck(distance_scale > 0, "distance_scale must be > 0");
  configCheck(vertical_scale > 0, "vertical_scale must be > 0");
  configCheck(proximity_scale > 0, "proximity_scale must be > 0");
  configCheck(distance == "centre" || distance == "surface",
              "distance must be \"centre\" or \"surface\"");
}

const RankedNode& Answer::best() const {
  if (ranked.empty()) throw std::logic_error("Answer::best: no answer");
  return ranked.front();
}

const Answer& QueryOutcome::answer() const {
  if (!ok()) throw std::logic_error("QueryOutcome::answer: not understood");
  return std::get<Answer>(value_);
}

const ParseFailure& QueryOutcome::failure() const {
  if (ok()) throw std::logic_error("QueryOutcome::failure: the query was understood");
  return std::get<ParseFailure>(value_);
}

std::string answerText(const Answer& answer, std::size_t top, bool explain) {
  std::string out;
  if (explain) {
    out += "steps:\n";
    for (const auto& s : answer.steps) out += "  " + s + "\n";
  }
  if (answer.empty()) {
    out += "no answer\n";
  } else {
    out += "rank    id  label                 score    fit  holds  bbox min – max (m)\n";
    const std::size_t n = top == 0 ? answer.ranked.size() : std::min(top, answer.ranked.size());
    for (std::size_t k = 0; k < n; ++k) {
      const RankedNode& r = answer.ranked[k];
      const Box3f& b = r.bbox;
      out += fmt::format("{:4} {:5}  {:<20} {:6.3f} {:6.3f}  {:<5}  ({:.2f}, {:.2f}, {:.2f}) – ({:.2f}, {:.2f}, {:.2f})\n",
                         k + 1, r.id, r.label.empty() ? "?" : r.label, r.score, r.fit, r.holds ? "yes" : "no",
                         b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z());
    }
  }
  for (const auto& note : answer.notes) out += "note: " + note + "\n";
  return out;
}

nlohmann::json toJson(const Answer& answer, std::size_t top) {
  nlohmann::json j;
  j["plan"] = toJson(answer.plan);
  j["features"] = answer.features;
  j["answers"] = nlohmann::json::array();
  const std::size_t n = top == 0 ? answer.ranked.size() : std::min(top, answer.ranked.size());
  auto vec = [](const Eigen::Vector3f& v) {
    auto r = [](float x) { return std::round(double(x) * 1e4) / 1e4; };
    return nlohmann::json::array({r(v.x()), r(v.y()), r(v.z())});
  };
  for (std::size_t k = 0; k < n; ++k) {
    const RankedNode& r = answer.ranked[k];
    nlohmann::json a;
    a["rank"] = k + 1;
    a["index"] = r.index;
    a["id"] = r.id;
    a["label"] = r.label;
    a["score"] = r.score;
    a["semantic"] = r.semantic;
    a["fit"] = r.fit;
    a["holds"] = r.holds;
    a["candidate"] = r.candidate;
    a["anchors"] = r.anchors;
    a["anchor_ids"] = r.anchor_ids;
    a["bbox"] = {{"min", vec(r.bbox.min())}, {"max", vec(r.bbox.max())}};
    j["answers"].push_back(std::move(a));
  }
  j["steps"] = answer.steps;
  j["notes"] = answer.notes;
  return j;
}

std::string canonicalNoun(std::string_view text) {
  const std::string n = normalizeText(text);
  const auto space = n.rfind(' ');
  if (space == std::string::npos) return singularize(n);
  return n.substr(0, space + 1) + singularize(n.substr(space + 1));
}

// ---------------------------------------------------------------------------------------------
// Construction

struct Retriever::RoomCache {
  std::once_flag once;
  std::vector<std::uint32_t> nodes;  // the wall nodes
  RoomWalls walls;
};

Retriever::Retriever(const OctreeGraph& graph, const TextEncoder& encoder, RetrievalConfig config)
    : graph_(&graph), encoder_(&encoder), config_(std::move(config)),
      room_(std::make_shared<RoomCache>()) {
  try {
    config_.validate();
  } catch (const ConfigError& e) {
    throw InputError(std::string("retrieval config: ") + e.what());
  }
  const std::size_t n = graph.nodes.size();
  const std::size_t dv = graph.visualDim(), dc = graph.captionDim();
  dim_ = encoder.dim();
  if (dv > 0 && dv != dim_)
    throw InputError(fmt::format(
        "the graph's visual features are {}-d but the text encoder '{}' gives {}-d vectors: "
        "query with the encoder the graph was built with",
        dv, encoder.name(), dim_));
  if (dc > 0 && dc != dim_)
    throw InputError(fmt::format(
        "the graph's caption features are {}-d but the text encoder '{}' gives {}-d vectors", dc,
        encoder.name(), dim_));

  // Labels: canonical text and, where the encoder takes them, embeddings.
  label_of_.resize(n);
  std::map<std::string, std::uint32_t> by_label;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string& label = graph.nodes[i].label;
    auto it = by_label.find(label);
    if (it == by_label.end()) {
      std::vector<float> f;
      const std::string canonical = canonicalNoun(label);
      if (!canonical.empty()) {
        try {
          const FeatureMatrix m = encoder.encode({label});
          f.assign(m.row(0).begin(), m.row(0).end());
          normalize(f);
        } catch (const InputError&) {
          f.clear();  // the encoder has no embedding for this label: no synonym test for it
        }
      }
      it = by_label.emplace(label, static_cast<std::uint32_t>(label_norm_.size())).first;
      label_norm_.push_back(canonical);
      label_features_.push_back(std::move(f));
    }
    label_of_[i] = it->second;
  }

  // Node features: w·v̂ + (1 − w)·ĉ, v̂ alone without a caption feature.
  combined_.assign(n * dim_, 0.0f);
  const float w = static_cast<float>(config_.visual_weight);
  for (std::size_t i = 0; i < n; ++i) {
    float* out = combined_.data() + i * dim_;
    const GraphNode& node = graph.nodes[i];
    if (dv == 0) {
      const auto& f = label_features_[label_of_[i]];
      std::copy(f.begin(), f.end(), out);
      continue;
    }
    std::vector<float> v = node.visual_feature;
    normalize(v);
    std::vector<float> c = node.caption_feature;
    const bool has_caption = dc > 0 && norm(c) > 0;
    if (has_caption) normalize(c);
    for (std::size_t k = 0; k < dim_; ++k)
      out[k] = has_caption ? w * v[k] + (1 - w) * c[k] : v[k];
  }
  if (dv == 0)
    feature_source_ = "label embeddings (the graph has no features)";
  else if (dc == 0)
    feature_source_ = "visual (the graph has no caption features)";
  else
    feature_source_ = fmt::format("{:g} visual + {:g} caption", config_.visual_weight,
                                  1 - config_.visual_weight);

  // Relation thresholds and object fronts from the metadata.
  const auto meta = nlohmann::json::parse(graph.metadata, nullptr, false);
  if (meta.is_object()) {
    const auto gc = meta.find("graph_config");
    if (gc != meta.end() && gc->is_object() && gc->contains("relations")) {
      try {
        relations_ = loadConfig<RelationConfig>(gc->at("relations"), "graph metadata");
      } catch (const InputError&) {
        relations_ = RelationConfig{};
      }
    }
    const auto fronts = meta.find("node_fronts");
    if (fronts != meta.end() && fronts->is_object()) {
      for (const auto& [key, value] : fronts->items()) {
        std::uint32_t id = 0;
        try {
          const unsigned long long parsed = std::stoull(key);
          if (parsed > std::numeric_limits<std::uint32_t>::max()) continue;
          id = static_cast<std::uint32_t>(parsed);
        } catch (const std::exception&) {
          continue;
        }
        const auto index = graph.findNode(id);
        if (!index || !value.is_array() || value.size() < 2 || !value[0].is_number() ||
            !value[1].is_number())
          continue;
        Eigen::Vector2f f(value[0].get<float>(), value[1].get<float>());
        if (!f.allFinite() || f.norm() < 1e-6f) continue;
        fronts_[*index] = f.normalized();
      }
    }
  }

  // Vocabulary for the parser: labels (node order), then the encoder's known texts.
  std::set<std::string> seen;
  for (const GraphNode& node : graph.nodes)
    if (!canonicalNoun(node.label).empty() && seen.insert(canonicalNoun(node.label)).second)
      vocabulary_.push_back(node.label);
  for (const std::string& t : encoder.knownTexts())
    if (!canonicalNoun(t).empty() && seen.insert(canonicalNoun(t)).second) vocabulary_.push_back(t);
  parser_ = QueryParser(vocabulary_);
}

std::optional<Eigen::Vector2f> Retriever::frontOf(std::uint32_t node) const {
  const auto it = fronts_.find(node);
  if (it == fronts_.end()) return std::nullopt;
  return it->second;
}

std::vector<float> Retriever::scores(std::span<const float> text) const {
  const std::size_t n = graph_->nodes.size();
  if (text.size() != dim_)
    throw std::invalid_argument(fmt::format("Retriever::scores: a {}-d text feature for {}-d nodes",
                                            text.size(), dim_));
  std::vector<float> out(n, 0.0f);
  if (n == 0 || dim_ == 0) return out;
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const Matrix> m(combined_.data(), static_cast<Eigen::Index>(n),
                                   static_cast<Eigen::Index>(dim_));
  const Eigen::Map<const Eigen::VectorXf> t(text.data(), static_cast<Eigen::Index>(dim_));
  Eigen::Map<Eigen::VectorXf>(out.data(), static_cast<Eigen::Index>(n)).noalias() = m * t;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Encoding

namespace {
void collectTexts(const QueryPlan& plan, std::vector<std::string>& out, std::set<std::string>& seen) {
  for (const std::string& t : {nounText(plan), plan.target})
    if (seen.insert(t).second) out.push_back(t);
  forEachSubPlan(plan, [&](const QueryPlan& sub) { collectTexts(sub, out, seen); });
}
}  // namespace

TextFeatures Retriever::encodeNouns(const QueryPlan& plan) const {
  std::vector<std::string> texts;
  std::set<std::string> seen;
  collectTexts(plan, texts, seen);
  FeatureMatrix m;
  try {
    m = encoder_->encode(texts);
  } catch (const InputError&) {
    // Name the text that fails.
    for (const auto& t : texts) encoder_->encode({t});
    throw;
  }
  if (m.rows() != texts.size() || m.dim() != dim_)
    throw std::logic_error("text encoder '" + encoder_->name() + "' returned a wrong shape");
  TextFeatures out;
  for (std::size_t i = 0; i < texts.size(); ++i) {
    std::vector<float> f(m.row(i).begin(), m.row(i).end());
    normalize(f);
    out.emplace(texts[i], std::move(f));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Execution

struct Retriever::Impl {
  const Retriever& r;
  const TextFeatures& features;
  TextFeatures extra;  // nouns encoded on the fly
  Answer& answer;
  std::map<std::string, std::vector<float>> semantic_cache;  // node scores by noun text

  const std::vector<float>& semantic(const std::string& text) {
    if (auto it = semantic_cache.find(text); it != semantic_cache.end()) return it->second;
    return semantic_cache.emplace(text, r.scores(feature(text))).first->second;
  }

  const std::vector<float>& feature(const std::string& text) {
    if (auto it = features.find(text); it != features.end()) return it->second;
    if (auto it = extra.find(text); it != extra.end()) return it->second;
    const FeatureMatrix m = r.encoder_->encode({text});
    std::vector<float> f(m.row(0).begin(), m.row(0).end());
    normalize(f);
    return extra.emplace(text, std::move(f)).first->second;
  }

  const GraphNode& node(std::uint32_t i) const { return r.graph_->nodes[i]; }

  std::string name(std::uint32_t i) const {
    const GraphNode& n = node(i);
    return fmt::format("#{} {}", n.id, n.label.empty() ? "?" : n.label);
  }

  // "t <rel> a" with distances, from the stored edge or computed like one; without `full`
  // only the centre distance is needed (the surface distance of an absent edge is costly).
  Pair pair(std::uint32_t t, std::uint32_t a, bool full = true) const {
    Pair p;
    if (const GraphEdge* e = r.graph_->findEdge(t, a)) {
      p.distance = e->distance;
      p.surface = e->surface_distance;
      p.rel = e->relationFrom(t);
      p.full = true;
      return p;
    }
    p.distance = (node(t).centre - node(a).centre).norm();
    if (!full) return p;
    // Boxes farther apart than near_distance: their distance stands in for the octrees' (a
    // lower bound of it; the relation words are the same either way).
    const Box3f &bt = node(t).bbox, &ba = node(a).bbox;
    const double box = boxDistance(bt, ba);
    if (box <= r.relations_.near_distance) {
      const GraphEdge made = makeEdge(*r.graph_, std::min(t, a), std::max(t, a), r.relations_);
      p.surface = made.surface_distance;
      p.rel = made.relationFrom(t);
    } else {
      p.surface = static_cast<float>(box);
      p.rel = relate(bt, ba, box, r.relations_);
    }
    p.full = true;
    return p;
  }

  // "file cabinet" names a kind of "cabinet": the noun's words end the label's head phrase
  // (before "of": a "case of water bottles" is a case, not a bottle).
  static bool namesKindOf(std::string_view label, std::string_view noun) {
    if (const auto of = label.find(" of "); of != std::string_view::npos) label = label.substr(0, of);
    return label.size() > noun.size() && label.ends_with(noun) &&
           label[label.size() - noun.size() - 1] == ' ';
  }

  // Per unique label: whether it names the noun (itself, a synonym, with match_label_heads a
  // kind of it).
  std::vector<char> labelMatches(const std::string& target) {
    const std::string noun = canonicalNoun(target);
    std::vector<char> match(r.label_norm_.size(), 0);
    const std::vector<float>& target_only = feature(target);
    for (std::size_t l = 0; l < match.size(); ++l) {
      const std::string& label = r.label_norm_[l];
      match[l] = !noun.empty() && (label == noun ||
                                   (r.config_.match_label_heads && namesKindOf(label, noun)));
      if (!match[l] && !r.label_features_[l].empty())
        match[l] = dot(r.label_features_[l], target_only) >= r.config_.label_synonym_cosine;
    }
    return match;
  }

  // The nodes whose label `match` holds, best score first.
  std::vector<Candidate> labelled(const std::vector<char>& match, const std::vector<float>& sem) const {
    std::vector<Candidate> out;
    for (std::uint32_t i = 0; i < sem.size(); ++i)
      if (match[r.label_of_[i]]) out.push_back({i, 1.0f, sem[i]});
    std::sort(out.begin(), out.end(), bySemantic);
    return out;
  }

  static bool bySemantic(const Candidate& a, const Candidate& b) {
    return a.semantic != b.semantic ? a.semantic > b.semantic : a.node < b.node;
  }

  // The candidate nodes of a noun.
  NodeSet candidates(const QueryPlan& plan, const std::vector<float>& sem) {
    NodeSet set;
    const std::size_t n = sem.size();
    const std::string noun = canonicalNoun(plan.target);
    std::vector<char> match(r.label_norm_.size(), 0);
    if (r.config_.use_labels) {
      match = labelMatches(plan.target);
      set.nodes = labelled(match, sem);
    }
    if (!set.nodes.empty()) {
      // the labels that matched: the noun's, its synonyms', its kinds'
      std::string labels;
      bool own = false;
      for (std::size_t l = 0; l < match.size(); ++l) {
        if (!match[l]) continue;
        own = own || r.label_norm_[l] == noun;
        labels += fmt::format("{}'{}'", labels.empty() ? "" : " or ", r.label_norm_[l]);
      }
      set.how = fmt::format("{} node{} labelled {}", set.nodes.size(),
                            set.nodes.size() == 1 ? "" : "s", labels);
      if (!own) set.how += fmt::format(" (for '{}')", plan.target);
      return set;
    }
    std::vector<Candidate> all;
    for (std::uint32_t i = 0; i < n; ++i) all.push_back({i, 1.0f, sem[i]});
    std::sort(all.begin(), all.end(), bySemantic);
    if (all.empty()) {
      set.how = "the graph has no nodes";
      return set;
    }
    const float best = all.front().semantic;
    for (const Candidate& c : all) {
      if (set.nodes.size() >= static_cast<std::size_t>(r.config_.max_candidates)) break;
      if (c.semantic < best - r.config_.score_margin) break;
      Candidate k = c;
      k.weight = static_cast<float>(std::exp((c.semantic - best) / r.config_.score_temperature));
      k.alternative = true;
      set.nodes.push_back(k);
    }
    set.how = fmt::format("no node labelled '{}': the top {} by score (within {:g} of the best)",
                          plan.target, set.nodes.size(), r.config_.score_margin);
    return set;
  }

  std::string listNodes(const std::vector<Scored>& list, std::size_t most = 6) const {
    std::string s;
    for (std::size_t k = 0; k < list.size() && k < most; ++k)
      s += fmt::format("{}{} ({})", k ? ", " : "", name(list[k].node.index),
                       fmtScore(list[k].node.score));
    if (list.size() > most) s += fmt::format(", … {} more", list.size() - most);
    return s;
  }

  RankedNode ranked(std::uint32_t i, float semantic) const {
    RankedNode out;
    out.index = i;
    out.id = node(i).id;
    out.label = node(i).label;
    out.bbox = node(i).bbox;
    out.semantic = semantic;
    out.score = semantic;
    return out;
  }

  // Anchor nodes of a resolved anchor plan with their weights.
  std::vector<Candidate> anchorNodes(const QueryPlan& anchor, const std::vector<Scored>& list) const {
    std::vector<Candidate> out;
    if (list.empty()) return out;
    if (!anchor.relation) {
      for (const Scored& s : list)
        out.push_back({s.node.index, s.weight, s.node.semantic, s.alternative});
      return out;
    }
    const float best = list.front().node.score;
    for (const Scored& s : list) {
      if (out.size() >= static_cast<std::size_t>(r.config_.anchor_candidates)) break;
      // at most 1: the list is in answer order, which with conditions is not the score order
      out.push_back({s.node.index, best > 0 ? std::min(1.0f, s.node.score / best) : 1.0f,
                     s.node.semantic, true});
    }
    return out;
  }

  Frame frame(const QueryPlan& plan, const std::string& where) {
    Frame f;
    if (!plan.facing) {
      answer.steps.push_back(where + "frame: world (z up; viewer on the −y side looking +y: "
                                     "right = +x, behind = +y)");
      return f;
    }
    const std::vector<Scored> faced = resolve(*plan.facing, where + "facing ");
    if (faced.empty()) {
      answer.notes.push_back("nothing found for the facing object '" + nounText(*plan.facing) +
                             "': left/right/front/behind taken in the world frame");
      return f;
    }
    const std::uint32_t x = faced.front().node.index;
    const auto front = r.frontOf(x);
    if (!front) {
      answer.notes.push_back(fmt::format(
          "the graph records no front for {}: 'facing the front of {}' fell back to the world "
          "frame (viewer on the −y side looking +y)",
          name(x), nounText(*plan.facing)));
      answer.steps.push_back(where + "frame: world (no front recorded for " + name(x) + ")");
      return f;
    }
    f.world = false;
    f.front = *front;
    f.right = Eigen::Vector2f(-front->y(), front->x());
    answer.steps.push_back(fmt::format("{}frame: facing the front of {} (front ({:.2f}, {:.2f}))",
                                       where, name(x), front->x(), front->y()));
    return f;
  }

  static bool stacked(const Pair& p, const Box3f& t, const Box3f& a) {
    if (p.rel.has(Relation::On) || p.rel.has(Relation::Under) || p.rel.has(Relation::Inside) ||
        p.rel.has(Relation::Contains))
      return true;
    return (p.rel.has(Relation::Above) || p.rel.has(Relation::Below)) && xyOverlap(t, a) > 0;
  }

  struct Fit {
    float fit = 0;
    bool holds = false;
  };

  // Relations whose fit does not depend on the other candidates.
  Fit absoluteFit(QueryRelation rel, std::uint32_t t, std::uint32_t a, const Frame& fr) {
    const Pair p = pair(t, a);
    const Box3f &bt = node(t).bbox, &ba = node(a).bbox;
    const auto& rc = r.relations_;
    const auto& c = r.config_;
    const float prox = static_cast<float>(std::exp(-double(p.surface) / c.proximity_scale));
    auto onGrade = [&](const Box3f& top, const Box3f& base) {
      if (!(top.center().z() > base.center().z())) return 0.0f;
      const double gap = std::abs(double(top.min().z()) - base.max().z());
      return footprintShare(top, base) *
             static_cast<float>(std::exp(-std::max(0.0, gap - rc.support_gap) / c.vertical_scale));
    };
    auto aboveGrade = [&](const Box3f& high, const Box3f& low) {
      const double short_by = double(low.max().z()) - rc.vertical_tolerance - high.min().z();
      return static_cast<float>(std::exp(-std::max(0.0, short_by) / c.vertical_scale) *
                                std::exp(-double(xyDistance(high, low)) / c.distance_scale));
    };
    bool holds = false;
    float grade = 0;
    switch (rel) {
      case QueryRelation::On:
        holds = p.rel.has(Relation::On);
        grade = onGrade(bt, ba);
        break;
      case QueryRelation::Under:
        holds = p.rel.has(Relation::Under);
        grade = onGrade(ba, bt);
        break;
      case QueryRelation::Above:
        holds = p.rel.has(Relation::Above) && xyOverlap(bt, ba) > 0;
        grade = aboveGrade(bt, ba);
        break;
      case QueryRelation::Below:
        holds = p.rel.has(Relation::Below) && xyOverlap(bt, ba) > 0;
        grade = aboveGrade(ba, bt);
        break;
      case QueryRelation::Inside:
        holds = p.rel.has(Relation::Inside);
        grade = volumeShare(bt, ba);
        break;
      case QueryRelation::Contains:
        holds = p.rel.has(Relation::Contains);
        grade = volumeShare(ba, bt);
        break;
      case QueryRelation::Left:
      case QueryRelation::Right:
      case QueryRelation::Front:
      case QueryRelation::Behind: {
        Eigen::Vector2f d = rel == QueryRelation::Right ? fr.right
                            : rel == QueryRelation::Left ? Eigen::Vector2f(-fr.right)
                            : rel == QueryRelation::Front ? fr.front
                                                          : Eigen::Vector2f(-fr.front);
        const Eigen::Vector2f v = xy(node(t).centre - node(a).centre);
        const float len = v.norm();
        const float cosine = len > 0 ? v.dot(d) / len : 0.0f;
        grade = std::max(0.0f, cosine);
        if (fr.world) {
          const Relation word = rel == QueryRelation::Left    ? Relation::LeftOf
                                : rel == QueryRelation::Right ? Relation::RightOf
                                : rel == QueryRelation::Front ? Relation::InFrontOf
                                                              : Relation::Behind;
          holds = p.rel.has(word);
        } else {
          const Eigen::Vector2f side(-d.y(), d.x());
          holds = !stacked(p, bt, ba) && v.dot(d) > 0 && v.dot(d) >= std::abs(v.dot(side));
        }
        break;
      }
      default:
        throw std::logic_error("absoluteFit: relative relation");
    }
    return {holds ? 0.5f + 0.5f * prox : 0.5f * grade * prox, holds};
  }

  static bool better(const Scored& x, const Scored& y) {
    if (x.node.score != y.node.score) return x.node.score > y.node.score;
    if (x.node.holds != y.node.holds) return x.node.holds;
    if (x.node.semantic != y.node.semantic) return x.node.semantic > y.node.semantic;
    return x.node.index < y.node.index;
  }

  // "the largest chair": each target's size fit is its box measure against the extreme one's
  // (≤ 1), the extreme taken among the targets that satisfy the relation when some do; those
  // then rank first, by size. Scores, fits and anchor weights are multiplied by the fit; holds
  // marks the extreme. The measure is a length, so that guesses of other classes (a couch for
  // "the largest armchair") do not swamp their weights: the cube root of the box volume, or its
  // height, each side at least kMinExtent (a flat object's box has no thickness).
  void applySize(SizeOrder order, bool with_relation, std::vector<Scored>& targets,
                 const std::string& where, const std::string& noun) {
    if (targets.empty()) return;
    constexpr float kMinExtent = 0.01f;
    const bool height = order == SizeOrder::Tallest || order == SizeOrder::Shortest;
    const bool larger = order == SizeOrder::Largest || order == SizeOrder::Tallest;
    auto measure = [&](const Scored& s) {
      const Eigen::Vector3f e = node(s.node.index).bbox.sizes().cwiseMax(kMinExtent);
      return height ? e.z() : std::cbrt(e.x() * e.y() * e.z());
    };
    // With a relation, the targets it holds for come first: [begin, held). They are ranked by
    // size alone, from the best score among them.
    auto held = targets.begin();
    if (with_relation)
      held = std::stable_partition(targets.begin(), targets.end(),
                                   [](const Scored& s) { return s.node.holds; });
    const auto n_held = static_cast<std::size_t>(held - targets.begin());
    const bool among_holding = n_held > 0;
    std::vector<float> m(targets.size());
    float extreme = larger ? 0.0f : kInf, top = 0;
    for (std::size_t k = 0; k < targets.size(); ++k) {
      m[k] = measure(targets[k]);
      if (among_holding && k >= n_held) continue;
      extreme = larger ? std::max(extreme, m[k]) : std::min(extreme, m[k]);
      top = std::max(top, targets[k].node.score);
    }
    for (std::size_t k = 0; k < targets.size(); ++k) {
      Scored& s = targets[k];
      const bool first = k < n_held;
      const float fit = larger ? std::min(1.0f, m[k] / extreme) : std::min(1.0f, extreme / m[k]);
      const bool is_extreme = m[k] == extreme && (!among_holding || first);
      if (with_relation) {
        s.node.score = first ? top * fit : s.node.score * fit;
        s.node.fit *= fit;
        s.node.holds = first && is_extreme;
      } else {
        s.weight *= fit;
        s.node.score = s.weight;
        s.node.fit = fit;
        s.node.holds = is_extreme;
      }
    }
    std::stable_sort(targets.begin(), held, better);
    std::stable_sort(held, targets.end(), better);
    std::string line = fmt::format("{}{} {} (box {}{}):", where, noun, sizeOrderName(order),
                                   height ? "height" : "size, the cube root of its volume",
                                   among_holding ? ", among those the relation holds for" : "");
    for (std::size_t k = 0; k < targets.size() && k < 6; ++k)
      line += fmt::format(" {}{} {:.3f} m (score {})", k ? "; " : "", name(targets[k].node.index),
                          measure(targets[k]), fmtScore(targets[k].node.score));
    if (targets.size() > 6) line += fmt::format("; … {} more", targets.size() - 6);
    answer.steps.push_back(line);
  }

  // One relation's value per target: for the targets listed in `pool` (indices into `targets`)
  // the best (anchor weight × fit) over the anchor candidates, the fit, whether it holds and
  // to which anchors; the others keep value −1. Relative relations (closest, farthest,
  // between, near) compare the pool's targets with each other.
  struct Eval {
    float value = -1, fit = 0;
    bool holds = false;
    std::vector<std::uint32_t> anchors;
  };

  std::vector<Eval> evaluate(QueryRelation rel, const std::vector<std::vector<Candidate>>& anchors,
                             const Frame& fr, const std::vector<Scored>& targets,
                             const std::vector<std::size_t>& pool) {
    const auto& c = r.config_;
    std::vector<Eval> out(targets.size());
    constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    auto offer = [&](std::size_t k, float v, float fit, bool holds, std::uint32_t a1,
                     std::uint32_t a2) {
      Eval& e = out[k];
      if (v > e.value || (v == e.value && holds && !e.holds)) {
        e.value = v;
        e.fit = fit;
        e.holds = holds;
        e.anchors.clear();
        if (a1 != kNone) e.anchors.push_back(a1);
        if (a2 != kNone) e.anchors.push_back(a2);
      }
    };

    if (isRoomRelation(rel)) {
      // corner: the distance to the farther of two walls that meet; middle: the distance to
      // the nearest wall, the larger the better. The pool's best holds (a corner within the
      // graph's near distance of both walls).
      const RoomWalls& w = walls();
      constexpr float kNoCorner = 10.0f;  // no two walls meet within reach
      std::vector<float> cost(targets.size(), 0.0f);
      float best = kInf;
      for (const std::size_t k : pool) {
        const Box3f& box = node(targets[k].node.index).bbox;
        float v = 0;
        if (!w.empty()) {
          v = rel == QueryRelation::Corner ? w.cornerDistance(box) : -w.wallDistance(box);
          if (!std::isfinite(v)) v = kNoCorner;
        }
        cost[k] = v;
        best = std::min(best, v);
      }
      if (!w.empty()) {  // the distances the fits come from
        std::vector<std::size_t> order(pool.begin(), pool.end());
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t a, std::size_t b) { return cost[a] < cost[b]; });
        std::string line = rel == QueryRelation::Corner ? "corner distances (to the farther of two walls that meet):"
                                                        : "distances to the nearest wall:";
        for (std::size_t m = 0; m < order.size() && m < 6; ++m) {
          const float v = cost[order[m]];
          line += fmt::format("{} {} ", m ? ";" : "", name(targets[order[m]].node.index));
          line += v >= kNoCorner ? fmt::format("none within {:g} m", RoomWalls::kCornerReach)
                                 : fmt::format("{:.2f} m", std::abs(v));
        }
        if (order.size() > 6) line += fmt::format("; … {} more", order.size() - 6);
        answer.steps.push_back(line);
      }
      const float reach = static_cast<float>(r.relations_.near_distance);
      for (const std::size_t k : pool) {
        const float fit = static_cast<float>(std::exp(-(cost[k] - best) / c.distance_scale));
        const bool holds = !w.empty() && cost[k] == best &&
                           (rel == QueryRelation::Middle || cost[k] <= reach);
        offer(k, fit, fit, holds, kNone, kNone);
      }
      return out;
    }

    if (rel == QueryRelation::Between || rel == QueryRelation::Closest ||
        rel == QueryRelation::Farthest || rel == QueryRelation::Near) {
      // Relative relations: a cost per (target, anchor(s)) pair; the fit falls off with the
      // cost's distance from the best pair's, over every pair of label-carrying anchors (so
      // with several of them the best pair overall wins) and, with fit_per_guess, over the
      // pairs of each guessed anchor on its own (a guess is a hypothesis about the anchor, and
      // "closest" compares targets, not hypotheses).
      struct Option {
        std::size_t k;
        float weight, cost;
        bool holds;
        std::uint32_t a1, a2;
        std::uint64_t group = 0;  // options ranked together
      };
      auto groupOf = [&](const Candidate& a1, const Candidate* a2) {
        const auto key = [&](const Candidate& a) -> std::uint64_t {
          return c.fit_per_guess && a.alternative ? std::uint64_t{a.node} + 1 : 0;
        };
        return key(a1) << 32 | (a2 ? key(*a2) : 0);
      };
      std::vector<Option> options;
      if (rel == QueryRelation::Between) {
        const auto few = [&](const std::vector<Candidate>& list) {
          return std::span(list.data(), std::min(list.size(), kMaxBetweenAnchors));
        };
        for (const Candidate& a1 : few(anchors[0]))
          for (const Candidate& a2 : few(anchors[1])) {
            if (a1.node == a2.node) continue;
            const Eigen::Vector2f p1 = xy(node(a1.node).centre), p2 = xy(node(a2.node).centre);
            const Eigen::Vector2f seg = p2 - p1;
            const float len2 = seg.squaredNorm();
            for (const std::size_t k : pool) {
              const std::uint32_t t = targets[k].node.index;
              if (t == a1.node || t == a2.node) continue;
              const Eigen::Vector2f q = xy(node(t).centre);
              const float u = len2 > 0 ? (q - p1).dot(seg) / len2 : 0.0f;
              const float cost = (q - (p1 + std::clamp(u, 0.0f, 1.0f) * seg)).norm();
              const bool inside = u > 0 && u < 1 && cost <= 0.5f * std::sqrt(len2);
              options.push_back({k, a1.weight * a2.weight, cost, inside, a1.node, a2.node,
                                 groupOf(a1, &a2)});
            }
          }
      } else {
        const bool surface = rel == QueryRelation::Near || c.distance == "surface";
        for (const Candidate& a : anchors[0]) {
          const std::size_t first = options.size();
          float extreme = rel == QueryRelation::Farthest ? -kInf : kInf;
          for (const std::size_t k : pool) {
            const std::uint32_t t = targets[k].node.index;
            if (t == a.node) continue;
            const Pair p = pair(t, a.node, surface);
            const float d = surface ? p.surface : p.distance;
            extreme = rel == QueryRelation::Farthest ? std::max(extreme, d) : std::min(extreme, d);
            const bool near = surface && p.rel.has(Relation::Near);
            options.push_back({k, a.weight, rel == QueryRelation::Farthest ? -d : d, near, a.node,
                               kNone, groupOf(a, nullptr)});
          }
          // closest / farthest hold for the extreme candidate of each anchor
          if (rel != QueryRelation::Near)
            for (std::size_t o = first; o < options.size(); ++o)
              options[o].holds = std::abs(options[o].cost) == std::abs(extreme);
        }
      }
      std::unordered_map<std::uint64_t, float> best;
      for (const Option& o : options) {
        auto [it, added] = best.emplace(o.group, o.cost);
        if (!added) it->second = std::min(it->second, o.cost);
      }
      for (const Option& o : options) {
        const float fit =
            static_cast<float>(std::exp(-(o.cost - best.at(o.group)) / c.distance_scale));
        offer(o.k, o.weight * fit, fit, o.holds, o.a1, o.a2);
      }
    } else {
      for (const Candidate& a : anchors[0])
        for (const std::size_t k : pool) {
          const std::uint32_t t = targets[k].node.index;
          if (t == a.node) continue;
          const Fit f = absoluteFit(rel, t, a.node, fr);
          offer(k, a.weight * f.fit, f.fit, f.holds, a.node, kNone);
        }
    }

    return out;
  }

  // The anchor candidates of a relation's anchor plans, resolved in turn.
  std::vector<std::vector<Candidate>> resolveAnchors(const std::vector<QueryPlan>& plans,
                                                     const std::string& where) {
    std::vector<std::vector<Candidate>> anchors;
    for (std::size_t k = 0; k < plans.size(); ++k) {
      const std::string sub =
          where + (plans.size() == 1 ? "anchor " : fmt::format("anchor {} ", k + 1));
      const std::vector<Scored> list = resolve(plans[k], sub);
      anchors.push_back(anchorNodes(plans[k], list));
    }
    return anchors;
  }

  // One step line: the first targets in their order, with score, fit, anchors, holds.
  std::string rankLine(std::string line, const std::vector<Scored>& targets,
                       bool room = false) const {
    for (std::size_t k = 0; k < targets.size() && k < 6; ++k) {
      const RankedNode& t = targets[k].node;
      std::string with;
      for (std::size_t m = 0; m < t.anchors.size(); ++m)
        with += (m ? " and " : "") + name(t.anchors[m]);
      line += fmt::format(" {}{} score {} (fit {} to {}{})", k ? "; " : "", name(t.index),
                          fmtScore(t.score), fmtScore(t.fit),
                          with.empty() ? (room ? "the walls" : "nothing") : with,
                          t.holds ? ", holds" : "");
    }
    if (targets.size() > 6) line += fmt::format("; … {} more", targets.size() - 6);
    return line;
  }

  // 0, 1, …, n − 1: every target as a pool.
  static std::vector<std::size_t> indices(std::size_t n) {
    std::vector<std::size_t> out(n);
    std::iota(out.begin(), out.end(), std::size_t{0});
    return out;
  }

  static bool ranksCandidates(QueryRelation rel) {
    return rel == QueryRelation::Closest || rel == QueryRelation::Farthest ||
           rel == QueryRelation::Between || isRoomRelation(rel);
  }

  // The room's walls, for corner and middle: the leaves of the nodes labelled 'wall' (as
  // candidates() matches labels), gathered by the first query that needs them and kept by the
  // Retriever; each query's steps say which.
  const RoomWalls& walls() {
    Retriever::RoomCache& cache = *r.room_;
    std::call_once(cache.once, [&] {
      std::vector<Box3f> leaves;
      std::vector<std::uint32_t> leaf_wall;
      try {
        // label matches only, also with use_labels off: a guess at what a wall is is no wall
        for (const Candidate& c : labelled(labelMatches("wall"), semantic("wall"))) {
          cache.nodes.push_back(c.node);
          std::vector<Box3f> l = node(c.node).octree.leafBoxes();
          if (l.empty()) l.push_back(node(c.node).bbox);
          leaves.insert(leaves.end(), l.begin(), l.end());
          leaf_wall.insert(leaf_wall.end(), l.size(), c.node);
        }
      } catch (const InputError&) {
        cache.nodes.clear();  // the encoder cannot encode 'wall': no node can be matched as one
        leaves.clear();
        leaf_wall.clear();
      }
      cache.walls = RoomWalls::fromLeaves(leaves, leaf_wall);
    });
    if (walls_said) return cache.walls;
    walls_said = true;
    const std::vector<std::uint32_t>& nodes = cache.nodes;
    if (nodes.empty()) {
      answer.steps.push_back("walls: no node is labelled 'wall'");
    } else {
      std::string line = fmt::format("walls: {} node{} labelled 'wall' ({} pieces seen from above):",
                                     nodes.size(), nodes.size() == 1 ? "" : "s", cache.walls.size());
      for (std::size_t k = 0; k < nodes.size() && k < 6; ++k) {
        line += ' ';  // not " " + name(): gcc 12 -O3 warns falsely (-Wrestrict) on that
        line += name(nodes[k]);
      }
      if (nodes.size() > 6) line += fmt::format(" … {} more", nodes.size() - 6);
      answer.steps.push_back(line);
    }
    if (cache.walls.empty())
      answer.notes.push_back(fmt::format(
          "{}: 'corner' and 'middle' need the room's walls, so every candidate fits them alike",
          nodes.empty() ? "no node is labelled 'wall'"
                        : "the nodes labelled 'wall' hold no piece that stands 1 m tall"));
    return cache.walls;
  }
  bool walls_said = false;  // this query's steps name the walls once

  // The relation and the further conditions of a plan with some ("the chair next to the desk
  // and closest to the window"). The conditions that are predicates (on, near, left, …) are
  // taken over every target; those that rank targets against each other (closest, farthest,
  // between) over the targets that satisfy every predicate (the pool), when some do. The pool
  // ranks first (scores below); a target's fit is the product of fits, and it holds when every
  // condition holds.
  void applyConditions(const QueryPlan& plan, std::vector<Scored>& targets,
                       const std::string& where, const std::string& noun) {
    struct Condition {
      QueryRelation rel;
      std::vector<std::vector<Candidate>> anchors;
      std::vector<Eval> evals;
    };
    std::vector<Condition> conds;
    conds.push_back({*plan.relation, resolveAnchors(plan.anchors, where), {}});
    for (std::size_t c = 0; c < plan.conditions.size(); ++c)
      conds.push_back({plan.conditions[c].relation,
                       resolveAnchors(plan.conditions[c].anchors,
                                      where + fmt::format("and {}: ", c + 1)),
                       {}});
    Frame fr;
    if (hasDirectional(plan)) fr = frame(plan, where);
    const std::vector<std::size_t> all = indices(targets.size());
    for (Condition& cond : conds)
      if (!ranksCandidates(cond.rel)) cond.evals = evaluate(cond.rel, cond.anchors, fr, targets, all);
    std::vector<char> admitted(targets.size(), 1);
    for (const Condition& cond : conds)
      if (!ranksCandidates(cond.rel))
        for (std::size_t k = 0; k < targets.size(); ++k) admitted[k] &= cond.evals[k].holds;
    std::vector<std::size_t> pool, rest;
    for (std::size_t k = 0; k < targets.size(); ++k) (admitted[k] ? pool : rest).push_back(k);
    const bool swapped = pool.empty();  // none satisfies every predicate: rank them all
    if (swapped) std::swap(pool, rest);
    for (Condition& cond : conds) {
      if (!ranksCandidates(cond.rel)) continue;
      cond.evals = evaluate(cond.rel, cond.anchors, fr, targets, pool);
      if (rest.empty()) continue;
      std::vector<Eval> others = evaluate(cond.rel, cond.anchors, fr, targets, rest);
      for (const std::size_t k : rest) {
        cond.evals[k] = std::move(others[k]);
        cond.evals[k].holds = false;  // it ranks the targets that failed a predicate
      }
    }
    // Scores: a pool member's from its ranking conditions (or, with none, its predicates) in
    // [0.5, 1] × weight; the others' from every condition below 0.5 × weight, so that a pool
    // member outranks them as an answer and as an anchor.
    const bool any_ranking = std::any_of(conds.begin(), conds.end(), [](const Condition& cond) {
      return ranksCandidates(cond.rel);
    });
    for (std::size_t k = 0; k < targets.size(); ++k) {
      RankedNode& t = targets[k].node;
      float predicates = 1, ranking = 1;
      t.fit = 1;
      t.holds = true;
      for (const Condition& cond : conds) {
        const Eval& e = cond.evals[k];
        (ranksCandidates(cond.rel) ? ranking : predicates) *= std::max(0.0f, e.value);
        t.fit *= e.fit;
        t.holds = t.holds && e.holds;
        t.anchors.insert(t.anchors.end(), e.anchors.begin(), e.anchors.end());
      }
      const float value = admitted[k] ? 0.5f + 0.5f * (any_ranking ? ranking : predicates)
                                      : 0.5f * predicates * ranking;
      t.score = targets[k].weight * value;
    }
    // the targets that satisfy every predicate first, each part by score
    const auto byScore = [&](std::size_t a, std::size_t b) { return better(targets[a], targets[b]); };
    std::stable_sort(pool.begin(), pool.end(), byScore);
    std::stable_sort(rest.begin(), rest.end(), byScore);
    std::vector<Scored> ordered;
    ordered.reserve(targets.size());
    for (const auto* part : {&pool, &rest})
      for (const std::size_t k : *part) ordered.push_back(std::move(targets[k]));
    targets = std::move(ordered);

    std::string line = fmt::format("{}{} {}", where, noun, relationList(plan, false));
    if (swapped)
      line += " (none satisfies every predicate)";
    else if (!rest.empty())
      line += fmt::format(" ({} of {} satisfy every predicate; the others follow)", pool.size(),
                          targets.size());
    answer.steps.push_back(rankLine(line + ":", targets, isRoomRelation(*plan.relation)));
  }

  // Resolves one plan node: its ranked candidates (best first).
  std::vector<Scored> resolve(const QueryPlan& plan, const std::string& where) {
    const std::vector<float>& sem = semantic(nounText(plan));
    const NodeSet set = candidates(plan, sem);
    const std::string noun = "'" + nounText(plan) + "'";
    std::vector<Scored> targets;
    targets.reserve(set.nodes.size());
    for (const Candidate& c : set.nodes)
      targets.push_back({ranked(c.node, c.semantic), c.weight, c.alternative});
    answer.steps.push_back(fmt::format("{}{}: {}: {}", where, noun, set.how, listNodes(targets)));
    if (!plan.relation) {
      if (plan.size) applySize(*plan.size, false, targets, where, noun);
      return targets;
    }

    for (Scored& s : targets) {
      s.node.fit = 0;
      s.node.holds = false;
      s.node.anchors.clear();
    }
    if (!plan.conditions.empty()) {
      applyConditions(plan, targets, where, noun);
    } else {
      const QueryRelation rel = *plan.relation;
      const std::vector<std::vector<Candidate>> anchors = resolveAnchors(plan.anchors, where);
      Frame fr;
      if (isDirectional(rel)) fr = frame(plan, where);
      std::vector<Eval> evals = evaluate(rel, anchors, fr, targets, indices(targets.size()));
      for (std::size_t k = 0; k < targets.size(); ++k) {
        RankedNode& t = targets[k].node;
        t.fit = evals[k].fit;
        t.holds = evals[k].holds;
        t.anchors = std::move(evals[k].anchors);
        t.score = targets[k].weight * std::max(0.0f, evals[k].value);
      }
      std::stable_sort(targets.begin(), targets.end(), better);
      answer.steps.push_back(rankLine(fmt::format("{}{} {}:", where, noun, relationName(rel)),
                                      targets, isRoomRelation(rel)));
    }
    if (plan.size) applySize(*plan.size, true, targets, where, noun);
    if (!targets.empty() && !targets.front().node.holds && where.empty()) {
      const bool room_only =
          isRoomRelation(*plan.relation) &&
          std::all_of(plan.conditions.begin(), plan.conditions.end(),
                      [](const QueryCondition& c) { return isRoomRelation(c.relation); });
      answer.notes.push_back(fmt::format(
          "no {} candidate satisfies {}{}; the answer is the best partial fit", noun,
          relationList(plan, true), room_only ? "" : " with the anchor candidates"));
    }
    return targets;
  }
};

Answer Retriever::execute(const QueryPlan& plan) const { return execute(plan, encodeNouns(plan)); }

Answer Retriever::execute(const QueryPlan& plan, const TextFeatures& features) const {
  if (const auto problem = validatePlan(plan)) throw InputError("invalid query plan: " + *problem);
  Answer answer;
  answer.plan = plan;
  answer.features = feature_source_;
  Impl impl{*this, features, {}, answer, {}, false};
  std::vector<Scored> list = impl.resolve(plan, "");
  answer.ranked.reserve(plan.relation ? list.size() : graph_->nodes.size());
  for (Scored& s : list) {
    for (std::uint32_t a : s.node.anchors) s.node.anchor_ids.push_back(graph_->nodes[a].id);
    answer.ranked.push_back(std::move(s.node));
  }
  if (!plan.relation) {
    // Query(target): the candidates, then every other node by score.
    std::vector<bool> listed(graph_->nodes.size(), false);
    for (const RankedNode& n : answer.ranked) listed[n.index] = true;
    const std::vector<float>& sem = impl.semantic(nounText(plan));
    std::vector<std::uint32_t> rest;
    for (std::uint32_t i = 0; i < sem.size(); ++i)
      if (!listed[i]) rest.push_back(i);
    std::stable_sort(rest.begin(), rest.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return sem[a] > sem[b]; });
    for (std::uint32_t i : rest) {
      RankedNode n = impl.ranked(i, sem[i]);
      n.candidate = false;
      answer.ranked.push_back(std::move(n));
    }
  }
  if (answer.ranked.empty()) answer.notes.push_back("the graph has no nodes");
  return answer;
}

QueryOutcome Retriever::query(std::string_view utterance) const {
  const ParseResult parsed = parser_.parse(utterance);
  if (!parsed.ok()) return parsed.failure();
  TextFeatures features;
  try {
    features = encodeNouns(parsed.plan());
  } catch (const InputError& e) {
    return ParseFailure{e.what()};
  }
  return execute(parsed.plan(), features);
}

}  // namespace og
