// octree-graph inspect: what an .ogx file holds — nodes, edges, storage per part.
#include <iostream>

#include "command.hpp"
#include "og/core/error.hpp"
#include "og/graph/export.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/image_io.hpp"

namespace og::cli {
namespace {

struct InspectOptions {
  std::string file, floor_png;
  bool json = false, edges = false, leaves = false;
};

int runInspect(const InspectOptions& o) {
  const OctreeGraph graph = loadOgx(o.file);
  if (!o.floor_png.empty()) {
    if (!graph.floor_layer)
      throw InputError(o.file, "the graph has no floor layer (built before .ogx version 2, or "
                               "with floor_layer.enabled false)");
    writePng(o.floor_png, floorLayerImage(*graph.floor_layer));
  }
  if (o.json) {
    nlohmann::json j = graphToJson(graph, {.leaves = o.leaves, .features = false});
    j["storage"] = ogxStorage(graph).toJson();
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << graphSummaryText(graph, o.file, o.edges);
  return 0;
}

Registrar inspect_command{{"inspect", "Show the nodes, edges and storage of an .ogx Octree-Graph", 60,
               [](CLI::App& app, const GlobalOptions&) {
                 auto o = std::make_shared<InspectOptions>();
                 app.add_option("file", o->file, "The .ogx file")->required();
                 app.add_flag("--json", o->json, "Print the graph as JSON (with storage)");
                 app.add_flag("--edges", o->edges, "List every edge with its relation words");
                 app.add_flag("--leaves", o->leaves, "With --json: include occupied leaf boxes");
                 app.add_option("--floor-png", o->floor_png,
                                "Write the floor layer as a picture (unknown black, floor green, "
                                "traversed blue, occupied red; 4 px per cell)");
                 return [o] { return runInspect(*o); };
               }}};

}  // namespace
}  // namespace og::cli
