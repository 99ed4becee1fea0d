#pragma once
// A structured retrieval query: the paper's Query(target) and Query(reference, relation, target).
// Written by the natural-language parser or an LLM planner, executed by the retrieval engine.
// JSON schema: docs/query-language.md.
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace og {

/// How the target relates to its anchor(s). `Between` takes two anchors, every other one.
enum class QueryRelation {
  Closest,   ///< the target candidate nearest to the anchor
  Farthest,  ///< the target candidate farthest from the anchor
  Between,   ///< between two anchors (in the middle of them)
  On,        ///< resting on / supported by the anchor
  Under,     ///< beneath the anchor, touching or close (the inverse of on; "supporting")
  Above,     ///< higher than the anchor, over its footprint, contact not required
  Below,     ///< lower than the anchor, under its footprint, contact not required
  Left,      ///< to the left of the anchor (in the plan's frame)
  Right,     ///< to the right of the anchor
  Front,     ///< in front of the anchor
  Behind,    ///< behind the anchor
  Near,      ///< next to / beside the anchor
  Inside,    ///< within the anchor's volume
  Contains,  ///< holds the anchor inside its volume (the inverse of inside)
  Corner,    ///< in a corner of the room: near two walls that meet (no anchor)
  Middle,    ///< in the middle of the room: the farthest from every wall (no anchor)
};

/// A size superlative on the target ("the largest chair"): among the target's candidates (those
/// that satisfy the relation, when there is one and some do), the one with the extreme box.
enum class SizeOrder {
  Largest,   ///< the largest box volume ("largest", "biggest", "larger", "bigger")
  Smallest,  ///< the smallest box volume ("smallest", "littlest", "smaller")
  Tallest,   ///< the largest box height ("tallest", "taller")
  Shortest,  ///< the smallest box height ("shortest", "shorter")
};

/// The JSON name: "largest", "smallest", "tallest", "shortest".
std::string_view sizeOrderName(SizeOrder order);
/// The order with that exact name, or nullopt.
std::optional<SizeOrder> sizeOrderFromName(std::string_view name);

/// All relations, in declaration order.
const std::vector<QueryRelation>& allRelations();
/// The JSON / CLI name: "closest", "farthest", "between", "on", ...
std::string_view relationName(QueryRelation relation);
/// The relation with that exact name, or nullopt.
std::optional<QueryRelation> relationFromName(std::string_view name);
/// True for left/right/front/behind, the relations whose meaning depends on a viewpoint.
bool isDirectional(QueryRelation relation);
/// True for corner and middle, the relations to the room itself (they take no anchor).
bool isRoomRelation(QueryRelation relation);
/// Anchors the relation needs: 2 for Between, 0 for the room relations, else 1.
int anchorCount(QueryRelation relation);

/// An optional value kept on the heap and copied deeply, so a plan can hold a sub-plan.
template <class T>
class Boxed {
 public:
  Boxed() = default;
  Boxed(T value) : ptr_(std::make_unique<T>(std::move(value))) {}  // NOLINT: implicit on purpose
  Boxed(const Boxed& other) : ptr_(other.ptr_ ? std::make_unique<T>(*other.ptr_) : nullptr) {}
  Boxed(Boxed&&) noexcept = default;
  Boxed& operator=(const Boxed& other) {
    if (this != &other) ptr_ = other.ptr_ ? std::make_unique<T>(*other.ptr_) : nullptr;
    return *this;
  }
  Boxed& operator=(Boxed&&) noexcept = default;
  ~Boxed() = default;

  bool has_value() const noexcept { return ptr_ != nullptr; }
  explicit operator bool() const noexcept { return has_value(); }
  const T& operator*() const { return *ptr_; }
  T& operator*() { return *ptr_; }
  const T* operator->() const { return ptr_.get(); }
  T* operator->() { return ptr_.get(); }
  void reset() noexcept { ptr_.reset(); }

  friend bool operator==(const Boxed& a, const Boxed& b) {
    if (!a.ptr_ || !b.ptr_) return !a.ptr_ && !b.ptr_;
    return *a.ptr_ == *b.ptr_;
  }

 private:
  std::unique_ptr<T> ptr_;
};

struct QueryPlan;

/// A further relation the same target must satisfy ("and closest to the window"): the
/// relation and its anchors, which are plans as in QueryPlan::anchors.
struct QueryCondition {
  QueryRelation relation = QueryRelation::Near;
  std::vector<QueryPlan> anchors;

  bool operator==(const QueryCondition& other) const;
};

/// One object description. Without a relation it is Query(target); with one it is
/// Query(anchors, relation, target): the target candidate that best satisfies `relation` to
/// the anchor candidates. An anchor is itself a plan, so "the lamp on the nightstand closest
/// to the bed" is {lamp, on, [{nightstand, closest, [{bed}]}]}.
struct QueryPlan {
  /// The object class as a noun phrase, singular and lower case ("office chair").
  std::string target;
  /// Words describing the target that are not part of its class name ("red"), in utterance
  /// order; filled when a vocabulary separated them from the class name.
  std::vector<std::string> attributes;
  /// Absent: Query(target).
  std::optional<QueryRelation> relation;
  /// "the largest chair": the candidate with the extreme box wins (SizeOrder).
  std::optional<SizeOrder> size;
  /// The reference objects: none without a relation, 2 for between, else 1.
  std::vector<QueryPlan> anchors;
  /// Further relations the target must satisfy as well, in utterance order ("the chair next
  /// to the desk and closest to the window": `near` desk, and `closest` window). Only with a
  /// relation; at most kMaxConditions. The target is the candidate that satisfies them all.
  std::vector<QueryCondition> conditions;
  /// Viewpoint for left/right/front/behind (of the relation and of every condition): empty =
  /// the world frame; else the viewer faces the front of this object.
  Boxed<QueryPlan> facing;
  /// The parser was given a vocabulary and `target` is not in it (informational).
  bool unknown = false;

  bool operator==(const QueryPlan& other) const = default;
};

inline bool QueryCondition::operator==(const QueryCondition& other) const {
  return relation == other.relation && anchors == other.anchors;
}

/// The most further conditions a plan node may carry (besides its relation).
inline constexpr int kMaxConditions = 3;

/// Calls f on each direct sub-plan of `plan` (a QueryPlan, const or not): the relation's
/// anchors, each condition's anchors, then the facing plan.
template <class Plan, class F>
void forEachSubPlan(Plan& plan, F&& f) {
  for (auto& anchor : plan.anchors) f(anchor);
  for (auto& cond : plan.conditions)
    for (auto& anchor : cond.anchors) f(anchor);
  if (plan.facing) f(*plan.facing);
}

/// Whether the plan's relation or one of its conditions is left/right/front/behind.
bool hasDirectional(const QueryPlan& plan);

/// A bare Query(target).
QueryPlan targetPlan(std::string target);
/// Query(anchors, relation, target).
QueryPlan relationPlan(std::string target, QueryRelation relation, std::vector<QueryPlan> anchors);

/// The most relation levels a plan may nest (a bare target has depth 0).
inline constexpr int kMaxPlanDepth = 3;

/// QueryRelation levels: 0 for a bare target, else 1 + the deepest anchor (of the relation or
/// a condition) or facing plan.
int planDepth(const QueryPlan& plan);

/// The text to encode for a node: attributes then target ("red office chair").
std::string nounText(const QueryPlan& plan);

/// Every target noun of the plan marked unknown, depth first, without duplicates.
std::vector<std::string> unknownNouns(const QueryPlan& plan);

/// Why the plan is invalid (naming the offending node, e.g. "anchors[0]: between needs 2
/// anchors, got 1"), or nullopt when it is valid.
std::optional<std::string> validatePlan(const QueryPlan& plan, int max_depth = kMaxPlanDepth);

/// Thrown by planFromJson with the reason the JSON is not a valid plan.
class InvalidPlan : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The canonical JSON of a plan: optional keys only when set, a bare anchor as a string.
nlohmann::json toJson(const QueryPlan& plan);
/// A validated plan from JSON (strings accepted as bare anchors, "frame": "world" accepted);
/// throws InvalidPlan naming the offending key and the problem.
QueryPlan planFromJson(const nlohmann::json& json, int max_depth = kMaxPlanDepth);
/// A validated plan from a JSON file; InputError naming the file for a missing file, bad JSON or
/// an invalid plan.
QueryPlan loadQueryPlan(const std::filesystem::path& file, int max_depth = kMaxPlanDepth);
/// Why the JSON is not a valid plan, or nullopt.
std::optional<std::string> validatePlanJson(const nlohmann::json& json,
                                            int max_depth = kMaxPlanDepth);

/// The plan's relation and its conditions' ("near and closest", quoted: "'near' and
/// 'closest'"); empty without a relation.
std::string relationList(const QueryPlan& plan, bool quoted = false);

/// One line in the paper's notation, e.g.
/// Query(Query(Query("bed"), closest, "nightstand"), on, "lamp").
std::string formatPlan(const QueryPlan& plan);
/// An indented tree for people, one node per line.
std::string describePlan(const QueryPlan& plan);
/// What `octree-graph parse` prints: formatPlan, describePlan, then the unknown nouns if any.
std::string parsedPlanText(const QueryPlan& plan);

}  // namespace og
