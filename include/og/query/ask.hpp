#pragma once
// An utterance answered with the one policy every front end uses (the `query` and `plan`
// commands, the demo, the server): the deterministic parser first, the LLM planner for what it
// does not understand (when one is configured), then the retrieval engine.
#include <string>
#include <string_view>

#include "og/query/llm_planner.hpp"
#include "og/query/retrieval.hpp"

namespace og {

/// The outcome of ask().
struct AskResult {
  bool understood = false;
  /// Why it was not understood: the parser's reason, then the LLM's error or "no LLM
  /// configured", or the noun the text encoder cannot encode.
  std::string reason;
  PlanSource source = PlanSource::Parser;  ///< who planned it
  Answer answer;  ///< when understood; its notes say when the LLM planned it
};

/// Plans `utterance` (planQuery with `llm`, which may be null) and executes the plan. An
/// utterance whose nouns the encoder cannot encode is not understood. Other InputErrors of the
/// execution (e.g. an encoder of another dimension) propagate.
AskResult ask(const Retriever& retriever, std::string_view utterance, const LlmPlanner* llm = nullptr);

/// What every front end says of an utterance not understood: "not understood: REASON" (the
/// reason as it is when it already starts so, as PlannedQuery::reason() does).
std::string notUnderstoodText(std::string_view reason);

}  // namespace og
