#include "og/graph/ogx.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <stdexcept>

#include "og/core/error.hpp"
#include "og/io/file_bytes.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/npy.hpp"
#include "og/octree/codec.hpp"

namespace og {

namespace {

constexpr std::uint8_t kOgxMagic[8] = {0x89, 'O', 'G', 'X', '\r', '\n', 0x1A, '\n'};
constexpr std::uint32_t kFlagFloat16 = 1u;
constexpr std::size_t kNodeFixedBytes = 60;  // record + the three length fields
constexpr std::size_t kEdgeBytes = 32;

class Writer {
 public:
  std::vector<std::uint8_t> out;
  std::size_t size() const { return out.size(); }
  void u16(std::uint16_t v) {
    for (int i = 0; i < 2; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void vec3(const Eigen::Vector3f& v) {
    for (int a = 0; a < 3; ++a) f32(v[a]);
  }
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    out.insert(out.end(), b, b + n);
  }
  void length(std::size_t n, const char* what) {
    if (n > 0xFFFFFFFFu) throw std::invalid_argument(std::string("ogx: ") + what + " too long");
    u32(static_cast<std::uint32_t>(n));
  }
};

class Reader {
 public:
  Reader(std::span<const std::uint8_t> bytes, std::size_t pos, const std::filesystem::path& name)
      : bytes_(bytes), pos_(pos), name_(name) {}
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return bytes_.size() - pos_; }
  const std::uint8_t* take(std::size_t n, const std::string& what) {
    if (left() < n)
      throw InputError(name_, "corrupt: " + what + " runs past the end of the payload (byte " +
                                  std::to_string(pos_) + ")");
    const std::uint8_t* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::uint16_t u16(const std::string& what) {
    const auto* p = take(2, what);
    return static_cast<std::uint16_t>(p[0] | p[1] << 8);
  }
  std::uint32_t u32(const std::string& what) {
    const auto* p = take(4, what);
    return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
           std::uint32_t(p[3]) << 24;
  }
  std::uint64_t u64(const std::string& what) {
    const std::uint64_t lo = u32(what);
    return lo | std::uint64_t(u32(what)) << 32;
  }
  float f32(const std::string& what) { return std::bit_cast<float>(u32(what)); }
  double f64(const std::string& what) { return std::bit_cast<double>(u64(what)); }
  Eigen::Vector3f vec3(const std::string& what) {
    Eigen::Vector3f v;
    for (int a = 0; a < 3; ++a) v[a] = f32(what);
    return v;
  }
  std::string string(const std::string& what) {
    const std::uint32_t n = u32(what + " length");
    const auto* p = take(n, what);
    return std::string(reinterpret_cast<const char*>(p), n);
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_;
  const std::filesystem::path& name_;
};

std::uint32_t crc(std::span<const std::uint8_t> bytes) {
  uLong c = crc32(0L, Z_NULL, 0);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const auto n = static_cast<uInt>(std::min<std::size_t>(bytes.size() - done, 1u << 30));
    c = crc32(c, bytes.data() + done, n);
    done += n;
  }
  return static_cast<std::uint32_t>(c);
}

void checkWritable(const OctreeGraph& g) {
  const std::size_t dv = g.visualDim(), dc = g.captionDim();
  for (std::size_t i = 0; i < g.nodes.size(); ++i)
    if (g.nodes[i].visual_feature.size() != dv || g.nodes[i].caption_feature.size() != dc)
      throw std::invalid_argument("ogx: node " + std::to_string(i) +
                                  " has feature dimensions different from node 0's");
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const GraphEdge& edge = g.edges[e];
    if (edge.i >= edge.j || edge.j >= g.nodes.size())
      throw std::invalid_argument("ogx: edge " + std::to_string(e) + " is not (i < j < nodes)");
    if (e > 0 && std::pair(g.edges[e - 1].i, g.edges[e - 1].j) >= std::pair(edge.i, edge.j))
      throw std::invalid_argument("ogx: edges must be sorted by (i, j) without duplicates");
  }
}

// Serialises and, when `storage` is given, counts bytes per part.
/// The floor layer section (version 2): u32 byte count (0 = none), then f64 origin x, origin y,
/// resolution, floor z, u32 width, height, run count, and runs of (u8 state, u32 length).
void writeFloorLayer(Writer& w, const std::optional<FloorLayer>& layer) {
  if (!layer) {
    w.u32(0);
    return;
  }
  Writer body;
  body.f64(layer->origin.x());
  body.f64(layer->origin.y());
  body.f64(layer->resolution);
  body.f64(layer->floor_z);
  body.length(static_cast<std::size_t>(layer->width), "floor layer width");
  body.length(static_cast<std::size_t>(layer->height), "floor layer height");
  Writer runs;
  std::size_t count = 0;
  for (std::size_t i = 0; i < layer->cells.size();) {
    std::size_t j = i;
    while (j < layer->cells.size() && layer->cells[j] == layer->cells[i]) ++j;
    runs.out.push_back(static_cast<std::uint8_t>(layer->cells[i]));
    runs.length(j - i, "floor layer run");
    ++count;
    i = j;
  }
  body.length(count, "floor layer runs");
  body.bytes(runs.out.data(), runs.size());
  w.length(body.size(), "floor layer");
  w.bytes(body.out.data(), body.size());
}

FloorLayer readFloorLayer(Reader& r, std::uint32_t bytes, const std::filesystem::path& name) {
  const std::size_t end = r.pos() + bytes;
  FloorLayer layer;
  layer.origin.x() = r.f64("floor layer");
  layer.origin.y() = r.f64("floor layer");
  layer.resolution = r.f64("floor layer");
  layer.floor_z = r.f64("floor layer");
  const std::uint32_t width = r.u32("floor layer"), height = r.u32("floor layer");
  const std::uint32_t runs = r.u32("floor layer");
  if (!layer.origin.allFinite() || !std::isfinite(layer.floor_z) ||
      !(layer.resolution > 0 && std::isfinite(layer.resolution)))
    throw InputError(name, "corrupt: the floor layer's origin, resolution or height is not finite");
  const std::uint64_t cells = std::uint64_t(width) * height;
  if (cells > 50'000'000u || std::uint64_t(runs) * 5 > r.left() || runs > cells)
    throw InputError(name, "corrupt: floor layer of " + std::to_string(width) + " x " +
                               std::to_string(height) + " cells in " + std::to_string(runs) +
                               " runs does not fit the file");
  layer.width = static_cast<int>(width);
  layer.height = static_cast<int>(height);
  layer.cells.reserve(cells);
  for (std::uint32_t k = 0; k < runs; ++k) {
    const std::uint8_t state = *r.take(1, "floor layer run");
    const std::uint32_t length = r.u32("floor layer run");
    if (state > static_cast<std::uint8_t>(FloorCell::Occupied) || length == 0 ||
        layer.cells.size() + length > cells)
      throw InputError(name, "corrupt: floor layer run " + std::to_string(k) + " (state " +
                                 std::to_string(state) + ", length " + std::to_string(length) +
                                 ")");
    layer.cells.insert(layer.cells.end(), length, static_cast<FloorCell>(state));
  }
  if (layer.cells.size() != cells || r.pos() != end)
    throw InputError(name, "corrupt: the floor layer's runs do not cover its " +
                               std::to_string(cells) + " cells");
  return layer;
}

/// The volume layer section (version 3): u32 byte count (0 = none), then f64 origin x, y, z,
/// resolution, u32 nx, ny, nz, u32 flags (bit 0: carved), the occupied voxels as bits (least
/// significant first, padded to a byte) and, when carved, the observed-free voxels the same way.
void writeVolumeLayer(Writer& w, const std::optional<VolumeLayer>& layer) {
  if (!layer) {
    w.u32(0);
    return;
  }
  if (layer->occupied.size() != static_cast<std::size_t>(layer->size.cast<std::int64_t>().prod()) ||
      layer->size.minCoeff() < 1)
    throw std::invalid_argument("ogx: the volume layer's voxels do not match its size");
  Writer body;
  body.f64(layer->origin.x());
  body.f64(layer->origin.y());
  body.f64(layer->origin.z());
  body.f64(layer->resolution);
  for (int k = 0; k < 3; ++k) body.length(static_cast<std::size_t>(layer->size[k]), "volume layer size");
  if (layer->carved() && layer->observed_free.size() != layer->occupied.size())
    throw std::invalid_argument("ogx: the volume layer's free voxels do not match its size");
  body.u32(layer->carved() ? 1u : 0u);
  auto pack = [&](const std::vector<std::uint8_t>& voxels) {
    std::vector<std::uint8_t> bits((voxels.size() + 7) / 8, 0);
    for (std::size_t i = 0; i < voxels.size(); ++i)
      if (voxels[i]) bits[i / 8] = static_cast<std::uint8_t>(bits[i / 8] | (1u << (i % 8)));
    body.bytes(bits.data(), bits.size());
  };
  pack(layer->occupied);
  if (layer->carved()) pack(layer->observed_free);
  w.length(body.size(), "volume layer");
  w.bytes(body.out.data(), body.size());
}

VolumeLayer readVolumeLayer(Reader& r, std::uint32_t bytes, const std::filesystem::path& name) {
  const std::size_t end = r.pos() + bytes;
  VolumeLayer layer;
  for (int k = 0; k < 3; ++k) layer.origin[k] = r.f64("volume layer");
  layer.resolution = r.f64("volume layer");
  std::uint64_t voxels = 1;
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t n = r.u32("volume layer");
    if (n == 0 || n > 100'000)
      throw InputError(name, "corrupt: volume layer dimension " + std::to_string(n));
    layer.size[k] = static_cast<int>(n);
    voxels *= n;
  }
  if (!layer.origin.allFinite() || !(layer.resolution > 0 && std::isfinite(layer.resolution)))
    throw InputError(name, "corrupt: the volume layer's origin or resolution is not finite");
  const std::uint32_t flags = r.u32("volume layer");
  if (flags > 1u) throw InputError(name, "corrupt: the volume layer has unknown flags");
  const bool carved = flags & 1u;
  const std::uint64_t packed = (voxels + 7) / 8;
  if (voxels > 100'000'000u || r.pos() + packed * (carved ? 2 : 1) != end)
    throw InputError(name, "corrupt: volume layer of " + std::to_string(layer.size.x()) + " x " +
                               std::to_string(layer.size.y()) + " x " + std::to_string(layer.size.z()) +
                               " voxels does not fit its " + std::to_string(bytes) + " bytes");
  auto unpack = [&](std::vector<std::uint8_t>& out) {
    const std::uint8_t* bits = r.take(static_cast<std::size_t>(packed), "volume layer");
    out.resize(static_cast<std::size_t>(voxels));
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = (bits[i / 8] >> (i % 8)) & 1u;
    if (voxels % 8 != 0 && (bits[packed - 1] >> (voxels % 8)) != 0)
      throw InputError(name, "corrupt: the volume layer's padding bits are set");
  };
  unpack(layer.occupied);
  if (carved) {
    unpack(layer.observed_free);
    for (std::size_t i = 0; i < layer.occupied.size(); ++i)
      if (layer.occupied[i] && layer.observed_free[i])
        throw InputError(name, "corrupt: a volume layer voxel is both occupied and free");
  }
  return layer;
}

std::vector<std::uint8_t> write(const OctreeGraph& g, const OgxOptions& options,
                                OgxStorage* storage) {
  checkWritable(g);
  OgxStorage s;
  Writer w;
  w.out.resize(kOgxHeaderBytes, 0);
  s.header = kOgxHeaderBytes;
  std::size_t mark = w.size();
  w.length(g.metadata.size(), "metadata");
  w.bytes(g.metadata.data(), g.metadata.size());
  s.metadata = w.size() - mark;
  std::vector<std::uint8_t> tree;
  auto features = [&](const std::vector<float>& f, std::size_t& part) {
    const std::size_t start = w.size();
    for (float x : f) {
      if (options.float16_features) {
        w.u16(floatToHalf(x));
      } else {
        w.f32(x);
      }
    }
    part += w.size() - start;
  };
  for (const GraphNode& n : g.nodes) {
    mark = w.size();
    w.u32(n.id);
    w.u32(n.vertex_count);
    w.f32(n.confidence);
    w.vec3(n.centre);
    w.vec3(n.bbox.min());
    w.vec3(n.bbox.max());
    w.length(n.label.size(), "label");
    w.length(n.caption.size(), "caption");
    tree.clear();
    encodeOctree(n.octree, tree);
    w.length(tree.size(), "octree");
    s.node_records += w.size() - mark;
    mark = w.size();
    w.bytes(n.label.data(), n.label.size());
    w.bytes(n.caption.data(), n.caption.size());
    s.text += w.size() - mark;
    mark = w.size();
    w.bytes(tree.data(), tree.size());
    s.octrees += w.size() - mark;
    features(n.visual_feature, s.visual_features);
    features(n.caption_feature, s.caption_features);
  }
  mark = w.size();
  for (const GraphEdge& e : g.edges) {
    w.u32(e.i);
    w.u32(e.j);
    w.f32(e.distance);
    w.vec3(e.vector);
    w.f32(e.surface_distance);
    w.u16(e.relation.bits());
    w.u16(0);
  }
  s.edges = w.size() - mark;
  mark = w.size();
  writeFloorLayer(w, g.floor_layer);
  s.floor_layer = w.size() - mark;
  mark = w.size();
  writeVolumeLayer(w, g.volume_layer);
  s.volume_layer = w.size() - mark;

  // Header.
  Writer h;
  h.bytes(kOgxMagic, sizeof kOgxMagic);
  h.u32(kOgxVersion);
  h.u32(static_cast<std::uint32_t>(kOgxHeaderBytes));
  h.u32(options.float16_features ? kFlagFloat16 : 0u);
  h.length(g.nodes.size(), "node count");
  h.length(g.edges.size(), "edge count");
  h.length(g.visualDim(), "visual dimension");
  h.length(g.captionDim(), "caption dimension");
  const Box3f bounds = g.nodes.empty() ? Box3f(Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero())
                                       : g.bounds();
  h.vec3(bounds.min());
  h.vec3(bounds.max());
  const std::span<const std::uint8_t> payload(w.out.data() + kOgxHeaderBytes,
                                              w.size() - kOgxHeaderBytes);
  h.u64(payload.size());
  h.u32(crc(payload));
  std::copy(h.out.begin(), h.out.end(), w.out.begin());
  if (storage) *storage = s;
  return std::move(w.out);
}

}  // namespace

nlohmann::json OgxStorage::toJson() const {
  return {{"header", header},
          {"metadata", metadata},
          {"node_records", node_records},
          {"text", text},
          {"octrees", octrees},
          {"visual_features", visual_features},
          {"caption_features", caption_features},
          {"edges", edges},
          {"floor_layer", floor_layer},
          {"volume_layer", volume_layer},
          {"total", total()}};
}

std::vector<std::uint8_t> serializeOgx(const OctreeGraph& graph, const OgxOptions& options) {
  return write(graph, options, nullptr);
}

OgxStorage ogxStorage(const OctreeGraph& graph, const OgxOptions& options) {
  OgxStorage s;
  write(graph, options, &s);
  return s;
}

OctreeGraph parseOgx(std::span<const std::uint8_t> bytes, const std::filesystem::path& name) {
  const auto head = bytes.first(std::min(bytes.size(), sizeof kOgxMagic));
  const bool magic_ok = std::equal(head.begin(), head.end(), kOgxMagic);
  if (!magic_ok) throw InputError(name, "not an Octree-Graph .ogx file (wrong magic bytes)");
  if (bytes.size() < kOgxHeaderBytes)
    throw InputError(name, "truncated: " + std::to_string(bytes.size()) +
                               " bytes, the .ogx header alone is " +
                               std::to_string(kOgxHeaderBytes));
  Reader h(bytes, sizeof kOgxMagic, name);
  const std::uint32_t version = h.u32("version");
  if (version == 0) throw InputError(name, "corrupt: format version 0");
  if (version > kOgxVersion)
    throw InputError(name, "written by a newer octree-graph (.ogx format version " +
                               std::to_string(version) + "; this build reads up to version " +
                               std::to_string(kOgxVersion) + ")");
  const std::uint32_t header_size = h.u32("header size");
  if (header_size != kOgxHeaderBytes)
    throw InputError(name, "corrupt: header size " + std::to_string(header_size) + ", expected " +
                               std::to_string(kOgxHeaderBytes));
  const std::uint32_t flags = h.u32("flags");
  const std::uint32_t node_count = h.u32("node count"), edge_count = h.u32("edge count");
  const std::uint32_t dv = h.u32("visual dimension"), dc = h.u32("caption dimension");
  h.vec3("bounds");
  h.vec3("bounds");
  const std::uint64_t payload_size = h.u64("payload size");
  const std::uint32_t payload_crc = h.u32("checksum");
  const std::size_t present = bytes.size() - kOgxHeaderBytes;
  if (present < payload_size)
    throw InputError(name, "truncated: the header declares " + std::to_string(payload_size) +
                               " payload bytes but only " + std::to_string(present) +
                               " are present");
  if (present > payload_size)
    throw InputError(name, "corrupt: " + std::to_string(present - payload_size) +
                               " unexpected bytes after the payload");
  const auto payload = bytes.subspan(kOgxHeaderBytes);
  if (crc(payload) != payload_crc)
    throw InputError(name, "checksum mismatch: the file is corrupted");
  if (flags & ~kFlagFloat16)
    throw InputError(name, "corrupt: unknown flags " + std::to_string(flags));
  const bool half = flags & kFlagFloat16;
  const std::size_t feature_bytes = (std::size_t(dv) + dc) * (half ? 2 : 4);
  if (std::size_t(node_count) * (kNodeFixedBytes + feature_bytes) > payload_size ||
      std::size_t(edge_count) * kEdgeBytes > payload_size)
    throw InputError(name, "corrupt: node or edge count larger than the payload");

  OctreeGraph g;
  Reader r(bytes, kOgxHeaderBytes, name);
  g.metadata = r.string("metadata");
  g.nodes.resize(node_count);
  std::set<std::uint32_t> ids;
  auto features = [&](std::vector<float>& f, std::uint32_t dim, const std::string& what) {
    const std::uint8_t* p = r.take(std::size_t(dim) * (half ? 2 : 4), what);
    f.resize(dim);
    for (std::uint32_t k = 0; k < dim; ++k) {
      if (half) {
        f[k] = halfToFloat(static_cast<std::uint16_t>(p[2 * k] | p[2 * k + 1] << 8));
      } else {
        std::uint32_t bits;
        std::memcpy(&bits, p + 4 * k, 4);
        f[k] = std::bit_cast<float>(bits);
      }
    }
  };
  for (std::uint32_t i = 0; i < node_count; ++i) {
    const std::string what = "node " + std::to_string(i);
    GraphNode& n = g.nodes[i];
    n.id = r.u32(what);
    if (!ids.insert(n.id).second)
      throw InputError(name, "corrupt: " + what + " repeats id " + std::to_string(n.id));
    n.vertex_count = r.u32(what);
    n.confidence = r.f32(what);
    n.centre = r.vec3(what);
    const Eigen::Vector3f lo = r.vec3(what), hi = r.vec3(what);
    n.bbox = Box3f(lo, hi);
    const std::uint32_t label_len = r.u32(what), caption_len = r.u32(what);
    const std::uint32_t tree_len = r.u32(what);
    const auto* label = r.take(label_len, what + " label");
    n.label.assign(reinterpret_cast<const char*>(label), label_len);
    const auto* caption = r.take(caption_len, what + " caption");
    n.caption.assign(reinterpret_cast<const char*>(caption), caption_len);
    const auto* tree = r.take(tree_len, what + " octree");
    try {
      std::size_t used = 0;
      n.octree = decodeOctree({tree, tree_len}, &used);
      if (used != tree_len) throw std::invalid_argument("octree length mismatch");
    } catch (const std::invalid_argument& e) {
      throw InputError(name, "corrupt: " + what + ": " + e.what());
    }
    features(n.visual_feature, dv, what + " visual feature");
    features(n.caption_feature, dc, what + " caption feature");
  }
  g.edges.resize(edge_count);
  for (std::uint32_t k = 0; k < edge_count; ++k) {
    const std::string what = "edge " + std::to_string(k);
    GraphEdge& e = g.edges[k];
    e.i = r.u32(what);
    e.j = r.u32(what);
    e.distance = r.f32(what);
    e.vector = r.vec3(what);
    e.surface_distance = r.f32(what);
    const std::uint16_t bits = r.u16(what), reserved = r.u16(what);
    if (e.i >= e.j || e.j >= node_count)
      throw InputError(name, "corrupt: " + what + " joins nodes " + std::to_string(e.i) + " and " +
                                 std::to_string(e.j) + " (need i < j < " +
                                 std::to_string(node_count) + ")");
    if (k > 0 && std::pair(g.edges[k - 1].i, g.edges[k - 1].j) >= std::pair(e.i, e.j))
      throw InputError(name, "corrupt: edges are not sorted by (i, j)");
    if ((bits & ~kRelationBitsMask) || reserved != 0)
      throw InputError(name, "corrupt: " + what + " has unknown relation bits");
    e.relation = RelationSet(bits);
  }
  if (version >= 2) {
    const std::uint32_t layer_bytes = r.u32("floor layer");
    if (layer_bytes > r.left())
      throw InputError(name, "corrupt: the floor layer declares " + std::to_string(layer_bytes) +
                                 " bytes but " + std::to_string(r.left()) + " are left");
    if (layer_bytes > 0) g.floor_layer = readFloorLayer(r, layer_bytes, name);
  }
  if (version >= 3) {
    const std::uint32_t layer_bytes = r.u32("volume layer");
    if (layer_bytes > r.left())
      throw InputError(name, "corrupt: the volume layer declares " + std::to_string(layer_bytes) +
                                 " bytes but " + std::to_string(r.left()) + " are left");
    if (layer_bytes > 0) g.volume_layer = readVolumeLayer(r, layer_bytes, name);
  }
  if (r.left() != 0)
    throw InputError(name, "corrupt: " + std::to_string(r.left()) +
                               " bytes left after the last edge");
  return g;
}

void saveOgx(const OctreeGraph& graph, const std::filesystem::path& file,
             const OgxOptions& options) {
  const auto bytes = serializeOgx(graph, options);
  writeFileAtomic(file, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  });
}

OctreeGraph loadOgx(const std::filesystem::path& file) {
  const std::vector<std::uint8_t> bytes = readFileBytes<std::uint8_t>(file);
  return parseOgx(bytes, file);
}

void OctreeGraph::save(const std::filesystem::path& file) const { saveOgx(*this, file); }

OctreeGraph OctreeGraph::load(const std::filesystem::path& file) { return loadOgx(file); }

}  // namespace og
