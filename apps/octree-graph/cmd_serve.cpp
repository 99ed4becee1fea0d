// octree-graph serve SCENE.ogx: the browser viewer and its JSON API over HTTP (docs/server.md).
#include <pthread.h>
#include <signal.h>

#include <cstdlib>
#include <iostream>
#include <memory>

#include "command.hpp"
#include "og/core/error.hpp"
#include "og/query/llm_config.hpp"
#include "og/server/server.hpp"
#include "og/server/viewer_assets.hpp"

namespace og::cli {
namespace {

struct ServeOptions {
  std::string file, cloud, host = "127.0.0.1", static_dir, encoder = "auto", data = defaultDataDir(), llm_config;
  int port = 8080;
  int threads = ServerConfig{}.threads;  // 128: a slow client holds one until it is cut off
  bool no_plan = false;
};

int runServe(const ServeOptions& o, const GlobalOptions& global) {
  // SIGINT/SIGTERM are taken by sigwait below; every thread started from here on blocks them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  ServerConfig config;
  config.host = o.host;
  config.port = o.port;
  config.threads = o.threads;
  ViewerSource viewer = chooseViewer(o.static_dir);
  config.viewer = std::move(viewer.embedded);
  config.static_dir = viewer.folder;
  checkOptions(config);
  SceneOptions options;
  options.cloud = o.cloud;
  options.encoder = parseTextEncoderKind(o.encoder);
  options.data_dir = o.data;
  options.enable_plan = !o.no_plan;
  options.llm = resolveLlmConfig(o.llm_config);
  const SceneService service = SceneService::load(o.file, options);

  Server server(service, config);
  server.start();
  if (!global.quiet) std::cerr << describeServer(service, config);
  std::cout << "serving " << server.url() << std::endl;
  int signal = 0;
  sigwait(&stop_signals, &signal);
  server.stop();
  if (!global.quiet) std::cerr << "stopped (" << (signal == SIGINT ? "SIGINT" : "SIGTERM") << ")\n";
  return 0;
}

Registrar serve_command{{"serve", "Serve the browser viewer and the JSON API of an .ogx graph", 80,
               [](CLI::App& app, const GlobalOptions& global) {
                 auto o = std::make_shared<ServeOptions>();
                 app.add_option("file", o->file, "The .ogx Octree-Graph")->required();
                 app.add_option("--cloud", o->cloud,
                                "Scene cloud coloured by instance (instances.ply of `octree-graph build`); "
                                "default: points sampled from the octree leaves");
                 app.add_option("--host", o->host, "Address to listen on (loopback by default)")->capture_default_str();
                 app.add_option("--port", o->port, "Port (0 = any free port)")
                     ->check(CLI::Range(0, 65535))
                     ->capture_default_str();
                 app.add_option("--static", o->static_dir,
                                "The viewer folder (index.html, viewer.js); default " + viewerDefaultText());
                 app.add_option("--encoder", o->encoder, "Text encoder for queries: auto, clip, hash")
                     ->capture_default_str();
                 app.add_option("--data", o->data, "Shared data folder with the CLIP table");
                 app.add_option("--llm-config", o->llm_config,
                                "LLM planner settings for queries the parser does not understand "
                                "(docs/llm-planner.md; also OG_LLM_* variables)");
                 app.add_option("--threads", o->threads, "Worker threads")->check(CLI::Range(1, 256))->capture_default_str();
                 app.add_flag("--no-plan", o->no_plan, "Do not build the planner grid (POST /api/plan answers 503)");
                 app.footer(
                     "Prints one line `serving http://HOST:PORT/` on stdout once it accepts connections, and\n"
                     "serves until SIGINT (Ctrl-C) or SIGTERM. API: GET /api/graph, /api/nodes/ID/leaves,\n"
                     "/api/cloud?max_points=N; POST /api/query, /api/plan (docs/server.md). Listening on an\n"
                     "address other than loopback exposes the scene to the network. Exit codes: 0 stopped\n"
                     "by a signal, 2 bad input (unreadable graph or cloud, port in use).");
                 return [o, &global] { return runServe(*o, global); };
               }}};

}  // namespace
}  // namespace og::cli
