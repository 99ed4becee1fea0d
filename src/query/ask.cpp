#include "og/query/ask.hpp"

#include "og/core/error.hpp"

namespace og {

AskResult ask(const Retriever& retriever, std::string_view utterance, const LlmPlanner* llm) {
  AskResult out;
  const PlannedQuery planned = planQuery(utterance, retriever.parser(), llm);
  out.source = planned.source;
  if (!planned.ok()) {
    out.reason = planned.reason();
    return out;
  }
  TextFeatures features;
  try {
    features = retriever.encodeNouns(*planned.plan);
  } catch (const InputError& e) {
    out.reason = e.what();
    return out;
  }
  out.answer = retriever.execute(*planned.plan, features);
  if (planned.source == PlanSource::Llm)
    out.answer.notes.push_back("plan from the LLM planner (the parser: " + planned.parser_reason + ")");
  out.understood = true;
  return out;
}

std::string notUnderstoodText(std::string_view reason) {
  constexpr std::string_view prefix = "not understood";
  return reason.starts_with(prefix) ? std::string(reason) : std::string(prefix) + ": " + std::string(reason);
}

}  // namespace og
