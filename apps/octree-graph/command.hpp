#pragma once
// Subcommands register themselves here; main.cpp builds the CLI from the registry.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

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

/// The shared data folder (CLIP table, ScanNet samples) when --data is not given: $OG_DATA_DIR,
/// else <prefix>/share/octree-graph/data of an installed program when it exists, else the one
/// the program was built with (the source tree's ../shared/data).
std::string defaultDataDir();

/// One protocol of `octree-graph eval <kind>`, registered like a command:
/// `static EvalRegistrar reg{{"planning", "summary", order, setup}};`.
struct EvalKind {
  std::string name;
  std::string summary;
  int order = 100;  ///< position in `eval --help`
  std::function<std::function<int()>(CLI::App& app, const GlobalOptions& global)> setup;
};

std::vector<EvalKind>& evalRegistry();

struct EvalRegistrar {
  explicit EvalRegistrar(EvalKind kind) { evalRegistry().push_back(std::move(kind)); }
};

/// Registers a command at static-initialisation time: `static Registrar reg{{...}};`.
struct Registrar {
  explicit Registrar(Command command) { registry().push_back(std::move(command)); }
};

}  // namespace og::cli
