// octree-graph inspect: what an .ogx file holds — nodes, edges, storage per part.
#include <fmt/format.h>

#include <iostream>

#include "command.hpp"
#include "og/core/error.hpp"
#include "og/graph/export.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/image_io.hpp"

namespace og::cli {
namespace {

std::string joinWords(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : ",") + w;
  return s.empty() ? "-" : s;
}

struct InspectOptions {
  std::string file;
  bool json = false;
  bool edges = false;
  bool leaves = false;
  std::string floor_png;
};

int runInspect(const InspectOptions& o) {
  const OctreeGraph graph = loadOgx(o.file);
  const OgxStorage storage = ogxStorage(graph);
  if (!o.floor_png.empty()) {
    if (!graph.floor_layer)
      throw InputError(o.file, "the graph has no floor layer (built before .ogx version 2, or "
                               "with floor_layer.enabled false)");
    writePng(o.floor_png, floorLayerImage(*graph.floor_layer));
  }
  if (o.json) {
    nlohmann::json j = graphToJson(graph, {.leaves = o.leaves, .features = false});
    j["storage"] = storage.toJson();
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  const Box3f b = graph.bounds();
  std::cout << fmt::format("{}: {} nodes, {} edges, features {}-d visual / {}-d caption\n", o.file,
                           graph.nodes.size(), graph.edges.size(), graph.visualDim(),
                           graph.captionDim());
  if (!b.isEmpty())
    std::cout << fmt::format("bounds  [{:.2f}, {:.2f}, {:.2f}] – [{:.2f}, {:.2f}, {:.2f}] m\n",
                             b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(),
                             b.max().z());
  std::cout << "\n  id  label                 conf  points  leaves  octree B  centre\n";
  for (const GraphNode& n : graph.nodes)
    std::cout << fmt::format("{:4}  {:<20} {:5.2f} {:7} {:7} {:9}  ({:.2f}, {:.2f}, {:.2f})\n", n.id,
                             n.label.empty() ? "?" : n.label, n.confidence, n.vertex_count,
                             n.octree.leafCount(), n.octree.encodedSize(), n.centre.x(),
                             n.centre.y(), n.centre.z());
  if (o.edges) {
    std::cout << "\n   i    j  dist m  surface m  relation (i → j)\n";
    for (const GraphEdge& e : graph.edges)
      std::cout << fmt::format("{:4} {:4}  {:6.2f}  {:9.2f}  {}\n", graph.nodes[e.i].id,
                               graph.nodes[e.j].id, e.distance, e.surface_distance,
                               joinWords(e.relation.words()));
  }
  std::cout << fmt::format(
      "\nstorage  total {} B: header {}, metadata {}, nodes {}, text {}, octrees {}, visual "
      "features {}, caption features {}, edges {}, floor layer {}, volume layer {}\n",
      storage.total(), storage.header, storage.metadata, storage.node_records, storage.text,
      storage.octrees, storage.visual_features, storage.caption_features, storage.edges,
      storage.floor_layer, storage.volume_layer);
  if (const auto& f = graph.floor_layer)
    std::cout << fmt::format(
        "floor layer  {} x {} cells at {} m, floor at z = {:.3f} m: {} observed floor, {} "
        "traversed, {} occupied, {} unknown\n",
        f->width, f->height, f->resolution, f->floor_z, f->count(FloorCell::Observed),
        f->count(FloorCell::Traversed), f->count(FloorCell::Occupied), f->count(FloorCell::Unknown));
  if (const auto& v = graph.volume_layer)
    std::cout << fmt::format("volume layer  {} x {} x {} voxels at {} m: {} occupied\n", v->size.x(), v->size.y(),
                             v->size.z(), v->resolution, v->count());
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
