#pragma once
// One loaded graph with what answers and plans on it: the text encoder (chosen as `query`
// chooses it), the retrieval engine, the LLM fallback, the path planner, goal resolution and the
// plan JSON. `query`, `plan`, the demo, `serve` and the Python module's Scene run on it.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "og/graph/octree_graph.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/planning/planner.hpp"
#include "og/planning/planner_config.hpp"
#include "og/query/ask.hpp"
#include "og/query/llm_config.hpp"
#include "og/query/retrieval.hpp"

namespace og {

struct SessionOptions {
  bool enable_query = true;  ///< build the text encoder and retriever
  bool enable_plan = true;   ///< allow planning (the grid is built on the first plan)
  /// The server's rules: queries need node features (labels alone make poor answers in a
  /// viewer) and planning needs nodes; the command line answers from labels and plans on any
  /// graph.
  bool strict_capabilities = false;
  TextEncoderKind encoder = TextEncoderKind::Auto;
  std::filesystem::path data_dir{};  ///< the CLIP table's folder
  RetrievalConfig retrieval{};
  PlannerConfig planner{};
  std::optional<LlmConfig> llm{};  ///< fallback for utterances the parser does not understand
};

/// Where a plan should end: a point, next to the node with an id, or next to the best answer
/// of a text. Exactly one is set.
struct PlanGoal {
  std::optional<Eigen::Vector3d> point{};
  std::optional<std::uint32_t> node_id{};
  std::optional<std::string> text{};
};

/// A goal made concrete, or why it cannot be.
struct ResolvedGoal {
  enum class Failure { None, UnknownNode, QueryUnavailable, NotUnderstood, NoAnswer };
  std::optional<Eigen::Vector3d> point;
  std::optional<std::uint32_t> node_index;  ///< for node and text goals
  Failure failure = Failure::None;
  std::string message;  ///< what went wrong ("" on success)
  std::optional<AskResult> asked;  ///< a text goal's answer (for who planned it)
  bool ok() const noexcept { return failure == Failure::None; }
};

class SceneSession {
 public:
  /// A capability that cannot be set up (no node features, an encoder that fails) is off, with
  /// the reason; nothing throws for it here.
  SceneSession(OctreeGraph graph, SessionOptions options = {});
  /// The same over a graph shared with its other users (e.g. the Python module's graph object),
  /// which must not change while the session lives.
  SceneSession(std::shared_ptr<const OctreeGraph> graph, SessionOptions options = {});
  SceneSession(const SceneSession&) = delete;
  SceneSession& operator=(const SceneSession&) = delete;

  const OctreeGraph& graph() const noexcept { return *graph_; }
  const SessionOptions& options() const noexcept { return options_; }
  bool canQuery() const noexcept { return retriever_ != nullptr; }
  bool canPlan() const noexcept { return plan_off_.empty(); }
  /// Why query / plan is off ("" when on).
  const std::string& queryUnavailable() const noexcept { return query_off_; }
  const std::string& planUnavailable() const noexcept { return plan_off_; }
  /// The text encoder queries use and why it was chosen (empty when query is off).
  const std::string& encoderName() const noexcept { return encoder_name_; }
  const std::string& encoderReason() const noexcept { return encoder_reason_; }
  /// The retrieval engine; InputError with queryUnavailable() when off.
  const Retriever& retriever() const;

  /// og::ask with this session's engine and LLM fallback; InputError when query is off.
  AskResult ask(std::string_view utterance) const;

  /// The node a goal names (its id, or the best answer of its text).
  ResolvedGoal resolveGoal(const PlanGoal& goal) const;

  /// Plans from `from` to a resolved goal (InputError for an unresolved one or when planning is
  /// off). The grid is built on the first call; calls are serialised.
  PlanResult plan(const Eigen::Vector3d& from, const ResolvedGoal& goal,
                  std::optional<SearchAlgorithm> algorithm = std::nullopt);
  /// An answer as `query --json` prints it and POST /api/query returns it: {"text", "understood":
  /// true, "plan", "answers" (at most `top`, 0 = all; og::toJson(Answer)), "best" (the first
  /// answer's id, null for none), "features", "steps", "notes", "source" ("parser", "llm" or
  /// "plan file"), "encoder": {"name", "reason"}}.
  nlohmann::json answerJson(const std::string& text, const Answer& answer, std::string_view source,
                            std::size_t top = 5) const;
  /// planJson for a result of plan() on `goal`.
  nlohmann::json planJson(const PlanResult& result, const ResolvedGoal& goal);
  /// The grid planner (built on first use); InputError when planning is off or the grid fails.
  GridPlanner& planner();
  /// Builds the grid now (a server at start-up); a grid that fails turns planning off with the
  /// reason instead of throwing.
  void buildPlanner();

 private:
  std::shared_ptr<const OctreeGraph> graph_;
  SessionOptions options_;
  std::unique_ptr<TextEncoder> encoder_;
  std::string encoder_name_, encoder_reason_, query_off_, plan_off_;
  std::unique_ptr<Retriever> retriever_;
  std::unique_ptr<LlmPlanner> llm_;
  std::unique_ptr<GridPlanner> planner_;
  std::mutex planner_mutex_;
};

}  // namespace og
