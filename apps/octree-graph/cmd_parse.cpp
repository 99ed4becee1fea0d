// octree-graph parse "<utterance>": the structured query plan of an utterance, no scene needed.
#include <iostream>

#include "command.hpp"
#include "og/core/error.hpp"
#include "og/io/class_names.hpp"
#include "og/query/parser.hpp"

namespace {

struct ParseOptions {
  std::string utterance;
  std::string vocabulary_file;
  bool json = false;
};

int runParse(const ParseOptions& options) {
  std::vector<std::string> vocabulary;
  if (!options.vocabulary_file.empty()) vocabulary = og::readClassNames(options.vocabulary_file);
  const og::QueryParser parser(vocabulary);
  const og::ParseResult result = parser.parse(options.utterance);
  if (!result.ok()) {
    if (options.json) {
      std::cout << nlohmann::json{{"understood", false}, {"reason", result.failure().reason}}.dump(2)
                << "\n";
    }
    std::cerr << "not understood: " << result.failure().reason << "\n";
    return 1;
  }
  const og::QueryPlan& plan = result.plan();
  if (options.json) {
    std::cout << og::toJson(plan).dump(2) << "\n";
    return 0;
  }
  std::cout << og::formatPlan(plan) << "\n" << og::describePlan(plan);
  const auto unknown = og::unknownNouns(plan);
  if (!unknown.empty()) {
    std::cout << "not in the vocabulary:";
    for (const auto& noun : unknown) std::cout << " '" << noun << "'";
    std::cout << "\n";
  }
  return 0;
}

std::function<int()> setupParse(CLI::App& app, const og::cli::GlobalOptions&) {
  auto options = std::make_shared<ParseOptions>();
  app.footer(
      "Parses a referring utterance (Sr3D / Sr3D+ style, e.g. \"the lamp closest to the bed\")\n"
      "into the structured query plan the retrieval engine executes; no scene is needed.\n"
      "Exit codes: 0 understood (the plan is printed), 1 not understood (the reason is\n"
      "printed on stderr), 2 bad input (unreadable vocabulary file, bad options).\n"
      "Language and plan schema: docs/query-language.md.");
  app.add_option("utterance", options->utterance, "The utterance, quoted")->required();
  app.add_flag("--json", options->json,
               "Print the plan as JSON (on failure: {\"understood\": false, \"reason\": ...})");
  app.add_option("--vocab", options->vocabulary_file,
                 "Known class names, one per line: the longest known name wins and other "
                 "nouns are reported as unknown");
  return [options] { return runParse(*options); };
}

const og::cli::Registrar parse_command{{"parse", "Parse an utterance into a query plan (no scene needed)",
                              60, setupParse}};

}  // namespace
