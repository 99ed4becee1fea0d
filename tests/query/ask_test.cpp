// og::ask: the one parser → LLM → execute policy of the query and plan commands, the demo and
// the server.
#include "og/query/ask.hpp"

#include <gtest/gtest.h>

#include "fake_llm_server.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "retrieval_scenes.hpp"

namespace og {
namespace {

using llm_test::always;
using llm_test::configFor;
using llm_test::FakeLlmServer;
using retrieval_test::labelledInputs;

const char* kOdd = "the lamp with the shade";  // the parser does not understand it

OctreeGraph lampAndTable(const TextEncoder& enc) {
  using V = Eigen::Vector3f;
  return buildOctreeGraph(labelledInputs({{1, "table", V(0, 0, 0), V(1, 1, 0.75f)},
                                          {2, "lamp", V(0.4f, 0.4f, 0.75f), V(0.6f, 0.6f, 1.2f)},
                                          {3, "chair", V(1.5f, 0, 0), V(2, 0.5f, 0.9f)}},
                                         enc));
}

TEST(Ask, ParserFirstThenTheLlm) {
  HashTextEncoder enc;
  const OctreeGraph graph = lampAndTable(enc);
  const Retriever retriever(graph, enc);

  const AskResult parsed = ask(retriever, "the lamp on the table");
  ASSERT_TRUE(parsed.understood) << parsed.reason;
  EXPECT_EQ(parsed.source, PlanSource::Parser);
  EXPECT_EQ(parsed.answer.best().id, 2u);
  EXPECT_TRUE(parsed.answer.notes.empty());

  const AskResult alone = ask(retriever, kOdd);
  EXPECT_FALSE(alone.understood);
  EXPECT_NE(alone.reason.find("(no LLM configured)"), std::string::npos) << alone.reason;

  FakeLlmServer server(always(R"({"target": "lamp"})"));
  const LlmPlanner llm(configFor(server), retriever.vocabulary());
  const AskResult planned = ask(retriever, kOdd, &llm);
  ASSERT_TRUE(planned.understood) << planned.reason;
  EXPECT_EQ(planned.source, PlanSource::Llm);
  EXPECT_EQ(planned.answer.best().id, 2u);
  ASSERT_EQ(planned.answer.notes.size(), 1u);
  EXPECT_NE(planned.answer.notes[0].find("plan from the LLM planner"), std::string::npos);
  // The parser's plans never reach the LLM.
  EXPECT_TRUE(ask(retriever, "the chair", &llm).understood);
  EXPECT_EQ(server.requests().size(), 1u);
}

// One wording for every front end (query, plan --to-query, the server, Python): the parser's
// reason already says "not understood"; the encoder's does not.
TEST(Ask, NotUnderstoodTextHasOnePrefix) {
  HashTextEncoder enc;
  const Retriever retriever(lampAndTable(enc), enc);
  const AskResult alone = ask(retriever, kOdd);
  ASSERT_FALSE(alone.understood);
  EXPECT_EQ(notUnderstoodText(alone.reason), alone.reason);
  EXPECT_EQ(notUnderstoodText(alone.reason).rfind("not understood: ", 0), 0u);
  EXPECT_EQ(notUnderstoodText("the encoder cannot encode 'zorb'"), "not understood: the encoder cannot encode 'zorb'");
}

}  // namespace
}  // namespace og
