// The chat client, the LLM planner and planQuery against a fake OpenAI-compatible server that
// the test runs on 127.0.0.1 (an ephemeral port, a background thread).
#include "og/query/llm_planner.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

#include "fake_llm_server.hpp"

namespace og {
namespace {

using nlohmann::json;
using llm_test::always;
using llm_test::completion;
using llm_test::configFor;
using llm_test::FakeLlmServer;
using llm_test::HttpReply;
using llm_test::inTurn;
using llm_test::Recorded;

// A 127.0.0.1 port that refuses connections: bound, not listening, held while alive.
class RefusingPort {
 public:
  RefusingPort() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    if (fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) {
      socklen_t len = sizeof addr;
      if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
        port_ = ntohs(addr.sin_port);
    }
  }
  ~RefusingPort() {
    if (fd_ >= 0) ::close(fd_);
  }
  RefusingPort(const RefusingPort&) = delete;
  RefusingPort& operator=(const RefusingPort&) = delete;
  int port() const { return port_; }

 private:
  int fd_ = -1;
  int port_ = -1;
};

const char* kLampOnTable = R"({"target": "lamp", "relation": "on", "anchors": ["table"]})";

QueryPlan lampOnTable() { return relationPlan("lamp", QueryRelation::On, {targetPlan("table")}); }

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ---------------------------------------------------------------------------------------------
// The client

TEST(LlmClient, PostsTheChatRequestAndReturnsTheContent) {
  FakeLlmServer server(always("hello there"));
  LlmConfig config = configFor(server);
  config.api_key = "sk-test-123";
  const LlmClient client(config);
  EXPECT_EQ(client.url(), server.endpoint() + "/chat/completions");
  const ChatResult result = client.chat({{"system", "be brief"}, {"user", "hi"}});
  ASSERT_TRUE(result.ok()) << result.error().message;
  EXPECT_EQ(result.content(), "hello there");

  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 1u);
  const Recorded& r = requests[0];
  EXPECT_EQ(r.path, "/v1/chat/completions");
  EXPECT_EQ(r.authorization, "Bearer sk-test-123");
  EXPECT_EQ(r.content_type, "application/json");
  EXPECT_EQ(r.body["model"], "test-model");
  EXPECT_EQ(r.body["temperature"], 0.0);
  EXPECT_EQ(r.body["stream"], false);
  EXPECT_EQ(r.body["response_format"], (json{{"type", "json_object"}}));
  EXPECT_FALSE(r.body.contains("max_tokens"));
  EXPECT_EQ(r.body["messages"], (json::array({{{"role", "system"}, {"content", "be brief"}},
                                              {{"role", "user"}, {"content", "hi"}}})));
  EXPECT_EQ(r.body, client.requestBody({{"system", "be brief"}, {"user", "hi"}}));
}

TEST(LlmClient, OptionalFieldsFollowTheConfig) {
  FakeLlmServer server(always("ok"));
  LlmConfig config = configFor(server);
  config.json_mode = false;
  config.max_tokens = 300;
  config.temperature = 0.5;
  ASSERT_TRUE(LlmClient(config).chat({{"user", "hi"}}).ok());
  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].authorization, "");  // no key, no header
  EXPECT_FALSE(requests[0].body.contains("response_format"));
  EXPECT_EQ(requests[0].body["max_tokens"], 300);
  EXPECT_EQ(requests[0].body["temperature"], 0.5);
}

TEST(LlmClient, Http500CarriesTheServersMessage) {
  FakeLlmServer server([](int, const json&) {
    return HttpReply{500, R"({"error": {"message": "model crashed", "type": "server_error"}})"};
  });
  const ChatResult result = LlmClient(configFor(server)).chat({{"user", "hi"}});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().kind, LlmErrorKind::HttpStatus);
  EXPECT_EQ(result.error().http_status, 500);
  EXPECT_EQ(result.error().message,
            "HTTP 500 from " + server.endpoint() + "/chat/completions: model crashed");
}

TEST(LlmClient, Http401HintsAtTheKey) {
  FakeLlmServer server([](int, const json&) {
    return HttpReply{401, R"({"error": {"message": "Incorrect API key provided"}})"};
  });
  const ChatResult result = LlmClient(configFor(server)).chat({{"user", "hi"}});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().kind, LlmErrorKind::HttpStatus);
  EXPECT_EQ(result.error().http_status, 401);
  EXPECT_TRUE(contains(result.error().message, "HTTP 401"));
  EXPECT_TRUE(contains(result.error().message, "Incorrect API key provided"));
  EXPECT_TRUE(contains(result.error().message, "check the API key: OG_LLM_API_KEY"));
}

TEST(LlmClient, UnknownPathIs404WithAnEndpointHint) {
  FakeLlmServer server(always("unused"));
  LlmConfig config = configFor(server);
  config.endpoint = "http://127.0.0.1:" + std::to_string(server.port()) + "/api";
  const ChatResult result = LlmClient(config).chat({{"user", "hi"}});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().http_status, 404);
  EXPECT_TRUE(contains(result.error().message, "check the endpoint")) << result.error().message;
}

TEST(LlmClient, ConnectionRefused) {
  RefusingPort port;
  ASSERT_GT(port.port(), 0);
  LlmConfig config;
  config.endpoint = "http://127.0.0.1:" + std::to_string(port.port()) + "/v1";
  config.model = "m";
  config.timeout_seconds = 2;
  const ChatResult result = LlmClient(config).chat({{"user", "hi"}});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().kind, LlmErrorKind::Connection);
  EXPECT_EQ(result.error().message, "cannot connect to " + config.endpoint +
                                        "/chat/completions (connection refused or host "
                                        "unreachable)");
}

TEST(LlmClient, HttpsEndpointsGetATlsClient) {
  // The TLS build of cpp-httplib makes a client; the refused connection is reported as such.
  RefusingPort port;
  LlmConfig config;
  config.endpoint = "https://127.0.0.1:" + std::to_string(port.port()) + "/v1";
  config.model = "m";
  const ChatResult result = LlmClient(config).chat({{"user", "hi"}});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().kind, LlmErrorKind::Connection);
  EXPECT_TRUE(contains(result.error().message, "cannot connect to " + config.endpoint))
      << result.error().message;
}

TEST(LlmClient, SlowServerTimesOut) {
  FakeLlmServer server(always(kLampOnTable), /*hold=*/true);
  LlmConfig config = configFor(server);
  config.timeout_seconds = 0.2;
  const ChatResult result = LlmClient(config).chat({{"user", "hi"}});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().kind, LlmErrorKind::Timeout);
  EXPECT_TRUE(contains(result.error().message, "within 0.2 s")) << result.error().message;
}

TEST(LlmClient, NonCompletionAnswersAreBadResponses) {
  FakeLlmServer server([](int i, const json&) {
    return i == 0 ? HttpReply{200, "<html>proxy login</html>"} : HttpReply{200, R"({"choices": []})"};
  });
  const LlmClient client(configFor(server));
  const ChatResult html = client.chat({{"user", "hi"}});
  ASSERT_FALSE(html.ok());
  EXPECT_EQ(html.error().kind, LlmErrorKind::BadResponse);
  EXPECT_TRUE(contains(html.error().message, "not JSON ('<html>proxy login</html>')"));
  const ChatResult empty = client.chat({{"user", "hi"}});
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().message, "the server's answer is not a chat completion: no 'choices'");
}

TEST(LlmClient, ContentShapes) {
  EXPECT_EQ(chatContentFromResponse(completion("abc")).content(), "abc");
  EXPECT_EQ(chatContentFromResponse(
                R"({"choices": [{"message": {"content": [{"type": "text", "text": "a"},
                                                         {"type": "text", "text": "b"}]}}]})")
                .content(),
            "ab");
  EXPECT_EQ(chatContentFromResponse(R"({"choices": [{"message": {"content": null}}]})").content(),
            "");
  const ChatResult refused = chatContentFromResponse(
      R"({"choices": [{"message": {"content": null, "refusal": "I cannot help"}}]})");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().kind, LlmErrorKind::Declined);
  EXPECT_EQ(refused.error().message, "the model refused: I cannot help");
  EXPECT_EQ(chatContentFromResponse(R"({"error": {"message": "overloaded"}})").error().message,
            "the server's answer is not a chat completion: it reports an error: overloaded");
  EXPECT_THROW(chatContentFromResponse("{}").content(), std::logic_error);
}

TEST(LlmClient, UnconfiguredFailsWithoutARequest) {
  const ChatResult result = LlmClient(LlmConfig{}).chat({{"user", "hi"}});
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().kind, LlmErrorKind::NotConfigured);
  EXPECT_EQ(LlmClient(LlmConfig{}).url(), "");
  LlmConfig bad;
  bad.endpoint = "http://h/v1";  // no model
  EXPECT_THROW(LlmClient{bad}, InputError);
}

// ---------------------------------------------------------------------------------------------
// Finding the JSON in a reply

TEST(LlmJson, ExtractsTheObject) {
  const json plan = json::parse(kLampOnTable);
  EXPECT_EQ(extractJsonObject(kLampOnTable).json, plan);
  EXPECT_EQ(extractJsonObject(std::string("```json\n") + kLampOnTable + "\n```").json, plan);
  EXPECT_EQ(extractJsonObject(std::string("Sure! Here is the plan:\n```\n") + kLampOnTable +
                              "\n```\nLet me know if you need more.")
                .json,
            plan);
  EXPECT_EQ(extractJsonObject(std::string("The plan is ") + kLampOnTable + ", as asked.").json,
            plan);
  EXPECT_EQ(
      extractJsonObject(std::string("<think>maybe {\"target\": \"bed\"}?</think>\n") + kLampOnTable)
          .json,
      plan);
  EXPECT_EQ(extractJsonObject(std::string("reasoning {x} done</think>") + kLampOnTable).json, plan);
  // The same object twice is one answer; braces inside strings do not confuse the scan.
  EXPECT_EQ(extractJsonObject(std::string(kLampOnTable) + " again: " + kLampOnTable).json, plan);
  EXPECT_EQ(extractJsonObject(R"(ok {"target": "sign {exit}"} ok)").json,
            (json{{"target", "sign {exit}"}}));
}

TEST(LlmJson, ExplainsWhatIsWrong) {
  EXPECT_EQ(extractJsonObject("  \n").problem, "the reply is empty");
  EXPECT_EQ(extractJsonObject("the lamp on the table").problem,
            "no JSON object found in the reply");
  EXPECT_EQ(extractJsonObject("[1, 2]").problem, "the reply is JSON but not an object");
  EXPECT_EQ(extractJsonObject(R"({"target": "lamp")").problem,
            "the JSON object in the reply is not closed ('{' without '}')");
  const JsonExtraction broken = extractJsonObject(R"(plan: {"target": lamp})");
  EXPECT_FALSE(broken.json);
  EXPECT_TRUE(contains(broken.problem, "the JSON in the reply does not parse: ")) << broken.problem;
  EXPECT_TRUE(contains(broken.problem, "parse error")) << broken.problem;
  EXPECT_EQ(extractJsonObject(R"(either {"target": "lamp"} or {"target": "bed"})").problem,
            "the reply holds 2 different JSON objects; answer with exactly one");
}

// ---------------------------------------------------------------------------------------------
// The planner

TEST(LlmPlanner, GoodReply) {
  FakeLlmServer server(always(kLampOnTable));
  const LlmPlanner planner(configFor(server));
  ASSERT_TRUE(planner.configured());
  const LlmPlanResult result = planner.plan("is there some light on the table?");
  ASSERT_TRUE(result.ok()) << result.error->message;
  EXPECT_EQ(*result.plan, lampOnTable());
  EXPECT_FALSE(result.error);
  ASSERT_EQ(result.attempts.size(), 1u);
  EXPECT_EQ(result.attempts[0].reply, kLampOnTable);
  EXPECT_EQ(result.attempts[0].problem, "");

  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 1u);
  const json& messages = requests[0].body["messages"];
  ASSERT_EQ(messages.size(), 2u);
  EXPECT_EQ(messages[0]["role"], "system");
  EXPECT_EQ(messages[0]["content"], planner.systemPrompt());
  EXPECT_EQ(messages[1],
            (json{{"role", "user"}, {"content", "is there some light on the table?"}}));
}

TEST(LlmPlanner, ReplyInProseAndFences) {
  FakeLlmServer server(always(std::string("Of course. The plan:\n```json\n") + kLampOnTable +
                              "\n```\nThis finds the lamp."));
  const LlmPlanResult result = LlmPlanner(configFor(server)).plan("light on the table");
  ASSERT_TRUE(result.ok()) << result.error->message;
  EXPECT_EQ(*result.plan, lampOnTable());
}

TEST(LlmPlanner, MalformedThenGoodOnRetry) {
  const std::string broken = R"({"target": "lamp", "relation": "on", "anchors": ["table"])";
  FakeLlmServer server(inTurn({broken, kLampOnTable}));
  const LlmPlanResult result = LlmPlanner(configFor(server)).plan("light on the table");
  ASSERT_TRUE(result.ok()) << result.error->message;
  EXPECT_EQ(*result.plan, lampOnTable());
  ASSERT_EQ(result.attempts.size(), 2u);
  EXPECT_EQ(result.attempts[0].reply, broken);
  EXPECT_EQ(result.attempts[0].problem,
            "the JSON object in the reply is not closed ('{' without '}')");
  EXPECT_EQ(result.attempts[1].problem, "");

  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 2u);
  const json& messages = requests[1].body["messages"];
  ASSERT_EQ(messages.size(), 4u);
  EXPECT_EQ(messages[0], requests[0].body["messages"][0]);
  EXPECT_EQ(messages[1], requests[0].body["messages"][1]);
  EXPECT_EQ(messages[2], (json{{"role", "assistant"}, {"content", broken}}));
  EXPECT_EQ(messages[3]["role"], "user");
  const std::string feedback = messages[3]["content"];
  EXPECT_TRUE(contains(feedback, "not closed ('{' without '}')")) << feedback;
  EXPECT_TRUE(contains(feedback, "corrected JSON plan")) << feedback;
}

TEST(LlmPlanner, InvalidSchemaEveryTimeFailsClearly) {
  FakeLlmServer server(always(R"({"target": "lamp", "relation": "between", "anchors": ["bed"]})"));
  const LlmPlanResult result = LlmPlanner(configFor(server)).plan("the lamp amid the bed");
  ASSERT_FALSE(result.ok());
  ASSERT_TRUE(result.error);
  EXPECT_EQ(result.error->kind, LlmErrorKind::InvalidPlan);
  EXPECT_EQ(result.error->message,
            "no valid plan from the LLM in 3 attempts; last problem: not a valid plan: 'between' "
            "needs 2 anchors, got 1");
  EXPECT_EQ(result.attempts.size(), 3u);
  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 3u);
  EXPECT_EQ(requests[2].body["messages"].size(), 6u);  // system, user, then 2 per retry
  const std::string feedback = requests[1].body["messages"][3]["content"];
  EXPECT_TRUE(contains(feedback, "'between' needs 2 anchors, got 1")) << feedback;
}

TEST(LlmPlanner, UnknownKeysAndRelationsAreRejected) {
  FakeLlmServer server(inTurn({R"({"object": "lamp"})", R"({"target": "lamp", "relation": "atop",
                                 "anchors": ["table"]})",
                               "no idea"}));
  const LlmPlanResult result = LlmPlanner(configFor(server)).plan("x");
  ASSERT_FALSE(result.ok());
  ASSERT_EQ(result.attempts.size(), 3u);
  EXPECT_TRUE(contains(result.attempts[0].problem, "unknown key 'object'"));
  EXPECT_TRUE(contains(result.attempts[1].problem, "unknown relation 'atop'"));
  EXPECT_EQ(result.attempts[2].problem, "no JSON object found in the reply");
  EXPECT_EQ(result.error->kind, LlmErrorKind::MalformedReply);
}

TEST(LlmPlanner, NoRetriesWhenMaxRetriesIsZero) {
  FakeLlmServer server(always("not json"));
  LlmConfig config = configFor(server);
  config.max_retries = 0;
  const LlmPlanResult result = LlmPlanner(config).plan("x");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(
      result.error->message,
      "no valid plan from the LLM in 1 attempt; last problem: no JSON object found in the reply");
  EXPECT_EQ(server.requests().size(), 1u);
}

TEST(LlmPlanner, TooDeepPlansAreRejected) {
  const std::string deep =
      R"({"target": "a", "relation": "on", "anchors": [{"target": "b", "relation": "on",
          "anchors": [{"target": "c", "relation": "on", "anchors": ["d"]}]}]})";
  FakeLlmServer server(inTurn({deep, kLampOnTable}));
  const LlmPlanResult result = LlmPlanner(configFor(server), {}, 2).plan("x");
  ASSERT_TRUE(result.ok());
  EXPECT_TRUE(contains(result.attempts[0].problem, "nests 3 relation levels, at most 2"))
      << result.attempts[0].problem;
}

TEST(LlmPlanner, DeclineEndsTheRun) {
  FakeLlmServer server(always(R"({"understood": false, "reason": "counting is not supported"})"));
  const LlmPlanResult result = LlmPlanner(configFor(server)).plan("how many chairs are there");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error->kind, LlmErrorKind::Declined);
  EXPECT_EQ(result.error->message, "the LLM did not understand: counting is not supported");
  EXPECT_EQ(server.requests().size(), 1u);
}

TEST(LlmPlanner, TransportFailuresEndTheRun) {
  FakeLlmServer server([](int, const json&) { return HttpReply{503, "busy"}; });
  const LlmPlanResult result = LlmPlanner(configFor(server)).plan("x");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error->kind, LlmErrorKind::HttpStatus);
  EXPECT_EQ(result.error->http_status, 503);
  EXPECT_EQ(result.error->message,
            "HTTP 503 from " + server.endpoint() + "/chat/completions: busy");
  ASSERT_EQ(result.attempts.size(), 1u);
  EXPECT_EQ(result.attempts[0].reply, "");
  EXPECT_EQ(server.requests().size(), 1u);

  RefusingPort port;
  LlmConfig config;
  config.endpoint = "http://127.0.0.1:" + std::to_string(port.port()) + "/v1";
  config.model = "m";
  const LlmPlanResult down = LlmPlanner(config).plan("x");
  ASSERT_FALSE(down.ok());
  EXPECT_EQ(down.error->kind, LlmErrorKind::Connection);
}

TEST(LlmPlanner, TimeoutIsReported) {
  FakeLlmServer server(always(kLampOnTable), /*hold=*/true);
  LlmConfig config = configFor(server);
  config.timeout_seconds = 0.2;
  const LlmPlanResult result = LlmPlanner(config).plan("x");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error->kind, LlmErrorKind::Timeout);
  EXPECT_EQ(server.requests().size(), 1u);
}

TEST(LlmPlanner, NounsFollowTheVocabulary) {
  FakeLlmServer good(always(
      R"({"target": "Office-Chairs", "attributes": ["Red"], "relation": "between",
          "anchors": [{"target": "kitchen cabinet", "unknown": true}, "spaceships"]})"));
  const std::vector<std::string> vocabulary{"chair", "office chair", "kitchen cabinets"};

  const LlmPlanResult result = LlmPlanner(configFor(good), vocabulary).plan("x");
  ASSERT_TRUE(result.ok()) << result.error->message;
  QueryPlan cabinets = targetPlan("kitchen cabinets");
  QueryPlan spaceship = targetPlan("spaceship");
  spaceship.unknown = true;
  QueryPlan expected = relationPlan("office chair", QueryRelation::Between, {cabinets, spaceship});
  expected.attributes = {"red"};
  EXPECT_EQ(*result.plan, expected) << toJson(*result.plan).dump();

  // Without a vocabulary nothing is unknown; nouns are still lower case and singular.
  const LlmPlanResult plain = LlmPlanner(configFor(good)).plan("x");
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(toJson(*plain.plan),
            json::parse(R"({"target": "office chair", "attributes": ["red"], "relation": "between",
                            "anchors": ["kitchen cabinet", "spaceship"]})"));
}

TEST(LlmPlanner, SizesOfTargetsAndAnchorsAreKept) {
  FakeLlmServer good(always(R"({"target": "Pillows", "size": "smallest", "relation": "on",
                                "anchors": [{"target": "bed", "size": "largest"}]})"));
  const LlmPlanResult result = LlmPlanner(configFor(good)).plan("x");
  ASSERT_TRUE(result.ok()) << result.error->message;
  EXPECT_EQ(toJson(*result.plan),
            json::parse(R"({"target": "pillow", "size": "smallest", "relation": "on",
                            "anchors": [{"target": "bed", "size": "largest"}]})"));
}

TEST(LlmPlanner, SystemPromptDescribesThePlanSchema) {
  const std::string prompt = llmSystemPrompt({"sofa", "coffee table"});
  for (QueryRelation r : allRelations())
    EXPECT_TRUE(contains(prompt, "- \"" + std::string(relationName(r)) + "\": "))
        << relationName(r);
  for (const char* key : {"\"target\"", "\"attributes\"", "\"relation\"", "\"size\"",
                          "\"anchors\"", "\"and\"", "\"frame\"", "{\"facing\": <anchor>}",
                          "\"understood\": false"})
    EXPECT_TRUE(contains(prompt, key)) << key;
  EXPECT_TRUE(contains(prompt, "at most 3 relation levels"));
  EXPECT_TRUE(contains(prompt, "other than \"corner\" and \"middle\", which take none"));
  EXPECT_TRUE(contains(prompt,
                       "Object classes known in this scene; use one of these names for a "
                       "target or anchor when it fits, otherwise the noun from the "
                       "request: sofa, coffee table."));
  EXPECT_FALSE(contains(llmSystemPrompt(), "Object classes known"));
  EXPECT_TRUE(contains(llmSystemPrompt({}, 2), "at most 2 relation levels"));

  // Every worked example's reply is a valid plan (or the decline form).
  int examples = 0;
  std::size_t at = prompt.find('\n', prompt.find("Examples ("));
  while ((at = prompt.find(" => ", at)) != std::string::npos) {
    const auto end = prompt.find('\n', at);
    const json reply = json::parse(prompt.substr(at + 4, end - at - 4));
    if (!reply.contains("understood")) {
      EXPECT_EQ(validatePlanJson(reply), std::nullopt) << reply.dump();
      ++examples;
    }
    at = end;
  }
  EXPECT_EQ(examples, 9);

  std::vector<std::string> many;
  for (std::size_t i = 0; i < kMaxPromptVocabulary + 7; ++i)
    many.push_back("c" + std::to_string(i));
  EXPECT_TRUE(contains(llmSystemPrompt(many), "(and 7 more)."));
}

TEST(LlmPlanner, UnconfiguredOrBlankAsksNobody) {
  const LlmPlanner planner{LlmConfig{}};
  EXPECT_FALSE(planner.configured());
  const LlmPlanResult result = planner.plan("the lamp");
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error->kind, LlmErrorKind::NotConfigured);
  EXPECT_TRUE(result.attempts.empty());

  FakeLlmServer server(always(kLampOnTable));
  const LlmPlanResult blank = LlmPlanner(configFor(server)).plan("  ");
  ASSERT_FALSE(blank.ok());
  EXPECT_EQ(blank.error->message, "empty utterance: nothing to ask the LLM");
  EXPECT_TRUE(server.requests().empty());
}

// ---------------------------------------------------------------------------------------------
// planQuery: parser first, then the LLM

const char* kOddUtterance = "the lamp with the shade";

TEST(LlmPlanQuery, ParserFirst) {
  FakeLlmServer server(always(kLampOnTable));
  const LlmPlanner planner(configFor(server));
  const QueryParser parser;
  const PlannedQuery planned = planQuery("the lamp on the table", parser, &planner);
  ASSERT_TRUE(planned.ok());
  EXPECT_EQ(planned.source, PlanSource::Parser);
  EXPECT_EQ(planSourceName(planned.source), "parser");
  EXPECT_EQ(*planned.plan, lampOnTable());
  EXPECT_FALSE(planned.llm);
  EXPECT_EQ(planned.reason(), "");
  EXPECT_TRUE(server.requests().empty());
}

TEST(LlmPlanQuery, LlmWhenTheParserDoesNotUnderstand) {
  const QueryParser parser;
  ASSERT_FALSE(parser.parse(kOddUtterance).ok());
  FakeLlmServer server(always(R"({"target": "lamp", "attributes": ["shaded"]})"));
  const LlmPlanner planner(configFor(server));
  const PlannedQuery planned = planQuery(kOddUtterance, parser, &planner);
  ASSERT_TRUE(planned.ok()) << planned.reason();
  EXPECT_EQ(planned.source, PlanSource::Llm);
  EXPECT_EQ(planSourceName(planned.source), "llm");
  EXPECT_EQ(planned.parser_reason, parser.parse(kOddUtterance).failure().reason);
  ASSERT_TRUE(planned.llm);
  EXPECT_EQ(planned.llm->attempts.size(), 1u);
  EXPECT_EQ(toJson(*planned.plan), (json{{"target", "lamp"}, {"attributes", {"shaded"}}}));
  const auto requests = server.requests();
  ASSERT_EQ(requests.size(), 1u);
  EXPECT_EQ(requests[0].body["messages"][1]["content"], kOddUtterance);
}

TEST(LlmPlanQuery, FailureReasons) {
  const QueryParser parser;
  const std::string parser_reason = parser.parse(kOddUtterance).failure().reason;
  const PlannedQuery alone = planQuery(kOddUtterance, parser);
  ASSERT_FALSE(alone.ok());
  EXPECT_FALSE(alone.llm_available);
  EXPECT_EQ(alone.reason(), "not understood: " + parser_reason + " (no LLM configured)");

  const LlmPlanner unconfigured{LlmConfig{}};
  EXPECT_EQ(planQuery(kOddUtterance, parser, &unconfigured).reason(), alone.reason());

  FakeLlmServer server([](int, const json&) { return HttpReply{500, "boom"}; });
  const LlmPlanner planner(configFor(server));
  const PlannedQuery failed = planQuery(kOddUtterance, parser, &planner);
  ASSERT_FALSE(failed.ok());
  EXPECT_TRUE(failed.llm_available);
  ASSERT_TRUE(failed.llm);
  EXPECT_EQ(failed.llm->error->kind, LlmErrorKind::HttpStatus);
  EXPECT_EQ(failed.reason(), "not understood: " + parser_reason + "; LLM planner: HTTP 500 from " +
                                 server.endpoint() + "/chat/completions: boom");
  // A blank utterance never reaches the LLM.
  EXPECT_FALSE(planQuery(" ", parser, &planner).llm);
  EXPECT_EQ(server.requests().size(), 1u);
}

}  // namespace
}  // namespace og
