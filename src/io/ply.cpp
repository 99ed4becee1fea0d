#include "og/io/ply.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <ostream>
#include <set>
#include <stdexcept>
#include <string_view>

#include "og/core/error.hpp"
#include "og/io/file_bytes.hpp"
#include "og/io/atomic_output.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {

enum class PType { I8, U8, I16, U16, I32, U32, I64, U64, F32, F64 };

std::size_t typeSize(PType t) {
  switch (t) {
    case PType::I8:
    case PType::U8:
      return 1;
    case PType::I16:
    case PType::U16:
      return 2;
    case PType::I32:
    case PType::U32:
    case PType::F32:
      return 4;
    case PType::I64:
    case PType::U64:
    case PType::F64:
      return 8;
  }
  return 0;
}
bool isFloat(PType t) { return t == PType::F32 || t == PType::F64; }

bool parseType(std::string_view s, PType& t) {
  static const std::pair<std::string_view, PType> kNames[] = {
      {"char", PType::I8},     {"int8", PType::I8},    {"uchar", PType::U8},
      {"uint8", PType::U8},    {"short", PType::I16},  {"int16", PType::I16},
      {"ushort", PType::U16},  {"uint16", PType::U16}, {"int", PType::I32},
      {"int32", PType::I32},   {"uint", PType::U32},   {"uint32", PType::U32},
      {"int64", PType::I64},   {"uint64", PType::U64}, {"float", PType::F32},
      {"float32", PType::F32}, {"double", PType::F64}, {"float64", PType::F64},
  };
  for (const auto& [name, type] : kNames)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

struct Property {
  std::string name;
  PType type = PType::F32;
  bool is_list = false;
  PType count_type = PType::U8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> props;
};

enum class Body { Ascii, Little, Big };

struct Header {
  Body body = Body::Ascii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;
};

/// One value read from the body: integers exactly, floats as double.
struct Value {
  double f = 0.0;
  std::int64_t i = 0;
};

std::vector<std::string_view> splitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t p = 0;
  while (p < line.size()) {
    while (p < line.size() && (line[p] == ' ' || line[p] == '\t' || line[p] == '\r')) ++p;
    const std::size_t start = p;
    while (p < line.size() && line[p] != ' ' && line[p] != '\t' && line[p] != '\r') ++p;
    if (p > start) words.push_back(line.substr(start, p - start));
  }
  return words;
}

Header parseHeader(std::string_view text, const fs::path& file) {
  const auto fail = [&](const std::string& what) { return InputError(file, what); };
  Header h;
  std::size_t pos = 0;
  bool first = true, have_format = false;
  while (true) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) {
      if (first) throw fail("not a PLY file (bad magic)");
      throw fail("truncated PLY header (no end_header)");
    }
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (first) {
      if (line != "ply") throw fail("not a PLY file (bad magic)");
      first = false;
      continue;
    }
    const std::vector<std::string_view> w = splitWords(line);
    if (w.empty()) continue;
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      if (w.size() < 2) throw fail("bad PLY format line");
      if (w[1] == "ascii")
        h.body = Body::Ascii;
      else if (w[1] == "binary_little_endian")
        h.body = Body::Little;
      else if (w[1] == "binary_big_endian")
        h.body = Body::Big;
      else
        throw fail("unknown PLY format '" + std::string(w[1]) + "'");
      have_format = true;
    } else if (w[0] == "element") {
      if (w.size() != 3) throw fail("bad PLY element line '" + std::string(line) + "'");
      Element e;
      e.name = w[1];
      const auto [ptr, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (ec != std::errc() || ptr != w[2].data() + w[2].size())
        throw fail("bad PLY element count '" + std::string(w[2]) + "'");
      h.elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (h.elements.empty()) throw fail("PLY property before any element");
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        p.is_list = true;
        if (!parseType(w[2], p.count_type) || isFloat(p.count_type) || !parseType(w[3], p.type))
          throw fail("bad PLY list property '" + std::string(line) + "'");
        p.name = w[4];
      } else if (w.size() == 3) {
        if (!parseType(w[1], p.type))
          throw fail("unknown PLY property type '" + std::string(w[1]) + "'");
        p.name = w[2];
      } else {
        throw fail("bad PLY property line '" + std::string(line) + "'");
      }
      h.elements.back().props.push_back(std::move(p));
    } else {
      throw fail("unknown PLY header line '" + std::string(line) + "'");
    }
  }
  if (!have_format) throw fail("PLY header has no format line");
  h.body_offset = pos;
  return h;
}

class BinarySource {
 public:
  BinarySource(const std::byte* begin, const std::byte* end, bool big)
      : p_(begin), end_(end), big_(big) {}

  bool read(PType t, Value& v) {
    const std::size_t n = typeSize(t);
    if (static_cast<std::size_t>(end_ - p_) < n) return false;
    unsigned char b[8];
    std::memcpy(b, p_, n);
    if (big_) std::reverse(b, b + n);
    p_ += n;
    switch (t) {
      case PType::I8:
        v.i = static_cast<std::int8_t>(b[0]);
        break;
      case PType::U8:
        v.i = b[0];
        break;
      case PType::I16:
        v.i = load<std::int16_t>(b);
        break;
      case PType::U16:
        v.i = load<std::uint16_t>(b);
        break;
      case PType::I32:
        v.i = load<std::int32_t>(b);
        break;
      case PType::U32:
        v.i = load<std::uint32_t>(b);
        break;
      case PType::I64:
        v.i = load<std::int64_t>(b);
        break;
      case PType::U64:
        v.i = static_cast<std::int64_t>(load<std::uint64_t>(b));
        break;
      case PType::F32:
        v.f = load<float>(b);
        return true;
      case PType::F64:
        v.f = load<double>(b);
        return true;
    }
    v.f = static_cast<double>(v.i);
    return true;
  }
  bool skip(std::uint64_t bytes) {
    if (static_cast<std::uint64_t>(end_ - p_) < bytes) return false;
    p_ += bytes;
    return true;
  }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  bool atEnd() const { return p_ == end_; }

 private:
  template <class T>
  static T load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  const std::byte* p_;
  const std::byte* end_;
  bool big_;
};

class AsciiSource {
 public:
  AsciiSource(const char* begin, const char* end, const fs::path& file)
      : p_(begin), end_(end), file_(file) {}

  bool read(PType t, Value& v) {
    const std::string_view tok = next();
    if (tok.empty()) return false;
    if (isFloat(t)) {
      const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v.f);
      if (ec == std::errc::result_out_of_range) {
        v.f = std::strtod(std::string(tok).c_str(), nullptr);  // overflow → ±inf, underflow → 0
      } else if (ec != std::errc() || ptr != tok.data() + tok.size()) {
        badNumber(tok);
      }
      return true;
    }
    const auto [ptr, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v.i);
    if (ec != std::errc() || ptr != tok.data() + tok.size()) {
      // Some writers print integers as "3.0".
      double d = 0;
      const auto [p2, ec2] = std::from_chars(tok.data(), tok.data() + tok.size(), d);
      if (ec2 != std::errc() || p2 != tok.data() + tok.size() || d != std::floor(d) ||
          std::abs(d) > 9e18)
        badNumber(tok);
      v.i = static_cast<std::int64_t>(d);
    }
    v.f = static_cast<double>(v.i);
    return true;
  }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  bool atEnd() {
    while (p_ < end_ && isSpace(*p_)) ++p_;
    return p_ == end_;
  }

 private:
  static bool isSpace(char c) {
    return c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '\v';
  }
  std::string_view next() {
    while (p_ < end_ && isSpace(*p_)) ++p_;
    const char* start = p_;
    while (p_ < end_ && !isSpace(*p_)) ++p_;
    return {start, static_cast<std::size_t>(p_ - start)};
  }
  [[noreturn]] void badNumber(std::string_view tok) const {
    throw InputError(file_, "bad number '" + std::string(tok.substr(0, 40)) + "' in PLY body");
  }
  const char* p_;
  const char* end_;
  const fs::path& file_;
};

enum class Role { Skip, X, Y, Z, NX, NY, NZ, R, G, B, Label };

std::uint8_t toColor(PType t, const Value& v) {
  double c = 0;
  if (isFloat(t))
    c = v.f * 255.0;  // float colours are in [0, 1]
  else if (typeSize(t) == 2)
    c = static_cast<double>(v.i) / 257.0;
  else
    c = static_cast<double>(v.i);
  if (!(c > 0)) return 0;
  if (c >= 255) return 255;
  return static_cast<std::uint8_t>(std::lround(c));
}

template <class Source>
void readBody(Source& src, const Header& h, const fs::path& file, PlyMesh& mesh) {
  const auto truncated = [&](const Element& e, std::uint64_t i) {
    return InputError(file, "truncated PLY body: element '" + e.name + "' " + std::to_string(i) +
                                " of " + std::to_string(e.count));
  };
  std::uint64_t vertex_count = 0;
  for (const Element& e : h.elements)
    if (e.name == "vertex") vertex_count = e.count;

  for (const Element& e : h.elements) {
    // An element without properties has no data, whatever its count (no loop over 10^18 items).
    if (e.props.empty() && e.name != "vertex") continue;
    // Cheapest possible size of one item, to reject absurd counts before allocating.
    std::uint64_t min_item = 0;
    for (const Property& p : e.props) min_item += typeSize(p.is_list ? p.count_type : p.type);
    if constexpr (std::is_same_v<Source, BinarySource>) {
      if (min_item > 0 && e.count > src.remaining() / min_item)
        throw truncated(e, src.remaining() / min_item);
    } else {
      if (!e.props.empty() && e.count > src.remaining()) throw truncated(e, 0);
    }

    if (e.name == "vertex") {
      std::vector<Role> roles;
      std::vector<std::size_t> label_slot;
      std::vector<std::vector<std::int64_t>*> labels;
      bool xyz[3] = {false, false, false}, has_color = false, has_normal = false;
      for (const Property& p : e.props) {
        Role r = Role::Skip;
        const std::string& n = p.name;
        if (!p.is_list) {
          if (n == "x")
            r = Role::X, xyz[0] = true;
          else if (n == "y")
            r = Role::Y, xyz[1] = true;
          else if (n == "z")
            r = Role::Z, xyz[2] = true;
          else if (n == "nx")
            r = Role::NX;
          else if (n == "ny")
            r = Role::NY;
          else if (n == "nz")
            r = Role::NZ;
          else if (n == "red" || n == "diffuse_red" || n == "r")
            r = Role::R;
          else if (n == "green" || n == "diffuse_green" || n == "g")
            r = Role::G;
          else if (n == "blue" || n == "diffuse_blue" || n == "b")
            r = Role::B;
          else if (n == "alpha" || n == "diffuse_alpha" || n == "a")
            r = Role::Skip;
          else if (!isFloat(p.type))
            r = Role::Label;
        }
        if (r == Role::R || r == Role::G || r == Role::B) has_color = true;
        if (r == Role::NX || r == Role::NY || r == Role::NZ) has_normal = true;
        label_slot.push_back(labels.size());
        if (r == Role::Label) {
          auto& vec = mesh.vertex_labels[n];
          vec.reserve(e.count);
          labels.push_back(&vec);
        }
        roles.push_back(r);
      }
      if (!xyz[0] || !xyz[1] || !xyz[2])
        throw InputError(file, "PLY vertex element lacks x, y or z");
      PointCloud& cloud = mesh.cloud;
      cloud.positions.resize(e.count, Eigen::Vector3f::Zero());
      if (has_color) cloud.colors.resize(e.count);
      if (has_normal) cloud.normals.resize(e.count, Eigen::Vector3f::Zero());
      Value v;
      for (std::uint64_t i = 0; i < e.count; ++i) {
        for (std::size_t k = 0; k < e.props.size(); ++k) {
          const Property& p = e.props[k];
          if (p.is_list) {
            if (!src.read(p.count_type, v)) throw truncated(e, i);
            if (v.i < 0)
              throw InputError(file, "negative list length in PLY element '" + e.name + "'");
            for (std::int64_t j = 0; j < v.i; ++j) {
              Value item;
              if (!src.read(p.type, item)) throw truncated(e, i);
            }
            continue;
          }
          if (!src.read(p.type, v)) throw truncated(e, i);
          switch (roles[k]) {
            case Role::X:
              cloud.positions[i].x() = static_cast<float>(v.f);
              break;
            case Role::Y:
              cloud.positions[i].y() = static_cast<float>(v.f);
              break;
            case Role::Z:
              cloud.positions[i].z() = static_cast<float>(v.f);
              break;
            case Role::NX:
              cloud.normals[i].x() = static_cast<float>(v.f);
              break;
            case Role::NY:
              cloud.normals[i].y() = static_cast<float>(v.f);
              break;
            case Role::NZ:
              cloud.normals[i].z() = static_cast<float>(v.f);
              break;
            case Role::R:
              cloud.colors[i].r = toColor(p.type, v);
              break;
            case Role::G:
              cloud.colors[i].g = toColor(p.type, v);
              break;
            case Role::B:
              cloud.colors[i].b = toColor(p.type, v);
              break;
            case Role::Label:
              labels[label_slot[k]]->push_back(v.i);
              break;
            case Role::Skip:
              break;
          }
        }
      }
      continue;
    }

    const bool is_face = e.name == "face";
    std::size_t index_prop = e.props.size();
    if (is_face)
      for (std::size_t k = 0; k < e.props.size(); ++k)
        if (e.props[k].is_list &&
            (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index")) {
          index_prop = k;
          break;
        }
    if (index_prop < e.props.size() && isFloat(e.props[index_prop].type))
      throw InputError(file, "PLY face indices are not integers");
    if (index_prop < e.props.size()) mesh.faces.reserve(mesh.faces.size() + e.count);
    std::vector<std::uint32_t> poly;
    Value v;
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (!p.is_list) {
          if constexpr (std::is_same_v<Source, BinarySource>) {
            if (!src.skip(typeSize(p.type))) throw truncated(e, i);
          } else {
            if (!src.read(p.type, v)) throw truncated(e, i);
          }
          continue;
        }
        if (!src.read(p.count_type, v)) throw truncated(e, i);
        if (v.i < 0) throw InputError(file, "negative list length in PLY element '" + e.name + "'");
        const auto len = static_cast<std::uint64_t>(v.i);
        if (k != index_prop) {
          if constexpr (std::is_same_v<Source, BinarySource>) {
            if (len > std::numeric_limits<std::uint64_t>::max() / 8 ||
                !src.skip(len * typeSize(p.type)))
              throw truncated(e, i);
          } else {
            for (std::uint64_t j = 0; j < len; ++j)
              if (!src.read(p.type, v)) throw truncated(e, i);
          }
          continue;
        }
        if (len > src.remaining()) throw truncated(e, i);
        poly.clear();
        for (std::uint64_t j = 0; j < len; ++j) {
          if (!src.read(p.type, v)) throw truncated(e, i);
          if (v.i < 0 || static_cast<std::uint64_t>(v.i) >= vertex_count)
            throw InputError(file, "PLY face " + std::to_string(i) + " refers to vertex " +
                                       std::to_string(v.i) + " of " + std::to_string(vertex_count));
          poly.push_back(static_cast<std::uint32_t>(v.i));
        }
        for (std::size_t j = 1; j + 1 < poly.size(); ++j)
          mesh.faces.push_back({poly[0], poly[j], poly[j + 1]});
      }
    }
  }
  if (!src.atEnd())
    throw InputError(file, "PLY body has more data than the header declares (" +
                               std::to_string(src.remaining()) + " bytes left)");
}

}  // namespace

PlyMesh readPly(const fs::path& file) {
  std::vector<std::byte> bytes = readFileBytes<std::byte>(file);

  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  const Header h = parseHeader(text, file);
  bool have_vertex = false;
  for (const Element& e : h.elements) have_vertex |= e.name == "vertex";
  if (!have_vertex) throw InputError(file, "PLY file has no vertex element");
  for (const Element& e : h.elements)
    if (e.name == "vertex" && e.count > std::numeric_limits<std::uint32_t>::max())
      throw InputError(file, "PLY vertex count too large");

  PlyMesh mesh;
  if (h.body == Body::Ascii) {
    AsciiSource src(text.data() + h.body_offset, text.data() + text.size(), file);
    readBody(src, h, file, mesh);
  } else {
    BinarySource src(bytes.data() + h.body_offset, bytes.data() + bytes.size(),
                     h.body == Body::Big);
    readBody(src, h, file, mesh);
  }
  return mesh;
}

namespace {

bool validName(const std::string& s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return c > ' ' && c < 127; });
}

void appendLE(std::string& out, const void* p, std::size_t n) {
  out.append(static_cast<const char*>(p), n);
}

}  // namespace

void writePly(const fs::path& file, const PlyMesh& mesh, PlyFormat format) {
  const PointCloud& c = mesh.cloud;
  const std::size_t n = c.size();
  if (!c.colors.empty() && c.colors.size() != n)
    throw std::invalid_argument("writePly: colours do not match positions");
  if (!c.normals.empty() && c.normals.size() != n)
    throw std::invalid_argument("writePly: normals do not match positions");
  static const std::set<std::string> kReserved = {"x",
                                                  "y",
                                                  "z",
                                                  "nx",
                                                  "ny",
                                                  "nz",
                                                  "red",
                                                  "green",
                                                  "blue",
                                                  "r",
                                                  "g",
                                                  "b",
                                                  "alpha",
                                                  "a",
                                                  "diffuse_red",
                                                  "diffuse_green",
                                                  "diffuse_blue",
                                                  "diffuse_alpha"};
  for (const auto& [name, values] : mesh.vertex_labels) {
    if (!validName(name) || kReserved.count(name))
      throw std::invalid_argument("writePly: bad label name '" + name + "'");
    if (values.size() != n)
      throw std::invalid_argument("writePly: label '" + name + "' does not match positions");
    for (std::int64_t v : values)
      if (v < std::numeric_limits<std::int32_t>::min() ||
          v > std::numeric_limits<std::int32_t>::max())
        throw std::invalid_argument("writePly: label '" + name + "' value does not fit int32");
  }
  for (const auto& f : mesh.faces)
    for (std::uint32_t idx : f)
      if (idx >= n) throw std::invalid_argument("writePly: face refers to a missing vertex");

  const bool ascii = format == PlyFormat::Ascii;
  std::string out;
  out += "ply\n";
  out += ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
  out += "comment octree-graph\n";
  out += "element vertex " + std::to_string(n) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (c.hasNormals()) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (c.hasColors()) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto& kv : mesh.vertex_labels) out += "property int " + kv.first + "\n";
  if (!mesh.faces.empty()) {
    out += "element face " + std::to_string(mesh.faces.size()) + "\n";
    out += "property list uchar int vertex_indices\n";
  }
  out += "end_header\n";

  std::vector<const std::vector<std::int64_t>*> labels;
  for (const auto& kv : mesh.vertex_labels) labels.push_back(&kv.second);

  if (ascii) {
    fmt::memory_buffer buf;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f& p = c.positions[i];
      fmt::format_to(std::back_inserter(buf), "{} {} {}", p.x(), p.y(), p.z());
      if (c.hasNormals())
        fmt::format_to(std::back_inserter(buf), " {} {} {}", c.normals[i].x(), c.normals[i].y(),
                       c.normals[i].z());
      if (c.hasColors())
        fmt::format_to(std::back_inserter(buf), " {} {} {}", c.colors[i].r, c.colors[i].g,
                       c.colors[i].b);
      for (const auto* l : labels) fmt::format_to(std::back_inserter(buf), " {}", (*l)[i]);
      buf.push_back('\n');
    }
    for (const auto& f : mesh.faces)
      fmt::format_to(std::back_inserter(buf), "3 {} {} {}\n", f[0], f[1], f[2]);
    out.append(buf.data(), buf.size());
  } else {
    const std::size_t stride =
        12 + (c.hasNormals() ? 12 : 0) + (c.hasColors() ? 3 : 0) + 4 * labels.size();
    out.reserve(out.size() + stride * n + 13 * mesh.faces.size());
    for (std::size_t i = 0; i < n; ++i) {
      appendLE(out, c.positions[i].data(), 12);
      if (c.hasNormals()) appendLE(out, c.normals[i].data(), 12);
      if (c.hasColors()) {
        const unsigned char rgb[3] = {c.colors[i].r, c.colors[i].g, c.colors[i].b};
        appendLE(out, rgb, 3);
      }
      for (const auto* l : labels) {
        const auto v = static_cast<std::int32_t>((*l)[i]);
        appendLE(out, &v, 4);
      }
    }
    for (const auto& f : mesh.faces) {
      out += '\3';
      const std::int32_t idx[3] = {static_cast<std::int32_t>(f[0]), static_cast<std::int32_t>(f[1]),
                                   static_cast<std::int32_t>(f[2])};
      appendLE(out, idx, 12);
    }
  }
  writeFileAtomic(file, [&](std::ostream& os) {
    os.write(out.data(), static_cast<std::streamsize>(out.size()));
  });
}

}  // namespace og
