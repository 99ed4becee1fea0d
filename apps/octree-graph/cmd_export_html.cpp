// octree-graph export-html SCENE.ogx OUT.html: the viewer as one self-contained page.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "command.hpp"
#include "og/core/error.hpp"
#include "og/server/export_html.hpp"
#include "og/server/viewer_assets.hpp"

namespace og::cli {
namespace {

struct ExportHtmlOptions {
  std::string file, out, cloud, static_dir;
  std::size_t max_points = kDefaultCloudPoints;
};

int runExportHtml(const ExportHtmlOptions& o, const GlobalOptions& global) {
  ViewerSource source = chooseViewer(o.static_dir);
  const ViewerFiles viewer = source.embedded ? std::move(*source.embedded) : readViewerFiles(source.folder);
  SceneOptions options;
  options.cloud = o.cloud;
  options.enable_query = false;
  options.enable_plan = false;
  const SceneService service = SceneService::load(o.file, options);
  writeHtmlExport(service, viewer, o.out, o.max_points);
  if (!global.quiet)
    std::cout << fmt::format("wrote {}: {} nodes, {} edges, {} cloud points ({} bytes; viewer from {})\n",
                             o.out, service.graph().nodes.size(), service.graph().edges.size(),
                             std::min(o.max_points, service.cloud().size()), std::filesystem::file_size(o.out),
                             viewer.origin);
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
                                "The built viewer (index.html, viewer.js); default " + viewerDefaultText());
                 app.footer(
                     "The page opens from disk with no server: the graph, leaf boxes and cloud are inlined\n"
                     "(docs/server.md); queries and paths need `octree-graph serve`. Exit codes: 0 written,\n"
                     "2 bad input (unreadable graph or cloud, viewer not built).");
                 return [o, &global] { return runExportHtml(*o, global); };
               }}};

}  // namespace
}  // namespace og::cli
