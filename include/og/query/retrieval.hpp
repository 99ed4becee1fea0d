#pragma once
// The retrieval engine (docs/algorithm.md §6): Query(target) and Query(anchors, relation, target)
// on an Octree-Graph, executing a QueryPlan from the parser or an LLM planner. docs/retrieval.md.
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <variant>
#include <vector>

#include "og/core/config.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/perception/text_encoder.hpp"
#include "og/query/parser.hpp"
#include "og/query/query_plan.hpp"

namespace og {

/// Retrieval tunables. Distances in metres.
struct RetrievalConfig {
  /// Node score = w·cos(text, visual) + (1 − w)·cos(text, caption) (docs/algorithm.md §3.4); visual
  /// alone for nodes or graphs without caption features.
  double visual_weight = 0.7;
  /// A noun's candidates are the nodes whose label names it (same normalised text, or the
  /// encoder gives the label and the noun the same embedding), when there are any.
  bool use_labels = true;
  /// Cosine at or above which a label's and a noun's embeddings count as the same name.
  double label_synonym_cosine = 0.999;
  /// A label whose head is the noun names a kind of it and matches too: "file cabinet" and
  /// "kitchen cabinet" for "cabinet" (the noun's words end the label's, on a word boundary).
  bool match_label_heads = false;
  /// Without a label match: the top max_candidates nodes scoring within score_margin of the best.
  int max_candidates = 5;
  double score_margin = 0.1;
  /// Weight of such a candidate: exp((score − best) / score_temperature); label matches weigh 1.
  double score_temperature = 0.05;
  /// A nested anchor plan contributes its best anchor_candidates answers (weight = score / best).
  int anchor_candidates = 3;
  /// Fall-off of closest / farthest / near / between fits beyond the best candidate's.
  double distance_scale = 0.5;
  /// Those fits against anchors that are guesses at one object (the top nodes by score when
  /// no node carries the anchor's label, a nested plan's answers): true = each guess ranks the
  /// targets on its own (its best target fits 1, times the guess's weight); false = one ranking
  /// over every (target, anchor) pair, as for the nodes that carry the label.
  bool fit_per_guess = true;
  /// Fall-off of on / under / above / below fits with the vertical gap.
  double vertical_scale = 0.1;
  /// Among candidates that satisfy a relation, nearer ones fit better: exp(−surface / this).
  double proximity_scale = 2.0;
  /// Distance of closest / farthest: "centre" (bbox centres, Sr3D) or "surface" (octree leaves).
  std::string distance = "centre";

  template <class V>
  void fields(V& v) {
    v("visual_weight", visual_weight);
    v("use_labels", use_labels);
    v("label_synonym_cosine", label_synonym_cosine);
    v("match_label_heads", match_label_heads);
    v("max_candidates", max_candidates);
    v("score_margin", score_margin);
    v("score_temperature", score_temperature);
    v("anchor_candidates", anchor_candidates);
    v("distance_scale", distance_scale);
    v("fit_per_guess", fit_per_guess);
    v("vertical_scale", vertical_scale);
    v("proximity_scale", proximity_scale);
    v("distance", distance);
  }
  void validate() const;
};

/// One answer node.
struct RankedNode {
  std::uint32_t index = 0;  ///< into OctreeGraph::nodes
  std::uint32_t id = 0;
  std::string label;
  /// Query(target): the text score. With a relation: weight × best (anchor weight × fit). A
  /// plan's size multiplies it by the size fit (docs/query-language.md#sizes).
  float score = 0;
  Box3f bbox;
  float semantic = 0;  ///< text score of the target noun
  /// Relation fit to `anchors` in [0, 1] (1 without a relation), times the size fit.
  float fit = 1;
  /// The relation holds by the stored edges / geometry (and, with a size, this is the extreme).
  bool holds = true;
  bool candidate = true;  ///< in the noun's candidate set (Query(target) lists the rest too)
  /// Node indices it was related to: per relation, then per `and` condition, the anchor
  /// node(s) of its best fit (2 for between; none when a relation had no anchor candidate).
  std::vector<std::uint32_t> anchors;
  std::vector<std::uint32_t> anchor_ids;  ///< their ids
};

/// The result of a plan: ranked nodes (best first), the steps taken and caveats.
struct Answer {
  QueryPlan plan;
  std::vector<RankedNode> ranked;
  std::vector<std::string> steps;  ///< one line per step, for --explain
  std::vector<std::string> notes;  ///< e.g. a viewpoint that fell back to the world frame
  std::string features;            ///< what node scores compare with ("0.7 visual + 0.3 caption")

  bool empty() const noexcept { return ranked.empty(); }
  /// The best node; throws std::logic_error when there is none.
  const RankedNode& best() const;
};

/// {"plan", "features", "answers": [{rank, index, id, label, score, semantic, fit, holds,
/// candidate, anchors (indices), anchor_ids, bbox: {min, max}}], "steps", "notes"}; at most
/// `top` answers (0 = all).
nlohmann::json toJson(const Answer& answer, std::size_t top = 0);
/// What `octree-graph query` prints after the plan and encoder lines: with `explain` the steps,
/// then a table of at most `top` answers (0 = all; rank, id, label, score, fit, holds, box) or
/// "no answer", then the notes.
std::string answerText(const Answer& answer, std::size_t top = 5, bool explain = false);

/// An Answer, or why the utterance was not understood.
class QueryOutcome {
 public:
  QueryOutcome(Answer answer) : value_(std::move(answer)) {}          // NOLINT: implicit
  QueryOutcome(ParseFailure failure) : value_(std::move(failure)) {}  // NOLINT: implicit
  bool ok() const noexcept { return std::holds_alternative<Answer>(value_); }
  explicit operator bool() const noexcept { return ok(); }
  /// Throws std::logic_error when not ok().
  const Answer& answer() const;
  /// Throws std::logic_error when ok().
  const ParseFailure& failure() const;

 private:
  std::variant<Answer, ParseFailure> value_;
};

/// Unit text features by noun text (og::nounText of each plan node).
using TextFeatures = std::unordered_map<std::string, std::vector<float>>;

/// Runs plans on one graph. Holds references: the graph and the encoder must outlive it.
/// Const member functions are safe to call from several threads.
class Retriever {
 public:
  /// Throws InputError when the encoder's dimension differs from the graph's visual features
  /// or the config is invalid.
  Retriever(const OctreeGraph& graph, const TextEncoder& encoder, RetrievalConfig config = {});

  /// Parses the utterance (vocabulary: vocabulary()) and executes the plan; a failure carries
  /// the parser's reason, or names a noun the encoder cannot encode.
  QueryOutcome query(std::string_view utterance) const;
  /// Executes a plan (validated first: InputError naming the problem). Throws InputError when
  /// a noun cannot be encoded.
  Answer execute(const QueryPlan& plan) const;
  /// Executes with features encoded beforehand (encodeNouns); nouns missing from `features`
  /// are encoded on the fly.
  Answer execute(const QueryPlan& plan, const TextFeatures& features) const;
  /// Encodes every noun of the plan (targets, anchors, facing objects) in one encoder call.
  TextFeatures encodeNouns(const QueryPlan& plan) const;
  /// The text score of every node for one unit text feature.
  std::vector<float> scores(std::span<const float> text_feature) const;

  /// The graph's labels and the encoder's known texts (what the parser resolves nouns to).
  const std::vector<std::string>& vocabulary() const noexcept { return vocabulary_; }
  const QueryParser& parser() const noexcept { return parser_; }
  const OctreeGraph& graph() const noexcept { return *graph_; }
  const TextEncoder& encoder() const noexcept { return *encoder_; }
  const RetrievalConfig& config() const noexcept { return config_; }
  /// What node scores compare with: "0.7 visual + 0.3 caption", "visual" or "label embeddings".
  const std::string& featureSource() const noexcept { return feature_source_; }
  /// The relation thresholds in use (the graph's, from its metadata, else the defaults).
  const RelationConfig& relationConfig() const noexcept { return relations_; }
  /// The direction (world, horizontal) the front of a node faces, when the graph records it.
  std::optional<Eigen::Vector2f> frontOf(std::uint32_t node) const;

  struct Impl;  // the engine's internals (retrieval.cpp)

 private:
  const OctreeGraph* graph_;
  const TextEncoder* encoder_;
  RetrievalConfig config_;
  RelationConfig relations_;
  std::size_t dim_ = 0;
  std::vector<float> combined_;  // nodes × dim_, row-major
  std::vector<std::uint32_t> label_of_;             // per node: index into the unique labels
  std::vector<std::string> label_norm_;             // per unique label: canonicalNoun
  std::vector<std::vector<float>> label_features_;  // per unique label (empty: not encodable)
  std::unordered_map<std::uint32_t, Eigen::Vector2f> fronts_;  // node index → unit direction
  std::string feature_source_;
  std::vector<std::string> vocabulary_;
  QueryParser parser_;
  struct RoomCache;                   // the walls seen from above, gathered by the first query
  std::shared_ptr<RoomCache> room_;  // that needs them (retrieval.cpp)
};

/// Normalised text with its last word singular ("Office Chairs" → "office chair").
std::string canonicalNoun(std::string_view text);

}  // namespace og
