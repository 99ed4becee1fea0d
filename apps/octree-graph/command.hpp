#pragma once
// Subcommands register themselves here; main.cpp builds the CLI from the registry.
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/perception/default_text_encoder.hpp"  // defaultDataDir: --data when not given
#include "og/pipeline/evaluate_outputs.hpp"

namespace og::cli {

/// Options every command shares.
struct GlobalOptions {
  bool quiet = false;
};

/// A subcommand: `setup` adds its options to `app` and returns the action to run after parsing.
/// The action returns the exit code; it throws og::InputError for bad input (exit code 2).
struct Command {
  std::string name;
  std::string summary;
  int order = 100;  ///< position in --help
  std::function<std::function<int()>(CLI::App& app, const GlobalOptions& global)> setup;
};

std::vector<Command>& registry();

/// "X,Y,Z" in metres; InputError naming `option` for anything else (also non-finite values).
Eigen::Vector3d parsePoint(const std::string& text, const std::string& option);

/// One protocol of `octree-graph eval <kind>`, registered like a command:
/// `static EvalRegistrar reg{{"planning", "summary", order, setup}};`.
struct EvalKind {
  std::string name;
  std::string summary;
  int order = 100;  ///< position in `eval --help`
  std::function<std::function<int()>(CLI::App& app, const GlobalOptions& global)> setup;
};

std::vector<EvalKind>& evalRegistry();

/// A config struct from a JSON file, defaults when `file` is empty; InputError naming the file.
template <class Config>
Config configFromFile(const std::string& file) {
  return file.empty() ? Config{} : loadConfig<Config>(loadJsonFile(file), file);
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

/// Prints an evaluation's table and writes its --json and --csv (the CSV only for a folder of
/// build outputs); returns 0.
int reportOutcome(const EvalOutcome& outcome, const std::string& json, const std::string& csv);

/// The help of `eval`'s --protocol option.
inline constexpr const char* kEvalProtocolHelp =
    "Evaluation protocol: paper (the authors' evaluation scripts, default) or benchmark "
    "(ScanNet-benchmark conventions); see docs/evaluation.md#protocols";

struct EvalRegistrar {
  explicit EvalRegistrar(EvalKind kind) { evalRegistry().push_back(std::move(kind)); }
};

/// Registers a command at static-initialisation time: `static Registrar reg{{...}};`.
struct Registrar {
  explicit Registrar(Command command) { registry().push_back(std::move(command)); }
};

}  // namespace og::cli
