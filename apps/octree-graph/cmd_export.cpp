// octree-graph export: an .ogx Octree-Graph as files for viewers and people (GLB, PLY, JSON).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "og/core/error.hpp"
#include "og/graph/export.hpp"
#include "og/graph/ogx.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

struct ExportOptions {
  std::string file;
  std::string glb, ply, json;
  bool leaves = false;
  bool features = false;
};

void report(bool quiet, const std::string& file, const std::string& what) {
  if (quiet) return;
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  std::cout << fmt::format("wrote {} ({}, {} bytes)\n", file, what, ec ? 0 : size);
}

int runExport(const ExportOptions& o, const GlobalOptions& global) {
  if (o.glb.empty() && o.ply.empty() && o.json.empty())
    throw InputError("export: nothing to write; give --glb, --ply and/or --json");
  // Check every destination before writing any, so a bad one leaves no output at all.
  for (const std::string* out : {&o.glb, &o.ply, &o.json}) {
    if (out->empty()) continue;
    const fs::path parent = fs::path(*out).parent_path();
    if (!parent.empty() && !fs::is_directory(parent))
      throw InputError(*out, "output folder does not exist");
    if (fs::is_directory(*out)) throw InputError(*out, "is a folder");
    for (const std::string* other : {&o.glb, &o.ply, &o.json})
      if (other != out && *other == *out) throw InputError(*out, "named for two outputs");
  }
  const OctreeGraph graph = loadOgx(o.file);
  std::size_t leaves = 0;
  for (const GraphNode& n : graph.nodes) leaves += n.octree.leafCount();
  const std::string boxes = fmt::format("{} leaf boxes of {} nodes", leaves, graph.nodes.size());
  if (!o.glb.empty()) {
    writeLeafBoxesGlb(graph, o.glb);
    report(global.quiet, o.glb, "glTF 2.0 binary, " + boxes);
  }
  if (!o.ply.empty()) {
    writeLeafBoxesPly(graph, o.ply);
    report(global.quiet, o.ply, "binary PLY, " + boxes);
  }
  if (!o.json.empty()) {
    writeGraphJson(graph, o.json, {.leaves = o.leaves, .features = o.features});
    report(global.quiet, o.json,
           fmt::format("JSON, {} nodes, {} edges", graph.nodes.size(), graph.edges.size()));
  }
  return 0;
}

Registrar export_command{
    {"export", "Write an .ogx Octree-Graph as GLB / PLY leaf boxes or JSON", 61,
     [](CLI::App& app, const GlobalOptions& global) {
       auto o = std::make_shared<ExportOptions>();
       app.footer(
           "--glb and --ply draw every occupied octree leaf as a box coloured by object (glTF "
           "2.0 binary, z up turned y up by the node rotation / binary PLY with an 'instance' "
           "vertex property); --json writes the nodes, edges and relation words. Any "
           "combination may be given; each file is written whole or not at all.\n"
           "Example: octree-graph export out/scene.ogx --glb scene.glb --json scene.json");
       app.add_option("file", o->file, "The .ogx file")->required();
       app.add_option("--glb", o->glb, "Write the leaf boxes as binary glTF 2.0 (.glb)");
       app.add_option("--ply", o->ply, "Write the leaf boxes as a binary PLY mesh");
       app.add_option("--json", o->json, "Write the graph as JSON");
       app.add_flag("--leaves", o->leaves, "With --json: include every occupied leaf box");
       app.add_flag("--features", o->features,
                    "With --json: include the visual and caption features");
       return [o, &global] { return runExport(*o, global); };
     }}};

}  // namespace
}  // namespace og::cli
