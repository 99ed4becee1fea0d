#pragma once
// Subcommands register themselves here; main.cpp builds the CLI from the registry. The headers
// below are what every command uses (options, errors, configs, progress, printing).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/pipeline/evaluate_outputs.hpp"

namespace og::cli {

/// Options every command shares: -q/--quiet, no progress output.
struct GlobalOptions {
  bool quiet = false;
};

/// A subcommand, or a protocol of `eval`: `setup` adds its options to `app` and returns the
/// action to run after parsing. The action returns the exit code; it throws og::InputError for
/// bad input (exit code 2).
struct Command {
  std::string name;
  std::string summary;
  int order = 100;  ///< position in --help
  std::function<std::function<int()>(CLI::App& app, GlobalOptions& global)> setup;
};

std::vector<Command>& registry();      ///< the program's commands
std::vector<Command>& evalRegistry();  ///< the protocols of `octree-graph eval`

/// Registers a command at static-initialisation time: `Registrar reg{{...}};`, or an eval
/// protocol: `Registrar reg{{...}, evalRegistry()};`.
struct Registrar {
  explicit Registrar(Command command, std::vector<Command>& to = registry()) { to.push_back(std::move(command)); }
};

/// Adds the commands, in their order and each with -q/--quiet, as subcommands of `app`. The
/// result holds the action of the one the command line names once it is parsed (empty before).
std::shared_ptr<std::function<int()>> addCommands(CLI::App& app, std::vector<Command> commands,
                                                  GlobalOptions& global);

/// "X,Y,Z" in metres; InputError naming `option` for anything else (also non-finite values).
Eigen::Vector3d parsePoint(const std::string& text, const std::string& option);

/// An utterance that was not understood: {"understood": false, "reason"} on stdout with `json`,
/// "not understood: REASON" on stderr. Returns the exit code, 1.
int notUnderstood(const std::string& reason, bool json);

/// An option that reads `config` from a JSON file (`--config` unless named otherwise) the moment
/// it is parsed, so the options bound to the config's fields, which are assigned after parsing,
/// override the file wherever they stand on the command line. Validate with checkOptions.
template <class Config>
CLI::Option* addConfigOption(CLI::App& app, Config& config, const std::string& help,
                             const std::string& name = "--config") {
  auto load = [&config](const std::string& file) { config = loadConfig<Config>(loadJsonFile(file), file); };
  return app.add_option_function<std::string>(name, load, help)->trigger_on_parse();
}

/// validateConfig(config) with a ConfigError as bad input (exit code 2), naming `where` (the
/// config file, else what the options are) when it is not empty.
template <class Config>
void checkOptions(const Config& config, const std::string& where = {}) {
  try {
    validateConfig(config);
  } catch (const ConfigError& e) {
    if (where.empty()) throw InputError(e.what());
    throw InputError(where, e.what());
  }
}

/// --encoder NAME (auto, table/clip, hash: parseTextEncoderKind; see `help`) and --data DIR,
/// which starts as defaultDataDir(): the options of every command that encodes text.
void addTextEncoderOptions(CLI::App& app, TextEncoderKind& encoder, std::filesystem::path& data_dir,
                           const std::string& help);

/// Prints `text` unless --quiet; returns 0 (the exit code of a command that wrote its outputs).
int printUnlessQuiet(const GlobalOptions& global, const std::string& text);

/// --llm-config FILE: the LLM planner for utterances the parser does not understand.
void addLlmOption(CLI::App& app, std::string& file);

/// Where an evaluation writes its results besides the printed table.
struct ReportFiles {
  std::string json, csv;
};
/// --json FILE and --csv FILE of the eval protocols.
void addReportOptions(CLI::App& app, ReportFiles& files);
/// Prints an evaluation's table and writes its --json and --csv (the CSV only for a folder of
/// build outputs); returns 0.
int reportOutcome(const EvalOutcome& outcome, const ReportFiles& files);

/// The help of `eval`'s --protocol option.
inline constexpr const char* kEvalProtocolHelp =
    "Evaluation protocol: paper (the authors' evaluation scripts, default) or benchmark "
    "(ScanNet-benchmark conventions); see docs/evaluation.md#protocols";

}  // namespace og::cli
