// octree-graph query scene.ogx "<utterance>": the objects of a graph that a text describes.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/graph/ogx.hpp"
#include "og/query/graph_encoder.hpp"
#include "og/query/ask.hpp"
#include "og/query/llm_planner.hpp"
#include "og/query/retrieval.hpp"
#include "og/session/scene_session.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

struct QueryOptions {
  std::string file, utterance, plan_file, encoder = "auto", data = defaultDataDir(), config_file, llm_config;
  std::size_t top = 5;
  bool json = false, explain = false;
};

int notUnderstood(const QueryOptions& o, const std::string& reason) {
  if (o.json)
    std::cout << nlohmann::json{{"understood", false}, {"reason", reason}}.dump(2) << "\n";
  const std::string prefix = "not understood";
  std::cerr << (reason.rfind(prefix, 0) == 0 ? "" : prefix + ": ") << reason << "\n";
  return 1;
}

int runQuery(const QueryOptions& o) {
  if (o.utterance.empty() == o.plan_file.empty())
    throw InputError("give either an utterance or --plan FILE");
  const RetrievalConfig config = configFromFile<RetrievalConfig>(o.config_file);
  // The deterministic parser first; what it does not understand goes to the LLM planner when
  // one is configured (--llm-config or OG_LLM_* / OPENAI_* variables). A noun the text encoder
  // cannot encode is not understood either (exit 1, as the parser's).
  const SceneSession session(loadOgx(o.file), {.enable_plan = false,
                                               .encoder = parseTextEncoderKind(o.encoder),
                                               .data_dir = o.data,
                                               .retrieval = config,
                                               .llm = resolveLlmConfig(o.llm_config)});
  const Retriever& retriever = session.retriever();  // InputError when the encoder does not fit
  Answer answer;
  if (!o.plan_file.empty()) {
    QueryPlan plan;
    try {
      plan = planFromJson(loadJsonFile(o.plan_file));
    } catch (const InvalidPlan& e) {
      throw InputError(o.plan_file, e.what());
    }
    answer = retriever.execute(plan);
  } else {
    AskResult asked = session.ask(o.utterance);
    if (!asked.understood) return notUnderstood(o, asked.reason);
    answer = std::move(asked.answer);
  }
  const std::string encoder_name = session.encoderName(), &encoder_reason = session.encoderReason();

  if (o.json) {
    nlohmann::json j = toJson(answer, o.top);
    j["understood"] = true;
    j["encoder"] = {{"name", encoder_name}, {"reason", encoder_reason}};
    if (!o.explain) j.erase("steps");
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "plan: " << formatPlan(answer.plan) << "\n"
            << fmt::format("encoder: {} ({}); scores: {}\n", encoder_name, encoder_reason,
                           answer.features);
  std::cout << answerText(answer, o.top, o.explain);
  return 0;
}

Registrar query_command{{"query", "Find the objects of an .ogx graph that a text query describes", 62,
               [](CLI::App& app, const GlobalOptions&) {
                 auto o = std::make_shared<QueryOptions>();
                 app.add_option("file", o->file, "The .ogx Octree-Graph")->required();
                 app.add_option("utterance", o->utterance,
                                "The query, quoted: \"the lamp on the nightstand closest to the bed\"");
                 app.add_option("--plan", o->plan_file,
                                "Execute a JSON query plan (docs/query-language.md) instead of an "
                                "utterance");
                 app.add_flag("--json", o->json, "Print the plan and the answers as JSON");
                 app.add_flag("--explain", o->explain, "Show each step: candidates, fits, frames");
                 app.add_option("--top", o->top, "Answers to print (0 = all)")->capture_default_str();
                 app.add_option("--encoder", o->encoder,
                                "Text encoder: auto (the one the graph records, else the one its "
                                "features agree with), clip (the CLIP table), hash")
                     ->capture_default_str();
                 app.add_option("--data", o->data,
                                "Shared data folder with the CLIP table (default $OG_DATA_DIR or "
                                "../shared/data)");
                 app.add_option("--config", o->config_file, "JSON file with retrieval settings");
                 app.add_option("--llm-config", o->llm_config,
                                "JSON file with the LLM planner's endpoint, model and key, used for "
                                "what the parser does not understand (docs/llm-planner.md; also "
                                "OG_LLM_ENDPOINT / OG_LLM_MODEL / OG_LLM_API_KEY)");
                 app.footer(
                     "Parses the utterance (as `octree-graph parse` does, with the graph's labels "
                     "as vocabulary), scores\nevery node against the text (0.7 visual + 0.3 "
                     "caption cosine) and resolves relations on the\ngraph's edges and octrees. "
                     "Exit codes: 0 answered, 1 not understood (reason on stderr),\n2 bad input "
                     "(unreadable graph, encoder of another dimension). See docs/retrieval.md.");
                 return [o] { return runQuery(*o); };
               }}};

}  // namespace
}  // namespace og::cli
