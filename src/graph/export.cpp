#include "og/graph/export.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "og/core/error.hpp"
#include "og/graph/glb.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/ply.hpp"

namespace og {

namespace {

// The shortest decimal that reads back as the same float (JSON numbers are doubles).
double tidy(float v) { return std::stod(fmt::format("{}", v)); }

nlohmann::json vec(const Eigen::Vector3f& v) { return {tidy(v.x()), tidy(v.y()), tidy(v.z())}; }

nlohmann::json box(const Box3f& b) { return {{"min", vec(b.min())}, {"max", vec(b.max())}}; }

nlohmann::json floats(const std::vector<float>& f) {
  nlohmann::json a = nlohmann::json::array();
  for (float x : f) a.push_back(tidy(x));
  return a;
}

}  // namespace

nlohmann::json graphToJson(const OctreeGraph& graph, const GraphJsonOptions& options) {
  nlohmann::json j;
  j["format"] = "octree-graph";
  j["frame"] = "world, metres, z up; +x = right, +y = away from the viewer (behind)";
  j["bounds"] = graph.nodes.empty() ? nlohmann::json(nullptr) : box(graph.bounds());
  j["metadata"] = graph.metadata.empty()
                      ? nlohmann::json(nullptr)
                      : nlohmann::json::parse(graph.metadata, nullptr, false);
  if (j["metadata"].is_discarded()) j["metadata"] = graph.metadata;
  nlohmann::json nodes = nlohmann::json::array();
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    const GraphNode& n = graph.nodes[i];
    nlohmann::json node{{"index", i},
                        {"id", n.id},
                        {"label", n.label},
                        {"confidence", tidy(n.confidence)},
                        {"caption", n.caption},
                        {"centre", vec(n.centre)},
                        {"bbox", box(n.bbox)},
                        {"vertex_count", n.vertex_count}};
    const Octree& t = n.octree;
    node["octree"] = {{"max_depth", t.maxDepth()},
                      {"root", t.empty() ? nlohmann::json(nullptr) : box(t.rootBox())},
                      {"leaf_count", t.leafCount()},
                      {"bytes", t.encodedSize()},
                      {"occupied_volume", t.occupiedVolume()}};
    if (options.leaves) {
      nlohmann::json leaves = nlohmann::json::array();
      for (const auto& b : t.leafBoxes())
        leaves.push_back({tidy(b.min().x()), tidy(b.min().y()), tidy(b.min().z()),
                          tidy(b.max().x()), tidy(b.max().y()), tidy(b.max().z())});
      node["leaves"] = std::move(leaves);
    }
    if (options.features) {
      node["visual_feature"] = floats(n.visual_feature);
      node["caption_feature"] = floats(n.caption_feature);
    }
    nodes.push_back(std::move(node));
  }
  j["nodes"] = std::move(nodes);
  nlohmann::json edges = nlohmann::json::array();
  for (const GraphEdge& e : graph.edges)
    edges.push_back({{"i", e.i},
                     {"j", e.j},
                     {"distance", tidy(e.distance)},
                     {"vector", vec(e.vector)},
                     {"surface_distance", tidy(e.surface_distance)},
                     {"relation", e.relation.words()},
                     {"inverse", e.relation.inverse().words()}});
  j["edges"] = std::move(edges);
  return j;
}

void writeGraphJson(const OctreeGraph& graph, const std::filesystem::path& file,
                    const GraphJsonOptions& options) {
  const std::string text = graphToJson(graph, options).dump(1) + "\n";
  writeFileAtomic(file, [&](std::ostream& out) { out << text; });
}

Rgb8 nodeColour(std::size_t index) {
  // Hues spaced by the golden angle; alternating saturation/value for neighbours.
  const double h = std::fmod(static_cast<double>(index) * 0.6180339887498949, 1.0) * 6.0;
  const double s = index % 2 ? 0.55 : 0.8, v = index % 3 == 2 ? 0.75 : 0.95;
  const int sector = static_cast<int>(h);
  const double f = h - sector, p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (sector) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
  }
  auto byte = [](double x) { return static_cast<std::uint8_t>(std::lround(x * 255.0)); };
  return {byte(r), byte(g), byte(b)};
}

void writeLeafBoxesPly(const OctreeGraph& graph, const std::filesystem::path& file) {
  // Corner k of a box: bit 0 = x max, bit 1 = y max, bit 2 = z max. Outward-facing triangles.
  static constexpr std::uint32_t kFaces[12][3] = {
      {0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
      {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  PlyMesh mesh;
  auto& instance = mesh.vertex_labels["instance"];
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    const Rgb8 colour = nodeColour(i);
    for (const auto& b : graph.nodes[i].octree.leafBoxes()) {
      const auto base = static_cast<std::uint32_t>(mesh.cloud.positions.size());
      for (int k = 0; k < 8; ++k) {
        mesh.cloud.positions.emplace_back(k & 1 ? b.max().x() : b.min().x(),
                                          k & 2 ? b.max().y() : b.min().y(),
                                          k & 4 ? b.max().z() : b.min().z());
        mesh.cloud.colors.push_back(colour);
        instance.push_back(graph.nodes[i].id);
      }
      for (const auto& f : kFaces) mesh.faces.push_back({base + f[0], base + f[1], base + f[2]});
    }
  }
  writePly(file, mesh, PlyFormat::BinaryLittleEndian);
}

std::vector<std::uint8_t> leafBoxesGlb(const OctreeGraph& graph) {
  GlbMesh mesh;
  nlohmann::json instances = nlohmann::json::array();
  std::size_t leaves = 0;
  for (const GraphNode& n : graph.nodes) leaves += n.octree.leafCount();
  mesh.positions.reserve(24 * leaves);
  mesh.normals.reserve(24 * leaves);
  mesh.colours.reserve(24 * leaves);
  mesh.indices.reserve(36 * leaves);
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    const GraphNode& node = graph.nodes[i];
    const Rgb8 colour = nodeColour(i);
    const std::size_t first_vertex = mesh.positions.size(), first_index = mesh.indices.size();
    for (const Box3f& b : node.octree.leafBoxes()) {
      // Face on axis a, side s: corners (u, v) over the next two axes b, c, counter-clockwise
      // seen from outside (e_b × e_c = e_a, so the max side keeps the order, the min side flips).
      for (int a = 0; a < 3; ++a)
        for (int s = 0; s < 2; ++s) {
          const int ab = (a + 1) % 3, ac = (a + 2) % 3;
          static constexpr int kUv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
          Eigen::Vector3f normal = Eigen::Vector3f::Zero();
          normal[a] = s ? 1.0f : -1.0f;
          const auto base = static_cast<std::uint32_t>(mesh.positions.size());
          for (int k = 0; k < 4; ++k) {
            const int* uv = kUv[s ? k : 3 - k];
            Eigen::Vector3f p;
            p[a] = s ? b.max()[a] : b.min()[a];
            p[ab] = uv[0] ? b.max()[ab] : b.min()[ab];
            p[ac] = uv[1] ? b.max()[ac] : b.min()[ac];
            mesh.positions.push_back(p);
            mesh.normals.push_back(normal);
            mesh.colours.push_back(colour);
          }
          for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) mesh.indices.push_back(base + k);
        }
    }
    instances.push_back({{"index", i},
                         {"id", node.id},
                         {"label", node.label},
                         {"colour", {colour.r, colour.g, colour.b}},
                         {"leaf_count", node.octree.leafCount()},
                         {"first_vertex", first_vertex},
                         {"vertex_count", mesh.positions.size() - first_vertex},
                         {"first_index", first_index},
                         {"index_count", mesh.indices.size() - first_index}});
  }
  GlbOptions options;
  options.name = "octree-graph leaf boxes";
  options.extras = {{"format", "octree-graph leaf boxes"},
                    {"frame", "world, metres, z up (the node rotation shows it y-up)"},
                    {"instances", std::move(instances)}};
  return encodeGlb(mesh, options);
}

void writeLeafBoxesGlb(const OctreeGraph& graph, const std::filesystem::path& file) {
  const std::vector<std::uint8_t> bytes = leafBoxesGlb(graph);
  writeFileAtomic(file, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  });
}

namespace {

std::string joinWords(const std::vector<std::string>& words) {
  std::string s;
  for (const auto& w : words) s += (s.empty() ? "" : ",") + w;
  return s.empty() ? "-" : s;
}

}  // namespace

std::string graphSummaryText(const OctreeGraph& graph, const std::string& name, bool edges) {
  const OgxStorage storage = ogxStorage(graph);
  std::string out;
  const Box3f b = graph.bounds();
  out += fmt::format("{}: {} nodes, {} edges, features {}-d visual / {}-d caption\n", name,
                           graph.nodes.size(), graph.edges.size(), graph.visualDim(),
                           graph.captionDim());
  if (!b.isEmpty())
    out += fmt::format("bounds  [{:.2f}, {:.2f}, {:.2f}] – [{:.2f}, {:.2f}, {:.2f}] m\n",
                             b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(),
                             b.max().z());
  out += "\n  id  label                 conf  points  leaves  octree B  centre\n";
  for (const GraphNode& n : graph.nodes)
    out += fmt::format("{:4}  {:<20} {:5.2f} {:7} {:7} {:9}  ({:.2f}, {:.2f}, {:.2f})\n", n.id,
                             n.label.empty() ? "?" : n.label, n.confidence, n.vertex_count,
                             n.octree.leafCount(), n.octree.encodedSize(), n.centre.x(),
                             n.centre.y(), n.centre.z());
  if (edges) {
    out += "\n   i    j  dist m  surface m  relation (i → j)\n";
    for (const GraphEdge& e : graph.edges)
      out += fmt::format("{:4} {:4}  {:6.2f}  {:9.2f}  {}\n", graph.nodes[e.i].id,
                               graph.nodes[e.j].id, e.distance, e.surface_distance,
                               joinWords(e.relation.words()));
  }
  out += fmt::format(
      "\nstorage  total {} B: header {}, metadata {}, nodes {}, text {}, octrees {}, visual "
      "features {}, caption features {}, edges {}, floor layer {}, volume layer {}\n",
      storage.total(), storage.header, storage.metadata, storage.node_records, storage.text,
      storage.octrees, storage.visual_features, storage.caption_features, storage.edges,
      storage.floor_layer, storage.volume_layer);
  if (const auto& f = graph.floor_layer)
    out += fmt::format(
        "floor layer  {} x {} cells at {} m, floor at z = {:.3f} m: {} observed floor, {} "
        "traversed, {} occupied, {} unknown\n",
        f->width, f->height, f->resolution, f->floor_z, f->count(FloorCell::Observed),
        f->count(FloorCell::Traversed), f->count(FloorCell::Occupied), f->count(FloorCell::Unknown));
  if (const auto& v = graph.volume_layer)
    out += fmt::format("volume layer  {} x {} x {} voxels at {} m: {} occupied\n", v->size.x(), v->size.y(),
                             v->size.z(), v->resolution, v->count());
  return out;
}

std::string exportGraph(const std::filesystem::path& ogx, const GraphExport& r) {
  if (r.glb.empty() && r.ply.empty() && r.json.empty())
    throw InputError("export: nothing to write; give --glb, --ply and/or --json");
  checkOutputFiles({r.glb, r.ply, r.json});
  const OctreeGraph graph = loadOgx(ogx);
  std::size_t leaves = 0;
  for (const GraphNode& n : graph.nodes) leaves += n.octree.leafCount();
  const std::string boxes = fmt::format("{} leaf boxes of {} nodes", leaves, graph.nodes.size());
  std::string text;
  auto wrote = [&](const std::filesystem::path& file, const std::string& what) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    text += fmt::format("wrote {} ({}, {} bytes)\n", file.string(), what, ec ? 0 : size);
  };
  if (!r.glb.empty()) {
    writeLeafBoxesGlb(graph, r.glb);
    wrote(r.glb, "glTF 2.0 binary, " + boxes);
  }
  if (!r.ply.empty()) {
    writeLeafBoxesPly(graph, r.ply);
    wrote(r.ply, "binary PLY, " + boxes);
  }
  if (!r.json.empty()) {
    writeGraphJson(graph, r.json, r.json_options);
    wrote(r.json, fmt::format("JSON, {} nodes, {} edges", graph.nodes.size(), graph.edges.size()));
  }
  return text;
}

}  // namespace og
