// octree-graph: posed RGB-D scans → open-vocabulary Octree-Graphs, queries and paths.
#include <fmt/format.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "og/core/resources.hpp"
#include "og/core/error.hpp"

namespace og::cli {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
Eigen::Vector3d parsePoint(const std::string& text, const std::string& option) {
  Eigen::Vector3d p;
  std::stringstream in(text);
  std::string part;
  int n = 0;
  while (std::getline(in, part, ',')) {
    if (n == 3) break;
    try {
      std::size_t used = 0;
      p[n] = std::stod(part, &used);
      while (used < part.size() && part[used] == ' ') ++used;
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw InputError(fmt::format("{} must be X,Y,Z in metres (got '{}')", option, text));
    }
    ++n;
  }
  if (n != 3 || std::count(text.begin(), text.end(), ',') != 2 || !p.allFinite())
    throw InputError(fmt::format("{} must be X,Y,Z in metres (got '{}')", option, text));
  return p;
}
std::vector<EvalKind>& evalRegistry() {
  static std::vector<EvalKind> kinds;
  return kinds;
}
}  // namespace og::cli

int main(int argc, char** argv) {
  using namespace og::cli;
  og::reuseLargeAllocations();  // frame buffers reused, not page-faulted anew per frame
  // Past a file-size limit a write fails (EFBIG) and is reported like a full disk, instead of
  // the signal killing the program with a partial temporary left behind.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{
      "octree-graph: turn a posed RGB-D scan into an open-vocabulary Octree-Graph of 3D objects,\n"
      "query it with text and plan paths on it.",
      "octree-graph"};
  app.set_version_flag("--version", "octree-graph " OG_VERSION);
  app.require_subcommand(1);
  GlobalOptions global;
  app.add_flag("-q,--quiet", global.quiet, "No progress output");

  auto& commands = registry();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const Command& a, const Command& b) { return a.order < b.order; });
  std::function<int()> action;
  for (const auto& command : commands) {
    CLI::App* sub = app.add_subcommand(command.name, command.summary);
    sub->add_flag("-q,--quiet", global.quiet, "No progress output");
    auto run = command.setup(*sub, global);
    sub->callback([&action, run] { action = run; });
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    return action ? action() : 0;
  } catch (const og::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 1;
  }
}
