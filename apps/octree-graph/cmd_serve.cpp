// octree-graph serve SCENE.ogx: the browser viewer and its JSON API over HTTP (docs/server.md).
#include "command.hpp"
#include "og/query/llm_config.hpp"
#include "og/server/server.hpp"
#include "og/server/viewer_assets.hpp"

namespace og::cli {
namespace {

struct ServeOptions {
  std::string file, static_dir, llm_config;
  ServerConfig config;
  SceneOptions scene;
};

std::function<int()> setupServe(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<ServeOptions>();
  app.add_option("file", o->file, "The .ogx Octree-Graph")->required();
  app.add_option("--cloud", o->scene.cloud,
                 "Scene cloud coloured by instance (instances.ply of `octree-graph build`); "
                 "default: points sampled from the octree leaves");
  app.add_option("--host", o->config.host, "Address to listen on (loopback by default)");
  app.add_option("--port", o->config.port, "Port (0 = any free port)")->check(CLI::Range(0, 65535));
  app.add_option("--static", o->static_dir,
                 "The viewer folder (index.html, viewer.js); default " + viewerDefaultText());
  addTextEncoderOptions(app, o->scene.encoder, o->scene.data_dir, "Text encoder for queries: auto, clip, hash");
  addLlmOption(app, o->llm_config);
  app.add_option("--threads", o->config.threads, "Worker threads")->check(CLI::Range(1, 256));
  app.add_flag_callback("--no-plan", [&scene = o->scene] { scene.enable_plan = false; },
                        "Do not build the planner grid (POST /api/plan answers 503)");
  app.footer(
      "Prints one line `serving http://HOST:PORT/` on stdout once it accepts connections, and\nserves until SIGINT "
      "(Ctrl-C) or SIGTERM. API: GET /api/graph, /api/nodes/ID/leaves,\n/api/cloud?max_points=N; POST /api/query, "
      "/api/plan (docs/server.md). Listening on an\naddress other than loopback exposes the scene to the network. "
      "Exit codes: 0 stopped\nby a signal, 2 bad input (unreadable graph or cloud, port in use).");
  return [o, &global] {
    blockStopSignals();  // before any thread starts, so that every thread leaves them to the wait below
    ServerConfig config = o->config;
    ViewerSource viewer = chooseViewer(o->static_dir);
    config.viewer = std::move(viewer.embedded);
    config.static_dir = viewer.folder;
    checkOptions(config);
    SceneOptions options = o->scene;
    options.llm = resolveLlmConfig(o->llm_config);
    const SceneService service = SceneService::load(o->file, options);
    Server server(service, config);
    server.start();
    if (!global.quiet) std::cerr << describeServer(service, config);
    std::cout << "serving " << server.url() << std::endl;
    const std::string signal = waitForStopSignal();
    server.stop();
    if (!global.quiet) std::cerr << "stopped (" << signal << ")\n";
    return 0;
  };
}

Registrar serve_command{{"serve", "Serve the browser viewer and the JSON API of an .ogx graph", 80, setupServe}};

}  // namespace
}  // namespace og::cli
