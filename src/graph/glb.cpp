#include "og/graph/glb.hpp"

#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "og/io/atomic_output.hpp"

namespace og {

namespace {

constexpr std::uint32_t kGlbMagic = 0x46546C67;   // "glTF"
constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr int kFloat = 5126, kUnsignedByte = 5121, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

class LeBytes {
 public:
  std::vector<std::uint8_t> data;
  void u8(std::uint8_t v) { data.push_back(v); }
  void u16(std::uint16_t v) {
    data.push_back(static_cast<std::uint8_t>(v));
    data.push_back(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (int s = 0; s < 32; s += 8) data.push_back(static_cast<std::uint8_t>(v >> s));
  }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void vec3(const Eigen::Vector3f& v) {
    f32(v.x());
    f32(v.y());
    f32(v.z());
  }
  void pad(std::uint8_t fill) {
    while (data.size() % 4) data.push_back(fill);
  }
};

bool finite(const Eigen::Vector3f& v) { return v.allFinite(); }

void check(const GlbMesh& m) {
  const std::size_t n = m.positions.size();
  if (m.normals.size() != n || m.colours.size() != n)
    throw std::invalid_argument("glb: positions, normals and colours differ in length");
  if (m.indices.size() % 3) throw std::invalid_argument("glb: index count is not a multiple of 3");
  if (n > std::numeric_limits<std::uint32_t>::max() - 1u)
    throw std::invalid_argument("glb: too many vertices");
  if (m.indices.empty() && n % 3)
    throw std::invalid_argument("glb: without indices the vertex count must be a multiple of 3");
  for (std::uint32_t i : m.indices)
    if (i >= n) throw std::invalid_argument("glb: index out of range");
  for (std::size_t i = 0; i < n; ++i)
    if (!finite(m.positions[i]) || !finite(m.normals[i]))
      throw std::invalid_argument("glb: position or normal is not finite");
}

nlohmann::json floatArray(const Eigen::Vector3f& v) {
  return {static_cast<double>(v.x()), static_cast<double>(v.y()), static_cast<double>(v.z())};
}

}  // namespace

std::uint8_t srgbToLinearByte(std::uint8_t srgb) {
  const double c = srgb / 255.0;
  const double lin = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
  return static_cast<std::uint8_t>(std::lround(lin * 255.0));
}

std::vector<std::uint8_t> encodeGlb(const GlbMesh& mesh, const GlbOptions& options) {
  check(mesh);
  const std::size_t n = mesh.positions.size();
  nlohmann::json node{{"name", options.name}};
  // −90° about x: (x, y, z) → (x, z, −y), so world z points along glTF +y.
  if (options.z_up) node["rotation"] = {-0.7071067811865476, 0.0, 0.0, 0.7071067811865476};
  if (!options.extras.is_null()) node["extras"] = options.extras;
  nlohmann::json gltf{{"asset", {{"version", "2.0"}, {"generator", "octree-graph"}}},
                      {"scene", 0},
                      {"scenes", {{{"nodes", {0}}}}}};

  LeBytes bin;
  if (n > 0) {
    node["mesh"] = 0;
    Eigen::Vector3f lo = mesh.positions[0], hi = mesh.positions[0];
    for (const auto& p : mesh.positions) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const bool wide = n > 65535;  // 65535 itself is not a valid u16 index
    const std::size_t positions = 0, normals = 12 * n, colours = 24 * n, indices = 28 * n;
    bin.data.reserve(28 * n + (wide ? 4 : 2) * mesh.indices.size() + 3);
    for (const auto& p : mesh.positions) bin.vec3(p);
    for (const auto& v : mesh.normals) bin.vec3(v);
    for (const Rgb8& c : mesh.colours) {
      bin.u8(srgbToLinearByte(c.r));
      bin.u8(srgbToLinearByte(c.g));
      bin.u8(srgbToLinearByte(c.b));
      bin.u8(255);
    }
    for (std::uint32_t i : mesh.indices) wide ? bin.u32(i) : bin.u16(static_cast<std::uint16_t>(i));
    const std::size_t index_bytes = bin.data.size() - indices;
    const std::size_t buffer_bytes = bin.data.size();
    bin.pad(0);

    auto view = [](std::size_t offset, std::size_t length, int target) {
      return nlohmann::json{{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length},
                            {"target", target}};
    };
    gltf["buffers"] = {{{"byteLength", buffer_bytes}}};
    gltf["bufferViews"] = {view(positions, 12 * n, kArrayBuffer),
                           view(normals, 12 * n, kArrayBuffer),
                           view(colours, 4 * n, kArrayBuffer)};
    gltf["accessors"] = {
        {{"bufferView", 0}, {"componentType", kFloat}, {"count", n}, {"type", "VEC3"},
         {"min", floatArray(lo)}, {"max", floatArray(hi)}},
        {{"bufferView", 1}, {"componentType", kFloat}, {"count", n}, {"type", "VEC3"}},
        {{"bufferView", 2}, {"componentType", kUnsignedByte}, {"normalized", true},
         {"count", n}, {"type", "VEC4"}}};
    nlohmann::json primitive{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"COLOR_0", 2}}},
                             {"material", 0},
                             {"mode", 4}};
    if (!mesh.indices.empty()) {
      gltf["bufferViews"].push_back(view(indices, index_bytes, kElementArrayBuffer));
      gltf["accessors"].push_back({{"bufferView", 3},
                                   {"componentType", wide ? kUnsignedInt : kUnsignedShort},
                                   {"count", mesh.indices.size()},
                                   {"type", "SCALAR"}});
      primitive["indices"] = 3;
    }
    gltf["meshes"] = {{{"name", options.name}, {"primitives", {primitive}}}};
    gltf["materials"] = {{{"name", "vertex colour"},
                          {"pbrMetallicRoughness",
                           {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}},
                            {"metallicFactor", 0.0},
                            {"roughnessFactor", 1.0}}}}};
  }
  gltf["nodes"] = {node};

  LeBytes json;
  const std::string text = gltf.dump();
  json.data.assign(text.begin(), text.end());
  json.pad(' ');

  LeBytes out;
  const std::size_t total = 12 + 8 + json.data.size() + (n > 0 ? 8 + bin.data.size() : 0);
  if (total > std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("glb: the file would exceed 4 GiB");
  out.data.reserve(total);
  out.u32(kGlbMagic);
  out.u32(2);
  out.u32(static_cast<std::uint32_t>(total));
  out.u32(static_cast<std::uint32_t>(json.data.size()));
  out.u32(kChunkJson);
  out.data.insert(out.data.end(), json.data.begin(), json.data.end());
  if (n > 0) {
    out.u32(static_cast<std::uint32_t>(bin.data.size()));
    out.u32(kChunkBin);
    out.data.insert(out.data.end(), bin.data.begin(), bin.data.end());
  }
  return out.data;
}

void writeGlb(const GlbMesh& mesh, const std::filesystem::path& file, const GlbOptions& options) {
  const std::vector<std::uint8_t> bytes = encodeGlb(mesh, options);
  writeFileAtomic(file, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace og
