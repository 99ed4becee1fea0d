// LLM replies (og/query): the chat-completion response body (chatContentFromResponse), the JSON
// object in the assistant's text (extractJsonObject) and the plan in it (planFromJson, whose
// InvalidPlan is the expected answer to a bad plan).
#include "fuzz_common.hpp"
#include "og/query/llm_client.hpp"
#include "og/query/llm_planner.hpp"
#include "og/query/query_plan.hpp"

namespace {

void planOf(std::string_view reply) {
  const og::JsonExtraction e = og::extractJsonObject(reply);
  if (!e.json) {
    og::fuzz::use(e.problem);
    return;
  }
  og::fuzz::use(og::validatePlanJson(*e.json));
  try {
    const og::QueryPlan plan = og::planFromJson(*e.json);
    og::fuzz::use(og::formatPlan(plan));
    if (og::validatePlan(plan)) std::abort();  // planFromJson returned an invalid plan
  } catch (const og::InvalidPlan&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  return og::fuzz::expectInputError([&] {
    planOf(text);
    const og::ChatResult chat = og::chatContentFromResponse(text);
    if (chat) planOf(chat.content());
  });
}
