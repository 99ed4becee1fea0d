#pragma once
// The LLM planner: asks an OpenAI-compatible chat model for the QueryPlan JSON of an utterance
// the deterministic parser did not understand, validates it, retries with the problem fed back,
// or fails with a reason. planQuery() is the front end: parser first, then the LLM.
// Guide: docs/llm-planner.md; plan schema: docs/query-language.md.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "og/query/llm_client.hpp"
#include "og/query/llm_config.hpp"
#include "og/query/parser.hpp"
#include "og/query/query_plan.hpp"

namespace og {

/// The most vocabulary names listed in the system prompt (the rest are left out).
inline constexpr std::size_t kMaxPromptVocabulary = 500;

/// The system prompt: the task, the plan JSON schema of Query(target) and
/// Query(reference, relation, target), every relation, the frame and depth rules, worked
/// examples, how to decline, and (when given) the scene's class names to prefer.
std::string llmSystemPrompt(const std::vector<std::string>& vocabulary = {},
                            int max_depth = kMaxPlanDepth);

/// The JSON object found in a model reply, or why there is none.
struct JsonExtraction {
  std::optional<nlohmann::json> json;
  std::string problem;  ///< set when json is absent
};

/// The one JSON object in `reply`: the whole text, else the inside of code fences, else a
/// balanced {...} in surrounding prose; <think>...</think> blocks are ignored. No object,
/// an unparsable one, or several different ones is a problem.
JsonExtraction extractJsonObject(std::string_view reply);

/// One request of a planning run: the reply received and why it was rejected.
struct LlmAttempt {
  std::string reply;    ///< the assistant's text ("" when the request itself failed)
  std::string problem;  ///< empty for the accepted reply
};

/// A plan from the LLM, or the failure; with every attempt for --explain.
struct LlmPlanResult {
  std::optional<QueryPlan> plan;
  std::optional<LlmError> error;     ///< set exactly when plan is absent
  std::vector<LlmAttempt> attempts;  ///< one per request sent
  bool ok() const noexcept { return plan.has_value(); }
};

/// Turns utterances into plans with a chat model. plan() is const and thread-safe.
class LlmPlanner {
 public:
  /// With a vocabulary, the prompt lists the class names, a plan noun that matches one
  /// (ignoring case, punctuation and a plural head word) takes its spelling, and others are
  /// marked unknown, as the parser does. Validates the config (InputError).
  explicit LlmPlanner(LlmConfig config, std::vector<std::string> vocabulary = {},
                      int max_depth = kMaxPlanDepth);

  /// False when no endpoint is configured: plan() then fails with NotConfigured.
  bool configured() const noexcept { return client_.config().configured(); }

  /// Sends the system prompt and the utterance; a reply without a valid plan is answered with
  /// the problem and asked again, up to config().max_retries times. HTTP, connection and
  /// timeout failures and a declining model end the run at once.
  LlmPlanResult plan(std::string_view utterance) const;

  const std::string& systemPrompt() const noexcept { return system_prompt_; }
  const LlmConfig& config() const noexcept { return client_.config(); }
  const LlmClient& client() const noexcept { return client_; }

 private:
  LlmClient client_;
  std::vector<std::string> vocabulary_;
  int max_depth_;
  std::string system_prompt_;
};

/// Which planner produced a plan.
enum class PlanSource { Parser, Llm };
/// "parser" or "llm".
std::string_view planSourceName(PlanSource source);

/// The outcome of planQuery.
struct PlannedQuery {
  std::optional<QueryPlan> plan;
  PlanSource source = PlanSource::Parser;  ///< who produced `plan` (Parser when none did)
  std::string parser_reason;               ///< the parser's "not understood" reason, or ""
  bool llm_available = false;              ///< an LLM planner was given and configured
  std::optional<LlmPlanResult> llm;        ///< set when the LLM was asked
  bool ok() const noexcept { return plan.has_value(); }
  /// Why there is no plan: the parser's reason, then the LLM's error or "no LLM configured".
  std::string reason() const;
};

/// The plan of an utterance: the deterministic parser first; when it does not understand and
/// `llm` is non-null and configured, the LLM planner.
PlannedQuery planQuery(std::string_view utterance, const QueryParser& parser,
                       const LlmPlanner* llm = nullptr);

}  // namespace og
