#include "og/graph/export.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "og/core/error.hpp"
#include "og/graph/glb.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/npy.hpp"
#include "og/io/ply.hpp"
#include "staged_scenes.hpp"
#include "testing.hpp"

namespace og {
namespace {

using staged::object;
using V = Eigen::Vector3f;
namespace fs = std::filesystem;

OctreeGraph lampOnTable() {
  GraphConfig config;
  config.octree.max_depth = 2;
  return buildOctreeGraph({object("table", V(0, 0, 0), V(1.2f, 0.8f, 0.75f), 4, 1),
                           object("lamp", V(0.5f, 0.3f, 0.75f), V(0.7f, 0.5f, 1.2f), 4, 2)},
                          config);
}

TEST(GraphJson, NodesEdgesAndRelationWordsBothWays) {
  const OctreeGraph g = lampOnTable();
  const auto j = graphToJson(g);
  EXPECT_EQ(j["format"], "octree-graph");
  ASSERT_EQ(j["nodes"].size(), 2u);
  EXPECT_EQ(j["nodes"][1]["label"], "lamp");
  EXPECT_EQ(j["nodes"][1]["caption"], "a lamp");
  EXPECT_EQ(j["nodes"][0]["bbox"]["max"][0], 1.2);  // shortest decimal, not 1.2000000476837158
  EXPECT_EQ(j["nodes"][1]["octree"]["leaf_count"], g.nodes[1].octree.leafCount());
  EXPECT_EQ(j["nodes"][1]["octree"]["bytes"], g.nodes[1].octree.encodedSize());
  EXPECT_FALSE(j["nodes"][0].contains("leaves"));
  EXPECT_FALSE(j["nodes"][0].contains("visual_feature"));
  EXPECT_EQ(j["metadata"]["graph_config"]["octree"]["max_depth"], 2);
  ASSERT_EQ(j["edges"].size(), 1u);
  EXPECT_EQ(j["edges"][0]["relation"], (nlohmann::json{"below", "under", "near"}));
  EXPECT_EQ(j["edges"][0]["inverse"], (nlohmann::json{"above", "on", "near"}));

  const auto full = graphToJson(g, {.leaves = true, .features = true});
  EXPECT_EQ(full["nodes"][0]["leaves"].size(), g.nodes[0].octree.leafCount());
  EXPECT_EQ(full["nodes"][0]["leaves"][0].size(), 6u);
  EXPECT_EQ(full["nodes"][1]["visual_feature"].size(), 4u);

  testing::TempDir dir;
  writeGraphJson(g, dir / "g.json");
  std::ifstream in(dir / "g.json");
  EXPECT_EQ(nlohmann::json::parse(in), j);
}

TEST(LeafBoxesPly, OneColouredBoxPerLeaf) {
  const OctreeGraph g = lampOnTable();
  testing::TempDir dir;
  writeLeafBoxesPly(g, dir / "leaves.ply");
  const PlyMesh mesh = readPly(dir / "leaves.ply");
  const std::size_t leaves = g.nodes[0].octree.leafCount() + g.nodes[1].octree.leafCount();
  ASSERT_EQ(mesh.cloud.size(), 8 * leaves);
  EXPECT_EQ(mesh.faces.size(), 12 * leaves);
  ASSERT_TRUE(mesh.cloud.hasColors());
  const auto& instance = mesh.vertex_labels.at("instance");
  const std::size_t first = 8 * g.nodes[0].octree.leafCount();
  EXPECT_EQ(instance.front(), 0);
  EXPECT_EQ(instance[first], 1);
  EXPECT_EQ(mesh.cloud.colors.front(), nodeColour(0));
  EXPECT_EQ(mesh.cloud.colors[first], nodeColour(1));
  EXPECT_FALSE(nodeColour(0) == nodeColour(1));
  // The first box's corners are the first leaf's box.
  const Box3f b = g.nodes[0].octree.leafBox(0);
  EXPECT_EQ(mesh.cloud.positions[0], b.min());
  EXPECT_EQ(mesh.cloud.positions[7], b.max());
}

// ---- An independent GLB reader: checks the container and glTF 2.0 rules it relies on and
// decodes the one mesh. Throws std::runtime_error naming the first violation.

struct ReadGlb {
  nlohmann::json gltf;
  bool has_bin = false;
  std::vector<std::uint8_t> bin;
  // The mesh (empty when the file has none).
  std::vector<V> positions, normals;
  std::vector<std::array<std::uint8_t, 4>> colours;
  std::vector<std::uint32_t> indices;
  int index_type = 0;
};

void require(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error(what);
}

std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
         std::uint32_t(p[3]) << 24;
}
float lef32(const std::uint8_t* p) {
  const std::uint32_t u = le32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

int componentBytes(int type) {
  switch (type) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: throw std::runtime_error("bad componentType " + std::to_string(type));
  }
}
int componentCount(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT4") return 16;
  throw std::runtime_error("bad accessor type " + type);
}

// Where accessor `a`'s elements start in the BIN chunk and their stride; checks bounds and
// alignment (componentType alignment; 4 bytes for vertex attributes).
std::pair<std::size_t, std::size_t> locate(const ReadGlb& g, int a, bool vertex_attribute) {
  const auto& acc = g.gltf.at("accessors").at(a);
  const auto& view = g.gltf.at("bufferViews").at(acc.at("bufferView").get<int>());
  require(view.at("buffer") == 0, "bufferView not in buffer 0");
  const std::size_t view_offset = view.value("byteOffset", 0u), view_len = view.at("byteLength");
  require(view_len >= 1, "empty bufferView");
  require(view_offset + view_len <= g.gltf["buffers"][0]["byteLength"].get<std::size_t>(),
          "bufferView beyond its buffer");
  const int ctype = acc.at("componentType");
  const std::size_t csize = componentBytes(ctype);
  const std::size_t elem = csize * componentCount(acc.at("type"));
  const std::size_t count = acc.at("count"), offset = acc.value("byteOffset", 0u);
  require(count >= 1, "accessor count 0");
  const std::size_t stride =
      view.contains("byteStride") ? view["byteStride"].get<std::size_t>() : elem;
  require(stride >= elem, "byteStride below element size");
  require(offset + (count - 1) * stride + elem <= view_len, "accessor overruns its bufferView");
  require((view_offset + offset) % csize == 0, "accessor not aligned to its component size");
  if (vertex_attribute) {
    require(view.at("target") == 34962, "vertex attribute view is not an ARRAY_BUFFER");
    require(offset % 4 == 0 && (view_offset + offset) % 4 == 0 && stride % 4 == 0,
            "vertex attribute not 4-byte aligned");
  } else {
    require(view.at("target") == 34963, "index view is not an ELEMENT_ARRAY_BUFFER");
    require(!view.contains("byteStride"), "index view has a byteStride");
  }
  return {view_offset + offset, stride};
}

std::vector<V> readVec3(const ReadGlb& g, int a) {
  const auto& acc = g.gltf["accessors"][a];
  require(acc.at("componentType") == 5126 && acc.at("type") == "VEC3", "expected float VEC3");
  const auto [start, stride] = locate(g, a, true);
  std::vector<V> out;
  for (std::size_t i = 0; i < acc["count"].get<std::size_t>(); ++i) {
    const std::uint8_t* p = g.bin.data() + start + i * stride;
    out.emplace_back(lef32(p), lef32(p + 4), lef32(p + 8));
  }
  return out;
}

ReadGlb readGlb(const std::vector<std::uint8_t>& b) {
  ReadGlb g;
  require(b.size() >= 20, "shorter than header + chunk header");
  require(b[0] == 'g' && b[1] == 'l' && b[2] == 'T' && b[3] == 'F', "magic is not glTF");
  require(le32(&b[4]) == 2, "container version is not 2");
  require(le32(&b[8]) == b.size(), "header length differs from the file size");
  const std::size_t json_len = le32(&b[12]);
  require(le32(&b[16]) == 0x4E4F534Au, "first chunk is not JSON");
  require(json_len % 4 == 0, "JSON chunk length not a multiple of 4");
  require(20 + json_len <= b.size(), "JSON chunk overruns the file");
  const std::string text(b.begin() + 20, b.begin() + 20 + static_cast<std::ptrdiff_t>(json_len));
  const std::size_t last = text.find_last_not_of(' ');
  require(last != std::string::npos && text[last] == '}', "JSON chunk not padded with spaces");
  g.gltf = nlohmann::json::parse(text);  // throws on invalid JSON
  std::size_t at = 20 + json_len;
  if (at < b.size()) {
    require(at + 8 <= b.size(), "truncated BIN chunk header");
    const std::size_t bin_len = le32(&b[at]);
    require(le32(&b[at + 4]) == 0x004E4942u, "second chunk is not BIN");
    require(bin_len % 4 == 0, "BIN chunk length not a multiple of 4");
    require(at + 8 + bin_len == b.size(), "BIN chunk does not end the file");
    g.has_bin = true;
    g.bin.assign(b.begin() + static_cast<std::ptrdiff_t>(at + 8), b.end());
  }

  const auto& j = g.gltf;
  require(j.at("asset").at("version") == "2.0", "asset.version is not 2.0");
  const auto& scene = j.at("scenes").at(j.value("scene", 0));
  for (int n : scene.value("nodes", std::vector<int>{}))
    require(n >= 0 && n < static_cast<int>(j.at("nodes").size()), "scene names a missing node");
  for (const auto& node : j.at("nodes"))
    if (node.contains("rotation")) {
      double norm = 0;
      for (double q : node["rotation"]) norm += q * q;
      require(std::abs(norm - 1) < 1e-9, "rotation is not a unit quaternion");
    }
  if (!j.contains("meshes")) {
    require(!g.has_bin && !j.contains("buffers"), "buffer without a mesh");
    return g;
  }
  require(g.has_bin, "mesh without a BIN chunk");
  require(j.at("buffers").size() == 1 && !j["buffers"][0].contains("uri"),
          "expected one buffer, the BIN chunk");
  const std::size_t buffer_len = j["buffers"][0].at("byteLength");
  require(buffer_len <= g.bin.size() && g.bin.size() - buffer_len < 4,
          "buffer length does not match the BIN chunk (padding > 3)");
  require(j["meshes"].size() == 1 && j["meshes"][0]["primitives"].size() == 1,
          "expected one mesh with one primitive");
  const auto& prim = j["meshes"][0]["primitives"][0];
  require(prim.value("mode", 4) == 4, "primitive is not TRIANGLES");
  const auto& attr = prim.at("attributes");
  g.positions = readVec3(g, attr.at("POSITION"));
  g.normals = readVec3(g, attr.at("NORMAL"));
  const std::size_t n = g.positions.size();
  require(g.normals.size() == n, "NORMAL count differs from POSITION");
  // POSITION must carry its exact min and max.
  const auto& pacc = j["accessors"][attr["POSITION"].get<int>()];
  for (int a = 0; a < 3; ++a) {
    float lo = g.positions[0][a], hi = lo;
    for (const V& p : g.positions) lo = std::min(lo, p[a]), hi = std::max(hi, p[a]);
    require(pacc.at("min").at(a).get<float>() == lo && pacc.at("max").at(a).get<float>() == hi,
            "POSITION min/max differ from the data");
  }
  for (const V& v : g.normals) require(std::abs(v.norm() - 1) < 1e-6f, "NORMAL not unit length");
  {
    const int a = attr.at("COLOR_0");
    const auto& acc = j["accessors"][a];
    require(acc.at("componentType") == 5121 && acc.at("type") == "VEC4" &&
                acc.value("normalized", false),
            "COLOR_0 is not normalised unsigned-byte RGBA");
    require(acc["count"] == n, "COLOR_0 count differs from POSITION");
    const auto [start, stride] = locate(g, a, true);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t* p = g.bin.data() + start + i * stride;
      g.colours.push_back({p[0], p[1], p[2], p[3]});
    }
  }
  const int ia = prim.at("indices");
  const auto& iacc = j["accessors"][ia];
  require(iacc.at("type") == "SCALAR", "indices not SCALAR");
  g.index_type = iacc.at("componentType");
  require(g.index_type == 5121 || g.index_type == 5123 || g.index_type == 5125,
          "indices not unsigned");
  const auto [start, stride] = locate(g, ia, false);
  const std::size_t count = iacc["count"], csize = componentBytes(g.index_type);
  require(count % 3 == 0, "index count not a multiple of 3");
  const std::uint32_t forbidden =
      g.index_type == 5121 ? 0xFFu : g.index_type == 5123 ? 0xFFFFu : 0xFFFFFFFFu;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint8_t* p = g.bin.data() + start + i * stride;
    const std::uint32_t v = csize == 1 ? p[0] : csize == 2 ? (p[0] | p[1] << 8) : le32(p);
    require(v < n && v != forbidden, "index out of range or the restart value");
    g.indices.push_back(v);
  }
  return g;
}

std::array<std::uint8_t, 4> linearRgba(const Rgb8& c) {
  auto lin = [](std::uint8_t x) {
    const double s = x / 255.0;
    const double l = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
    return static_cast<std::uint8_t>(std::lround(255 * l));
  };
  return {lin(c.r), lin(c.g), lin(c.b), 255};
}

// Checks that vertices [24k, 24k+24) and indices [36k, 36k+36) draw exactly `box`: 12 outward
// triangles on its faces, covering each face's area once.
void expectBoxMesh(const ReadGlb& g, std::size_t k, const Box3f& box) {
  SCOPED_TRACE("leaf box " + std::to_string(k));
  Box3f seen;
  for (std::size_t v = 24 * k; v < 24 * k + 24; ++v) seen.extend(g.positions[v]);
  ASSERT_EQ(seen.min(), box.min());
  ASSERT_EQ(seen.max(), box.max());
  double face_area[3][2] = {};
  const V centre = box.center();
  for (std::size_t t = 36 * k; t < 36 * k + 36; t += 3) {
    const std::uint32_t a = g.indices[t], b = g.indices[t + 1], c = g.indices[t + 2];
    for (std::uint32_t v : {a, b, c}) ASSERT_TRUE(v >= 24 * k && v < 24 * k + 24) << v;
    const V pa = g.positions[a], pb = g.positions[b], pc = g.positions[c];
    const V cross = (pb - pa).cross(pc - pa);
    ASSERT_GT(cross.norm(), 0.0f);
    const V n = cross.normalized();
    // On one face: the axis of the normal is constant and at the box's min or max.
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    ASSERT_NEAR(std::abs(n[axis]), 1.0f, 1e-6f);
    ASSERT_TRUE(pa[axis] == pb[axis] && pb[axis] == pc[axis]);
    const int side = pa[axis] == box.max()[axis] ? 1 : 0;
    ASSERT_EQ(pa[axis], side ? box.max()[axis] : box.min()[axis]);
    // Counter-clockwise seen from outside: the geometric normal points away from the centre,
    // and it is each vertex's NORMAL.
    ASSERT_GT(n.dot(pa - centre), 0.0f);
    for (std::uint32_t v : {a, b, c})
      ASSERT_EQ(g.normals[v], (side ? 1.0f : -1.0f) * V::Unit(axis));
    face_area[axis][side] += 0.5 * double(cross.norm());
  }
  const V e = box.sizes();
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side)
      EXPECT_NEAR(face_area[axis][side], double(e[(axis + 1) % 3]) * e[(axis + 2) % 3],
                  1e-6 * e.squaredNorm())
          << "axis " << axis << " side " << side;
}

TEST(LeafBoxesGlb, ValidGltfWhoseTrianglesAreTheLeafBoxes) {
  const OctreeGraph g = lampOnTable();
  const auto bytes = leafBoxesGlb(g);
  const ReadGlb r = readGlb(bytes);
  std::vector<Box3f> boxes;
  std::vector<std::size_t> node_of;
  for (std::size_t i = 0; i < g.nodes.size(); ++i)
    for (const Box3f& b : g.nodes[i].octree.leafBoxes()) boxes.push_back(b), node_of.push_back(i);
  ASSERT_GT(boxes.size(), 2u);
  ASSERT_EQ(r.positions.size(), 24 * boxes.size());
  ASSERT_EQ(r.indices.size(), 36 * boxes.size());
  EXPECT_EQ(r.index_type, 5123);  // few vertices: u16
  Box3f all;
  for (const Box3f& b : boxes) all.extend(b);
  const auto& pacc = r.gltf["accessors"][0];
  EXPECT_EQ(pacc["min"], (nlohmann::json{all.min().x(), all.min().y(), all.min().z()}));
  EXPECT_EQ(pacc["max"], (nlohmann::json{all.max().x(), all.max().y(), all.max().z()}));
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    expectBoxMesh(r, k, boxes[k]);
    for (std::size_t v = 24 * k; v < 24 * k + 24; ++v)
      ASSERT_EQ(r.colours[v], linearRgba(nodeColour(node_of[k]))) << v;
  }
  // Buffer layout: POSITION, NORMAL, COLOR_0 then the indices, tightly packed.
  const std::size_t n = r.positions.size();
  const auto& views = r.gltf["bufferViews"];
  EXPECT_EQ(views[1]["byteOffset"], 12 * n);
  EXPECT_EQ(views[2]["byteOffset"], 24 * n);
  EXPECT_EQ(views[3]["byteOffset"], 28 * n);
  EXPECT_EQ(r.gltf["buffers"][0]["byteLength"], 28 * n + 2 * r.indices.size());
  EXPECT_EQ(r.bin.size(), (28 * n + 2 * r.indices.size() + 3) / 4 * 4);

  // The node: world z-up turned y-up by its rotation; extras map instances to ranges.
  const auto& node = r.gltf["nodes"][0];
  EXPECT_EQ(node["mesh"], 0);
  const Eigen::Quaterniond q(node["rotation"][3].get<double>(), node["rotation"][0].get<double>(),
                             node["rotation"][1].get<double>(), node["rotation"][2].get<double>());
  EXPECT_TRUE((q * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  const auto& inst = node["extras"]["instances"];
  ASSERT_EQ(inst.size(), 2u);
  const std::size_t leaves0 = g.nodes[0].octree.leafCount();
  EXPECT_EQ(inst[1]["id"], g.nodes[1].id);
  EXPECT_EQ(inst[1]["label"], "lamp");
  EXPECT_EQ(inst[1]["first_vertex"], 24 * leaves0);
  EXPECT_EQ(inst[1]["vertex_count"], 24 * g.nodes[1].octree.leafCount());
  EXPECT_EQ(inst[1]["first_index"], 36 * leaves0);
  EXPECT_EQ(inst[1]["index_count"], 36 * g.nodes[1].octree.leafCount());
  const Rgb8 c1 = nodeColour(1);
  EXPECT_EQ(inst[1]["colour"], (nlohmann::json{c1.r, c1.g, c1.b}));
  EXPECT_EQ(r.gltf["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"],
            (nlohmann::json{1.0, 1.0, 1.0, 1.0}));
}

TEST(LeafBoxesGlb, HeaderBytesAreLittleEndian) {
  const auto bytes = leafBoxesGlb(lampOnTable());
  ASSERT_GE(bytes.size(), 28u);
  EXPECT_EQ(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + 8),
            (std::vector<std::uint8_t>{'g', 'l', 'T', 'F', 2, 0, 0, 0}));
  EXPECT_EQ(bytes[8] | bytes[9] << 8 | bytes[10] << 16 | bytes[11] << 24,
            static_cast<int>(bytes.size()));
  EXPECT_EQ(std::string(bytes.begin() + 16, bytes.begin() + 20), "JSON");
  EXPECT_EQ(bytes[20], '{');
  EXPECT_EQ(bytes.size() % 4, 0u);
}

TEST(LeafBoxesGlb, ManyLeavesUseU32Indices) {
  GraphConfig config;
  config.octree.max_depth = 5;
  const OctreeGraph g =
      buildOctreeGraph({object("wall", V(0, 0, 0), V(2.0f, 1.0f, 1.5f), 0, 0, 0.02f)}, config);
  const std::size_t leaves = g.nodes[0].octree.leafCount();
  ASSERT_GT(24 * leaves, 65535u);
  const ReadGlb r = readGlb(leafBoxesGlb(g));
  EXPECT_EQ(r.index_type, 5125);
  ASSERT_EQ(r.positions.size(), 24 * leaves);
  const auto boxes = g.nodes[0].octree.leafBoxes();
  for (std::size_t k : {std::size_t{0}, leaves / 3, leaves / 2, leaves - 1})
    expectBoxMesh(r, k, boxes[k]);
}

GlbMesh triangles(std::size_t vertices) {
  GlbMesh m;
  for (std::size_t i = 0; i < vertices; ++i) {
    m.positions.emplace_back(float(i % 7), float(i / 7 % 5), float(i % 3));
    m.normals.push_back(V::UnitZ());
    m.colours.push_back({10, 128, 255});
    m.indices.push_back(static_cast<std::uint32_t>(i));
  }
  return m;
}

TEST(Glb, IndexWidthSwitchesAbove65535Vertices) {
  const ReadGlb a = readGlb(encodeGlb(triangles(65535)));
  EXPECT_EQ(a.index_type, 5123);
  EXPECT_EQ(a.indices.back(), 65534u);
  const ReadGlb b = readGlb(encodeGlb(triangles(65538)));
  EXPECT_EQ(b.index_type, 5125);
  EXPECT_EQ(b.indices.back(), 65537u);
  EXPECT_EQ(b.colours[0], (std::array<std::uint8_t, 4>{1, 55, 255, 255}));
  // Without z_up the node has no rotation.
  EXPECT_FALSE(readGlb(encodeGlb(triangles(3), {.name = "t", .z_up = false, .extras = nullptr}))
                   .gltf["nodes"][0]
                   .contains("rotation"));
}

TEST(Glb, SrgbToLinear) {
  EXPECT_EQ(srgbToLinearByte(0), 0);
  EXPECT_EQ(srgbToLinearByte(255), 255);
  EXPECT_EQ(srgbToLinearByte(10), 1);    // linear segment: 10 / 12.92
  EXPECT_EQ(srgbToLinearByte(128), 55);  // 0.2158
  EXPECT_EQ(srgbToLinearByte(188), 128);
}

TEST(Glb, EmptyGraphIsAValidFileWithoutMesh) {
  const ReadGlb r = readGlb(leafBoxesGlb(OctreeGraph{}));
  EXPECT_FALSE(r.has_bin);
  EXPECT_FALSE(r.gltf.contains("meshes"));
  EXPECT_FALSE(r.gltf.contains("buffers"));
  ASSERT_EQ(r.gltf["nodes"].size(), 1u);
  EXPECT_TRUE(r.gltf["nodes"][0]["extras"]["instances"].empty());
}

TEST(Glb, RejectsInconsistentMeshes) {
  GlbMesh m = triangles(6);
  m.normals.pop_back();
  EXPECT_THROW(encodeGlb(m), std::invalid_argument);
  m = triangles(6);
  m.indices.pop_back();
  EXPECT_THROW(encodeGlb(m), std::invalid_argument);
  m = triangles(6);
  m.indices[2] = 6;
  EXPECT_THROW(encodeGlb(m), std::invalid_argument);
  m = triangles(6);
  m.positions[4].y() = std::nanf("");
  EXPECT_THROW(encodeGlb(m), std::invalid_argument);
  m = triangles(4);
  m.indices.clear();
  EXPECT_THROW(encodeGlb(m), std::invalid_argument);
}

// The reader is strict: damaged files fail it (so the passes above mean something).
TEST(Glb, ReaderRejectsDamagedFiles) {
  const auto good = leafBoxesGlb(lampOnTable());
  auto truncated = good;
  truncated.resize(good.size() - 4);
  EXPECT_THROW(readGlb(truncated), std::runtime_error);
  auto magic = good;
  magic[0] = 'G';
  EXPECT_THROW(readGlb(magic), std::runtime_error);
  auto version = good;
  version[4] = 1;
  EXPECT_THROW(readGlb(version), std::runtime_error);
  // Move the BIN chunk by one byte: length and alignment no longer hold.
  auto shifted = good;
  const std::size_t json_len = good[12] | good[13] << 8;
  shifted.insert(shifted.begin() + 20 + static_cast<std::ptrdiff_t>(json_len), 0);
  shifted[8] = static_cast<std::uint8_t>(shifted.size());
  shifted[9] = static_cast<std::uint8_t>(shifted.size() >> 8);
  shifted[10] = static_cast<std::uint8_t>(shifted.size() >> 16);
  EXPECT_THROW(readGlb(shifted), std::runtime_error);
}

TEST(LeafBoxesGlb, WritesAtomically) {
  const OctreeGraph g = lampOnTable();
  testing::TempDir dir;
  writeLeafBoxesGlb(g, dir / "leaves.glb");
  const std::string file = testing::readFileBytes(dir / "leaves.glb");
  const auto bytes = leafBoxesGlb(g);
  EXPECT_EQ(file, std::string(bytes.begin(), bytes.end()));
  EXPECT_THROW(writeLeafBoxesGlb(g, dir / "missing" / "leaves.glb"), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
}

// The real scene: the leaves of every ground-truth instance of scene0000_00, in one valid file.
TEST(LeafBoxesGlb, ScanNetGroundTruthInstances) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_vert_all.npy");
  const auto dir = testing::dataDir() / "scannet-scene0000";
  const NpyArray verts = readNpy(dir / "scene0000_00_vert_all.npy");
  const auto ins = readNpy(dir / "scene0000_00_ins_label_all.npy").as<std::uint32_t>();
  const auto xyz = verts.as<float>();
  const std::size_t cols = verts.shape.at(1);
  std::map<std::uint32_t, std::vector<V>> by_id;
  for (std::size_t i = 0; i < ins.size(); ++i)
    if (ins[i]) by_id[ins[i]].emplace_back(xyz[i * cols], xyz[i * cols + 1], xyz[i * cols + 2]);
  OctreeGraph g;  // nodes only: the export does not need edges
  for (const auto& [id, pts] : by_id) {
    GraphNode n;
    n.id = id;
    n.label = "object";
    n.octree = buildAdaptiveOctree(pts, 4);
    g.nodes.push_back(std::move(n));
  }
  ASSERT_EQ(g.nodes.size(), 67u);
  const ReadGlb r = readGlb(leafBoxesGlb(g));
  std::size_t k = 0;
  for (std::size_t i = 0; i < g.nodes.size(); ++i)
    for (const Box3f& b : g.nodes[i].octree.leafBoxes()) {
      expectBoxMesh(r, k, b);
      ASSERT_EQ(r.colours[24 * k], linearRgba(nodeColour(i)));
      ++k;
    }
  EXPECT_EQ(r.positions.size(), 24 * k);
  EXPECT_EQ(r.gltf["nodes"][0]["extras"]["instances"].size(), 67u);
}


TEST(ExportGraph, WritesEachRequestedFileAndSaysWhat) {
  testing::TempDir dir;
  const OctreeGraph g = lampOnTable();
  saveOgx(g, dir / "scene.ogx");
  const std::string text = exportGraph(dir / "scene.ogx", {.glb = {}, .ply = dir / "boxes.ply", .json = dir / "g.json",
                                                            .json_options = {.leaves = true, .features = false}});
  std::size_t leaves = 0;
  for (const GraphNode& n : g.nodes) leaves += n.octree.leafCount();
  EXPECT_EQ(text, fmt::format("wrote {} (binary PLY, {} leaf boxes of 2 nodes, {} bytes)\n"
                              "wrote {} (JSON, 2 nodes, 1 edges, {} bytes)\n",
                              (dir / "boxes.ply").string(), leaves, fs::file_size(dir / "boxes.ply"),
                              (dir / "g.json").string(), fs::file_size(dir / "g.json")));
  EXPECT_FALSE(fs::exists(dir / "boxes.glb"));
  EXPECT_TRUE(nlohmann::json::parse(testing::readFileBytes(dir / "g.json"))["nodes"][0].contains("leaves"));
}

TEST(ExportGraph, ABadDestinationOrNoneWritesNothing) {
  testing::TempDir dir;
  saveOgx(lampOnTable(), dir / "scene.ogx");
  EXPECT_EQ(testing::inputErrorOf([&] { exportGraph(dir / "scene.ogx", {}); }),
            "export: nothing to write; give --glb, --ply and/or --json");
  const std::string error = testing::inputErrorOf(
      [&] { exportGraph(dir / "scene.ogx", {.glb = dir / "a.glb", .ply = dir / "no/such/b.ply", .json = {}, .json_options = {}}); });
  EXPECT_EQ(error, (dir / "no/such/b.ply").string() + ": output folder does not exist");
  EXPECT_FALSE(fs::exists(dir / "a.glb"));  // checked before any file is written
}

}  // namespace
}  // namespace og
