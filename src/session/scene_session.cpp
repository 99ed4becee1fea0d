#include "og/session/scene_session.hpp"

#include <fmt/format.h>

#include "og/core/error.hpp"
#include "og/planning/plan_json.hpp"
#include "og/query/graph_encoder.hpp"

namespace og {

SceneSession::SceneSession(OctreeGraph graph, SessionOptions options)
    : SceneSession(std::make_shared<const OctreeGraph>(std::move(graph)), std::move(options)) {}

SceneSession::SceneSession(std::shared_ptr<const OctreeGraph> graph, SessionOptions options)
    : graph_(std::move(graph)), options_(std::move(options)) {
  if (!options_.enable_query) {
    query_off_ = "queries are off";
  } else if (options_.strict_capabilities && (graph_->nodes.empty() || graph_->visualDim() == 0)) {
    query_off_ = "the graph has no node features";
  } else {
    try {
      GraphEncoder chosen = textEncoderForGraph(*graph_, options_.encoder, options_.data_dir);
      encoder_ = std::move(chosen.encoder);
      encoder_reason_ = chosen.reason;
      encoder_name_ = encoder_->name();
      retriever_ = std::make_unique<Retriever>(*graph_, *encoder_, options_.retrieval);
      if (options_.llm) llm_ = std::make_unique<LlmPlanner>(*options_.llm, retriever_->vocabulary());
    } catch (const std::exception& e) {
      retriever_.reset();
      encoder_.reset();
      encoder_name_.clear();
      encoder_reason_.clear();
      query_off_ = e.what();
    }
  }
  if (!options_.enable_plan)
    plan_off_ = "planning is off";
  else if (options_.strict_capabilities && graph_->nodes.empty())
    plan_off_ = "the graph has no nodes";
}

const Retriever& SceneSession::retriever() const {
  if (!retriever_) throw InputError(query_off_);
  return *retriever_;
}

AskResult SceneSession::ask(std::string_view utterance) const {
  return og::ask(retriever(), utterance, llm_.get());
}

ResolvedGoal SceneSession::resolveGoal(const PlanGoal& goal) const {
  ResolvedGoal r;
  using F = ResolvedGoal::Failure;
  if (goal.point) {
    r.point = goal.point;
  } else if (goal.node_id) {
    r.node_index = graph_->findNode(*goal.node_id);
    if (!r.node_index) {
      r.failure = F::UnknownNode;
      r.message = fmt::format("no node with id {}", *goal.node_id);
    }
  } else if (goal.text) {
    if (!retriever_) {
      r.failure = F::QueryUnavailable;
      r.message = query_off_;
      return r;
    }
    r.asked = ask(*goal.text);
    if (!r.asked->understood) {
      r.failure = F::NotUnderstood;
      r.message = notUnderstoodText(r.asked->reason);
    } else if (r.asked->answer.empty()) {
      r.failure = F::NoAnswer;
      r.message = fmt::format("no object answers \"{}\"", *goal.text);
    } else {
      r.node_index = r.asked->answer.best().index;
    }
  } else {
    throw InputError("a plan needs a goal: a point, a node id or a text");
  }
  return r;
}

GridPlanner& SceneSession::planner() {
  if (!plan_off_.empty()) throw InputError(plan_off_);
  if (!planner_) planner_ = std::make_unique<GridPlanner>(GridPlanner::fromGraph(*graph_, options_.planner));
  return *planner_;
}

void SceneSession::buildPlanner() {
  const std::lock_guard lock(planner_mutex_);
  if (!plan_off_.empty() || planner_) return;
  try {
    planner_ = std::make_unique<GridPlanner>(GridPlanner::fromGraph(*graph_, options_.planner));
  } catch (const std::exception& e) {
    plan_off_ = e.what();
  }
}

PlanResult SceneSession::plan(const Eigen::Vector3d& from, const ResolvedGoal& goal,
                              std::optional<SearchAlgorithm> algorithm) {
  if (!goal.ok()) throw InputError(goal.message);
  const std::lock_guard lock(planner_mutex_);
  GridPlanner& p = planner();
  return goal.node_index ? planToNode(p, *graph_, from, *goal.node_index, algorithm)
                         : p.plan(from, *goal.point, algorithm);
}

nlohmann::json SceneSession::answerJson(const std::string& text, const Answer& answer, std::string_view source,
                                        std::size_t top) const {
  nlohmann::json j = toJson(answer, top);
  return {{"text", text},
          {"understood", true},
          {"plan", std::move(j["plan"])},
          {"answers", std::move(j["answers"])},
          {"best", answer.empty() ? nlohmann::json(nullptr) : nlohmann::json(answer.best().id)},
          {"features", answer.features},
          {"steps", answer.steps},
          {"notes", answer.notes},
          {"source", source},
          {"encoder", {{"name", encoder_name_}, {"reason", encoder_reason_}}}};
}

nlohmann::json SceneSession::planJson(const PlanResult& result, const ResolvedGoal& goal) {
  const std::lock_guard lock(planner_mutex_);
  return og::planJson(result, planner(), *graph_, goal.node_index);
}

}  // namespace og
