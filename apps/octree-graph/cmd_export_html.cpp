// octree-graph export-html SCENE.ogx OUT.html: the viewer as one self-contained page.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "command.hpp"
#include "og/core/error.hpp"
#include "og/server/export_html.hpp"
#include "web_dir.hpp"

namespace og::cli {
namespace {

struct ExportHtmlOptions {
  std::string file, out, cloud, static_dir;
  std::size_t max_points = kDefaultCloudPoints;
};

int runExportHtml(const ExportHtmlOptions& o, const GlobalOptions& global) {
  const fs::path static_dir = o.static_dir.empty() ? defaultWebDir() : fs::path(o.static_dir);
  if (!fs::exists(static_dir / "viewer.js") || !fs::exists(static_dir / "index.html"))
    throw InputError(static_dir, "viewer not built: run scripts/build-web (no index.html / viewer.js here)");
  SceneOptions options;
  options.cloud = o.cloud;
  options.enable_query = false;
  options.enable_plan = false;
  const SceneService service = SceneService::load(o.file, options);
  writeHtmlExport(service, static_dir, o.out, o.max_points);
  if (!global.quiet)
    std::cout << fmt::format("wrote {}: {} nodes, {} edges, {} cloud points ({} bytes)\n", o.out,
                             service.graph().nodes.size(), service.graph().edges.size(),
                             std::min(o.max_points, service.cloud().size()), fs::file_size(o.out));
  return 0;
}

Registrar export_html_command{{"export-html", "Write the viewer and a graph as one self-contained HTML file", 81,
               [](CLI::App& app, const GlobalOptions& global) {
                 auto o = std::make_shared<ExportHtmlOptions>();
                 app.add_option("file", o->file, "The .ogx Octree-Graph")->required();
                 app.add_option("out", o->out, "The HTML file to write")->required();
                 app.add_option("--cloud", o->cloud,
                                "Scene cloud coloured by instance (instances.ply); default: points sampled "
                                "from the octree leaves");
                 app.add_option("--max-points", o->max_points, "Most cloud points to embed")
                     ->check(CLI::Range(std::size_t{1}, kMaxCloudPoints))
                     ->capture_default_str();
                 app.add_option("--static", o->static_dir,
                                "The built viewer (index.html, viewer.js); default $OG_WEB_DIR, else " +
                                    defaultWebDir().string());
                 app.footer(
                     "The page opens from disk with no server: the graph, leaf boxes and cloud are inlined\n"
                     "(docs/server.md); queries and paths need `octree-graph serve`. Exit codes: 0 written,\n"
                     "2 bad input (unreadable graph or cloud, viewer not built).");
                 return [o, &global] { return runExportHtml(*o, global); };
               }}};

}  // namespace
}  // namespace og::cli
