// octree-graph parse "<utterance>": the structured query plan of an utterance, no scene needed.
// octree-graph query scene.ogx "<utterance>": the objects of a graph that a text describes.
#include "command.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/class_names.hpp"
#include "og/query/parser.hpp"
#include "og/query/retrieval.hpp"
#include "og/session/scene_session.hpp"

namespace og::cli {
namespace {

struct ParseOptions {
  std::string utterance, vocabulary_file;
  bool json = false;
};

std::function<int()> setupParse(CLI::App& app, GlobalOptions&) {
  auto o = std::make_shared<ParseOptions>();
  app.footer(
      "Parses a referring utterance (Sr3D / Sr3D+ style, e.g. \"the lamp closest to the bed\")\ninto the structured "
      "query plan the retrieval engine executes; no scene is needed.\nExit codes: 0 understood (the plan is "
      "printed), 1 not understood (the reason is\nprinted on stderr), 2 bad input (unreadable vocabulary file, bad "
      "options).\nLanguage and plan schema: docs/query-language.md.");
  app.add_option("utterance", o->utterance, "The utterance, quoted")->required();
  app.add_flag("--json", o->json, "Print the plan as JSON (on failure: {\"understood\": false, \"reason\": ...})");
  app.add_option("--vocab", o->vocabulary_file,
                 "Known class names, one per line: the longest known name wins and other "
                 "nouns are reported as unknown");
  return [o] {
    std::vector<std::string> vocabulary;
    if (!o->vocabulary_file.empty()) vocabulary = readClassNames(o->vocabulary_file);
    const ParseResult result = QueryParser(vocabulary).parse(o->utterance);
    if (!result.ok()) return notUnderstood(result.failure().reason, o->json);
    std::cout << (o->json ? toJson(result.plan()).dump(2) + "\n" : parsedPlanText(result.plan()));
    return 0;
  };
}

const Registrar parse_command{{"parse", "Parse an utterance into a query plan (no scene needed)", 60, setupParse}};

struct QueryOptions {
  std::string file, utterance, plan_file, llm_config;
  TextEncoderKind encoder = TextEncoderKind::Auto;
  std::filesystem::path data_dir;
  RetrievalConfig config;
  std::size_t top = 5;
  bool json = false, explain = false;
};

int runQuery(const QueryOptions& o) {
  if (o.utterance.empty() == o.plan_file.empty()) throw InputError("give either an utterance or --plan FILE");
  checkOptions(o.config);
  // The deterministic parser first; what it does not understand goes to the LLM planner when
  // one is configured (--llm-config or OG_LLM_* / OPENAI_* variables). A noun the text encoder
  // cannot encode is not understood either (exit 1, as the parser's).
  const SceneSession session(loadOgx(o.file), {.enable_plan = false,
                                               .encoder = o.encoder,
                                               .data_dir = o.data_dir,
                                               .retrieval = o.config,
                                               .llm = resolveLlmConfig(o.llm_config)});
  const Retriever& retriever = session.retriever();  // InputError when the encoder does not fit
  const AskResult asked = o.plan_file.empty()
                              ? session.ask(o.utterance)
                              : AskResult{true, {}, PlanSource::Parser, retriever.execute(loadQueryPlan(o.plan_file))};
  if (!asked.understood) return notUnderstood(asked.reason, o.json);
  const Answer& answer = asked.answer;
  if (o.json) {
    const std::string_view source = o.plan_file.empty() ? planSourceName(asked.source) : "plan file";
    nlohmann::json j = session.answerJson(o.utterance, answer, source, o.top);
    if (!o.explain) j.erase("steps");
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "plan: " << formatPlan(answer.plan) << "\n"
            << fmt::format("encoder: {} ({}); scores: {}\n", session.encoderName(), session.encoderReason(),
                           answer.features)
            << answerText(answer, o.top, o.explain);
  return 0;
}

std::function<int()> setupQuery(CLI::App& app, GlobalOptions&) {
  auto o = std::make_shared<QueryOptions>();
  app.add_option("file", o->file, "The .ogx Octree-Graph")->required();
  app.add_option("utterance", o->utterance, "The query, quoted: \"the lamp on the nightstand closest to the bed\"");
  app.add_option("--plan", o->plan_file,
                 "Execute a JSON query plan (docs/query-language.md) instead of an utterance");
  app.add_flag("--json", o->json, "Print the plan and the answers as JSON");
  app.add_flag("--explain", o->explain, "Show each step: candidates, fits, frames");
  app.add_option("--top", o->top, "Answers to print (0 = all)");
  addTextEncoderOptions(app, o->encoder, o->data_dir,
                        "Text encoder: auto (the one the graph records, else the one its "
                        "features agree with), clip (the CLIP table), hash");
  addConfigOption(app, o->config, "JSON file with retrieval settings");
  addLlmOption(app, o->llm_config);
  app.footer(
      "Parses the utterance (as `octree-graph parse` does, with the graph's labels as vocabulary), "
      "scores\nevery node against the text (0.7 visual + 0.3 caption cosine) and resolves relations "
      "on the\ngraph's edges and octrees. Exit codes: 0 answered, 1 not understood (reason on "
      "stderr),\n2 bad input (unreadable graph, encoder of another dimension). See docs/retrieval.md.");
  return [o] { return runQuery(*o); };
}

Registrar query_command{{"query", "Find the objects of an .ogx graph that a text query describes", 62, setupQuery}};

}  // namespace
}  // namespace og::cli
