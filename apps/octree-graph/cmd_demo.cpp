// octree-graph demo: the whole pipeline on a synthetic scan it generates (og::runDemo).
#include <iostream>

#include "command.hpp"
#include "og/pipeline/demo.hpp"

namespace og::cli {
namespace {

Registrar demo_command{{"demo", "Run the whole pipeline on a synthetic scan it generates and print the results", 1,
                        [](CLI::App& app, const GlobalOptions&) {
                          auto o = std::make_shared<DemoOptions>();
                          o->data_dir = defaultDataDir();
                          app.description(
                              "Generates a synthetic labelled scan, builds its Octree-Graph, evaluates the "
                              "instances against the ground truth, answers text queries and plans a path to a "
                              "queried object. Needs no input.");
                          app.add_option("--data", o->data_dir, "Shared data folder (CLIP text table)")
                              ->capture_default_str();
                          app.add_option("--out", o->out, "Where to write outputs")->capture_default_str();
                          app.add_option("--preset", o->preset, "Synthetic scene size: small, medium, large")
                              ->check(CLI::IsMember({"small", "medium", "large"}))
                              ->capture_default_str();
                          app.add_option("--seed", o->seed, "Scene seed")->capture_default_str();
                          app.add_option("--frames", o->frames, "Frames of the scan (0 = the whole path)")
                              ->check(CLI::NonNegativeNumber);
                          return [o] {
                            runDemo(*o, std::cout);
                            return 0;
                          };
                        }}};

}  // namespace
}  // namespace og::cli
