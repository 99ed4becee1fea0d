// octree-graph: posed RGB-D scans → open-vocabulary Octree-Graphs, queries and paths. main(), and
// what the commands share (command.hpp).
#include <algorithm>
#include <csignal>
#include <cstdio>

#include "command.hpp"
#include "og/core/resources.hpp"
#include "og/io/atomic_output.hpp"
#include "og/query/ask.hpp"

namespace og::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

std::vector<Command>& evalRegistry() {
  static std::vector<Command> kinds;
  return kinds;
}

std::shared_ptr<std::function<int()>> addCommands(CLI::App& app, std::vector<Command> commands,
                                                  GlobalOptions& global) {
  auto chosen = std::make_shared<std::function<int()>>();
  std::ranges::stable_sort(commands, {}, &Command::order);
  for (const Command& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.summary);
    sub->add_flag("-q,--quiet", global.quiet, "No progress output");
    std::function<int()> run = command.setup(*sub, global);
    sub->callback([chosen, run] { *chosen = run; });
  }
  return chosen;
}

Eigen::Vector3d parsePoint(const std::string& text, const std::string& option) {
  Eigen::Vector3d p;
  char more = 0;  // anything after the third number but spaces
  if (std::sscanf(text.c_str(), "%lf ,%lf ,%lf %c", &p[0], &p[1], &p[2], &more) != 3 || !p.allFinite())
    throw InputError(fmt::format("{} must be X,Y,Z in metres (got '{}')", option, text));
  return p;
}

int notUnderstood(const std::string& reason, bool json) {
  if (json) std::cout << nlohmann::json{{"understood", false}, {"reason", reason}}.dump(2) << "\n";
  std::cerr << og::notUnderstoodText(reason) << "\n";
  return 1;
}

void addTextEncoderOptions(CLI::App& app, TextEncoderKind& encoder, std::filesystem::path& data_dir,
                           const std::string& help) {
  auto choose = [&encoder](const std::string& name) { encoder = parseTextEncoderKind(name); };
  app.add_option_function<std::string>("--encoder", choose, help)->default_str("auto");
  data_dir = defaultDataDir();
  app.add_option("--data", data_dir, "Shared data folder: clip/ (the CLIP text table), scannet-meta/ ($OG_DATA_DIR)");
}

int printUnlessQuiet(const GlobalOptions& global, const std::string& text) {
  if (!global.quiet) std::cout << text;
  return 0;
}

void addLlmOption(CLI::App& app, std::string& file) {
  app.add_option("--llm-config", file,
                 "JSON file with the LLM planner (endpoint, model, key) for utterances the parser does not "
                 "understand (docs/llm-planner.md; also OG_LLM_ENDPOINT / OG_LLM_MODEL / OG_LLM_API_KEY)");
}

void addReportOptions(CLI::App& app, ReportFiles& files) {
  app.add_option("--json", files.json, "Write the results as JSON to this file");
  app.add_option("--csv", files.csv, "With a folder of build outputs: the per-scene rows and the dataset row as CSV");
}

int reportOutcome(const EvalOutcome& outcome, const ReportFiles& files) {
  std::cout << outcome.text;
  if (!files.json.empty()) writeFileAtomic(files.json, [&](std::ostream& out) { out << outcome.json.dump(2) << "\n"; });
  if (!files.csv.empty() && !outcome.csv.empty())
    writeFileAtomic(files.csv, [&](std::ostream& out) { out << outcome.csv; });
  return 0;
}

}  // namespace og::cli

int main(int argc, char** argv) {
  using namespace og::cli;
  og::reuseLargeAllocations();  // frame buffers reused, not page-faulted anew per frame
  // Past a file-size limit a write fails (EFBIG, reported like a full disk) instead of the signal
  // killing the program with a partial temporary left behind.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"octree-graph: turn a posed RGB-D scan into an open-vocabulary Octree-Graph of 3D objects,\n"
               "query it with text and plan paths on it.", "octree-graph"};
  app.set_version_flag("--version", "octree-graph " OG_VERSION);
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // --help shows each option's default
  GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "No progress output");
  const auto action = addCommands(app, registry(), global);
  try {
    app.parse(argc, argv);  // a --config file is read while parsing: its errors are bad input too
    return *action ? (*action)() : 0;
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help and --version exit 0
  } catch (const og::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 1;
  }
}
