#pragma once
// Exports of an Octree-Graph for people and viewers: JSON, and a PLY or GLB of occupied leaf
// boxes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "og/core/image.hpp"
#include "og/graph/octree_graph.hpp"

namespace og {

/// What the JSON export includes besides nodes, edges and relation words.
struct GraphJsonOptions {
  bool leaves = false;    ///< every occupied leaf box per node
  bool features = false;  ///< the visual and caption features
};

/// The graph as JSON: {"format", "frame", "bounds", "metadata", "nodes": [...], "edges": [...]};
/// each edge lists its relation words both ways ("relation": i→j, "inverse": j→i).
nlohmann::json graphToJson(const OctreeGraph& graph, const GraphJsonOptions& options = {});
/// Writes graphToJson atomically (indented).
void writeGraphJson(const OctreeGraph& graph, const std::filesystem::path& file,
                    const GraphJsonOptions& options = {});

/// What `octree-graph inspect` prints for a graph read from `name`: counts and bounds, a row per
/// node, with `edges` a row per edge and its relation words, the storage of each part and the
/// floor and volume layers.
std::string graphSummaryText(const OctreeGraph& graph, const std::string& name, bool edges = false);

/// The files of `octree-graph export`; an empty path is not written.
struct GraphExport {
  std::filesystem::path glb, ply, json;
  GraphJsonOptions json_options;
};

/// Checks every destination (checkOutputFiles), reads the .ogx file and writes the requested
/// files, each whole or not at all. Returns a line per file: "wrote F (what, N bytes)".
/// InputError when nothing is requested, for a bad destination or an unreadable graph.
std::string exportGraph(const std::filesystem::path& ogx, const GraphExport& request);

/// Colour of node `index` in exports (a fixed, well-spread palette).
Rgb8 nodeColour(std::size_t index);
/// Writes the occupied leaf boxes of every node as a triangle mesh (binary PLY; 8 vertices and
/// 12 triangles per leaf), vertices coloured by node and labelled "instance" = node id.
void writeLeafBoxesPly(const OctreeGraph& graph, const std::filesystem::path& file);

/// The occupied leaf boxes of every node as binary glTF 2.0 (glb.hpp): one mesh, 24 vertices
/// (4 per face, with the face normal) and 12 triangles per leaf, nodes in order and leaves
/// breadth-first, coloured by node (nodeColour). The node's extras list, per graph node, its
/// id, label, colour and its vertex and index ranges.
std::vector<std::uint8_t> leafBoxesGlb(const OctreeGraph& graph);
/// Writes leafBoxesGlb atomically.
void writeLeafBoxesGlb(const OctreeGraph& graph, const std::filesystem::path& file);

}  // namespace og
