// What an .ogx file holds and the files made from it: octree-graph inspect (nodes, edges, storage
// per part), export (GLB, PLY, JSON) and export-html (the viewer as one self-contained page).
#include "command.hpp"
#include "og/graph/export.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/image_io.hpp"
#include "og/server/export_html.hpp"
#include "og/server/viewer_assets.hpp"

namespace og::cli {
namespace {

struct InspectOptions {
  std::string file, floor_png;
  bool json = false, edges = false, leaves = false;
};

std::function<int()> setupInspect(CLI::App& app, GlobalOptions&) {
  auto o = std::make_shared<InspectOptions>();
  app.add_option("file", o->file, "The .ogx file")->required();
  app.add_flag("--json", o->json, "Print the graph as JSON (with storage)");
  app.add_flag("--edges", o->edges, "List every edge with its relation words");
  app.add_flag("--leaves", o->leaves, "With --json: include occupied leaf boxes");
  app.add_option("--floor-png", o->floor_png,
                 "Write the floor layer as a picture (unknown black, floor green, "
                 "traversed blue, occupied red; 4 px per cell)");
  return [o] {
    const OctreeGraph graph = loadOgx(o->file);
    if (!o->floor_png.empty()) {
      if (!graph.floor_layer)
        throw InputError(o->file, "the graph has no floor layer (built before .ogx version 2, or with "
                                 "floor_layer.enabled false)");
      writePng(o->floor_png, floorLayerImage(*graph.floor_layer));
    }
    if (o->json) {
      nlohmann::json j = graphToJson(graph, {.leaves = o->leaves, .features = false});
      j["storage"] = ogxStorage(graph).toJson();
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    std::cout << graphSummaryText(graph, o->file, o->edges);
    return 0;
  };
}

Registrar inspect_command{{"inspect", "Show the nodes, edges and storage of an .ogx Octree-Graph", 60, setupInspect}};

std::function<int()> setupExport(CLI::App& app, GlobalOptions& global) {
  auto file = std::make_shared<std::string>();
  auto r = std::make_shared<GraphExport>();
  app.footer(
      "--glb and --ply draw every occupied octree leaf as a box coloured by object (glTF 2.0 binary, z up "
      "turned y up by the node rotation / binary PLY with an 'instance' vertex property); --json writes the "
      "nodes, edges and relation words. Any combination may be given; each file is written whole or not at "
      "all.\nExample: octree-graph export out/scene.ogx --glb scene.glb --json scene.json");
  app.add_option("file", *file, "The .ogx file")->required();
  app.add_option("--glb", r->glb, "Write the leaf boxes as binary glTF 2.0 (.glb)");
  app.add_option("--ply", r->ply, "Write the leaf boxes as a binary PLY mesh");
  app.add_option("--json", r->json, "Write the graph as JSON");
  app.add_flag("--leaves", r->json_options.leaves, "With --json: include every occupied leaf box");
  app.add_flag("--features", r->json_options.features, "With --json: include the visual and caption features");
  return [file, r, &global] { return printUnlessQuiet(global, exportGraph(*file, *r)); };
}

Registrar export_command{{"export", "Write an .ogx Octree-Graph as GLB / PLY leaf boxes or JSON", 61, setupExport}};

std::function<int()> setupExportHtml(CLI::App& app, GlobalOptions& global) {
  auto r = std::make_shared<HtmlExportRequest>();
  app.add_option("file", r->file, "The .ogx Octree-Graph")->required();
  app.add_option("out", r->out, "The HTML file to write")->required();
  app.add_option("--cloud", r->cloud,
                 "Scene cloud coloured by instance (instances.ply); default: points sampled from the octree leaves");
  app.add_option("--max-points", r->max_points, "Most cloud points to embed")
      ->check(CLI::Range(std::size_t{1}, kMaxCloudPoints));
  app.add_option("--static", r->static_dir, "The built viewer (index.html, viewer.js); default " + viewerDefaultText());
  app.footer(
      "The page opens from disk with no server: the graph, leaf boxes and cloud are inlined\n"
      "(docs/server.md); queries and paths need `octree-graph serve`. Exit codes: 0 written,\n"
      "2 bad input (unreadable graph or cloud, viewer not built).");
  return [r, &global] { return printUnlessQuiet(global, writeHtmlExport(*r)); };
}

Registrar export_html_command{{"export-html", "Write the viewer and a graph as one self-contained HTML file",
                               81, setupExportHtml}};

}  // namespace
}  // namespace og::cli
