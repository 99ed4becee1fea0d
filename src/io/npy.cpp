#include "og/io/npy.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <type_traits>

#include "og/core/error.hpp"
#include "og/io/file_bytes.hpp"
#include "og/io/atomic_output.hpp"

namespace fs = std::filesystem;

namespace og {

static_assert(std::endian::native == std::endian::little, "og assumes a little-endian host");

// ---------------------------------------------------------------------------------------------
// float16

float halfToFloat(std::uint16_t h) {
  const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
  const std::uint32_t exp = (h >> 10) & 0x1fu;
  std::uint32_t mant = h & 0x3ffu;
  std::uint32_t bits = 0;
  if (exp == 0x1f) {
    bits = sign | 0x7f800000u | (mant << 13);  // inf, nan (payload kept)
  } else if (exp != 0) {
    bits = sign | ((exp + 112u) << 23) | (mant << 13);
  } else if (mant == 0) {
    bits = sign;
  } else {
    // Subnormal half: normalise into a float.
    std::uint32_t e = 113;  // exponent of 2^-14 in float bias, minus one per shift below
    while ((mant & 0x400u) == 0) {
      mant <<= 1;
      --e;
    }
    bits = sign | (e << 23) | ((mant & 0x3ffu) << 13);
  }
  return std::bit_cast<float>(bits);
}

std::uint16_t floatToHalf(float f) {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(f);
  const auto sign = static_cast<std::uint16_t>((x >> 16) & 0x8000u);
  const std::uint32_t a = x & 0x7fffffffu;
  if (a >= 0x7f800000u) {  // inf or nan
    if (a == 0x7f800000u) return sign | 0x7c00u;
    const std::uint32_t payload = (a >> 13) & 0x3ffu;
    return static_cast<std::uint16_t>(sign | 0x7c00u | 0x200u | payload);  // quiet nan
  }
  if (a >= 0x477ff000u) return sign | 0x7c00u;  // >= 65520 rounds to infinity
  if (a >= 0x38800000u) {                       // normal half
    std::uint32_t h = (a >> 13) - (112u << 10);
    const std::uint32_t rem = a & 0x1fffu;
    if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) ++h;
    return static_cast<std::uint16_t>(sign | h);
  }
  // Subnormal half (or zero): value in units of 2^-24, rounded to nearest even.
  const std::uint32_t e = a >> 23;
  const std::uint32_t m = (a & 0x7fffffu) | (e != 0 ? 0x800000u : 0u);
  const std::uint32_t shift = 126u - std::max<std::uint32_t>(e, 1u);
  if (shift > 24) return sign;
  std::uint32_t h = m >> shift;
  const std::uint32_t rem = m & ((1u << shift) - 1u);
  const std::uint32_t half = 1u << (shift - 1u);
  if (rem > half || (rem == half && (h & 1u))) ++h;
  return static_cast<std::uint16_t>(sign | h);
}

// ---------------------------------------------------------------------------------------------
// helpers

namespace {

std::size_t dtypeSize(DType t) {
  switch (t) {
    case DType::Bool:
    case DType::Int8:
    case DType::UInt8:
      return 1;
    case DType::Int16:
    case DType::UInt16:
    case DType::Float16:
      return 2;
    case DType::Int32:
    case DType::UInt32:
    case DType::Float32:
      return 4;
    case DType::Int64:
    case DType::UInt64:
    case DType::Float64:
      return 8;
    case DType::Unicode:
      return 0;
  }
  return 0;
}

std::string descrOf(const NpyArray& a) {
  switch (a.dtype) {
    case DType::Bool:
      return "|b1";
    case DType::Int8:
      return "|i1";
    case DType::UInt8:
      return "|u1";
    case DType::Int16:
      return "<i2";
    case DType::UInt16:
      return "<u2";
    case DType::Int32:
      return "<i4";
    case DType::UInt32:
      return "<u4";
    case DType::Int64:
      return "<i8";
    case DType::UInt64:
      return "<u8";
    case DType::Float16:
      return "<f2";
    case DType::Float32:
      return "<f4";
    case DType::Float64:
      return "<f8";
    case DType::Unicode:
      return "<U" + std::to_string(a.item_size / 4);
  }
  return "";
}

template <class T>
constexpr DType dtypeFor() {
  if constexpr (std::is_same_v<T, bool>)
    return DType::Bool;
  else if constexpr (std::is_floating_point_v<T>)
    return sizeof(T) == 4 ? DType::Float32 : DType::Float64;
  else if constexpr (std::is_signed_v<T>) {
    if constexpr (sizeof(T) == 1)
      return DType::Int8;
    else if constexpr (sizeof(T) == 2)
      return DType::Int16;
    else if constexpr (sizeof(T) == 4)
      return DType::Int32;
    else
      return DType::Int64;
  } else {
    if constexpr (sizeof(T) == 1)
      return DType::UInt8;
    else if constexpr (sizeof(T) == 2)
      return DType::UInt16;
    else if constexpr (sizeof(T) == 4)
      return DType::UInt32;
    else
      return DType::UInt64;
  }
}

template <class T>
T loadLE(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

/// Converts a double to T: saturating for integers, NaN → 0.
template <class T>
T convertFloating(double v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v != 0.0;
  } else if constexpr (std::is_floating_point_v<T>) {
    return static_cast<T>(v);
  } else {
    if (std::isnan(v)) return T{0};
    if (v <= static_cast<double>(std::numeric_limits<T>::lowest()))
      return std::numeric_limits<T>::lowest();
    if (v >= static_cast<double>(std::numeric_limits<T>::max()))
      return std::numeric_limits<T>::max();
    return static_cast<T>(v);
  }
}

template <class T, class S>
T convertValue(S s) {
  if constexpr (std::is_floating_point_v<S>) {
    if constexpr (std::is_floating_point_v<T>)
      return static_cast<T>(s);
    else
      return convertFloating<T>(static_cast<double>(s));
  } else if constexpr (std::is_same_v<T, bool>) {
    return s != 0;
  } else {
    return static_cast<T>(s);  // integer → integer / float: C++ conversion rules
  }
}

template <class T, class S>
void convertAll(const std::byte* src, std::size_t n, std::vector<T>& dst) {
  for (std::size_t i = 0; i < n; ++i) dst[i] = convertValue<T>(loadLE<S>(src + i * sizeof(S)));
}

template <class T>
void convertAllHalf(const std::byte* src, std::size_t n, std::vector<T>& dst) {
  for (std::size_t i = 0; i < n; ++i)
    dst[i] = convertValue<T>(halfToFloat(loadLE<std::uint16_t>(src + i * 2)));
}

/// Storage index of each element in C order, for a Fortran-order array.
std::vector<std::size_t> fortranToCOrder(const std::vector<std::size_t>& shape, std::size_t count) {
  const std::size_t nd = shape.size();
  std::vector<std::size_t> stride(nd, 1), idx(nd, 0);
  for (std::size_t k = 1; k < nd; ++k) stride[k] = stride[k - 1] * shape[k - 1];
  std::vector<std::size_t> order(count);
  std::size_t offset = 0;
  for (std::size_t i = 0; i < count; ++i) {
    order[i] = offset;
    for (std::size_t k = nd; k-- > 0;) {  // odometer over C order, last axis fastest
      offset += stride[k];
      if (++idx[k] < shape[k]) break;
      offset -= stride[k] * shape[k];
      idx[k] = 0;
    }
  }
  return order;
}

bool needsReorder(const NpyArray& a) {
  if (!a.fortran_order) return false;
  std::size_t nontrivial = 0;
  for (std::size_t s : a.shape) nontrivial += s > 1 ? 1 : 0;
  return nontrivial > 1;
}

void appendUtf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xc0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xe0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else if (cp < 0x110000) {
    out += static_cast<char>(0xf0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (cp & 0x3f));
  } else {
    out += "\xef\xbf\xbd";  // U+FFFD
  }
}

/// Code points of a UTF-8 string; invalid bytes become U+FFFD.
std::vector<std::uint32_t> decodeUtf8(const std::string& s) {
  std::vector<std::uint32_t> out;
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    int len = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      cp = c;
      len = 1;
    } else if ((c & 0xe0) == 0xc0) {
      cp = c & 0x1f;
      len = 2;
    } else if ((c & 0xf0) == 0xe0) {
      cp = c & 0x0f;
      len = 3;
    } else if ((c & 0xf8) == 0xf0) {
      cp = c & 0x07;
      len = 4;
    }
    bool ok = len > 0 && i + static_cast<std::size_t>(len) <= s.size();
    for (int k = 1; ok && k < len; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((cc & 0xc0) != 0x80) ok = false;
      cp = (cp << 6) | (cc & 0x3f);
    }
    if (!ok) {
      out.push_back(0xfffd);
      ++i;
    } else {
      out.push_back(cp);
      i += static_cast<std::size_t>(len);
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// header parsing: a Python dict literal with 'descr', 'fortran_order', 'shape'

class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& name) : s_(text), name_(name) {}

  void parse(std::string& descr, bool& fortran, std::vector<std::size_t>& shape) {
    bool have_descr = false, have_fortran = false, have_shape = false;
    skipSpace();
    expect('{');
    while (true) {
      skipSpace();
      if (peek() == '}') {
        ++pos_;
        break;
      }
      const std::string key = parseString();
      skipSpace();
      expect(':');
      skipSpace();
      if (key == "descr") {
        if (peek() != '\'' && peek() != '"') fail("structured dtypes are not supported");
        descr = parseString();
        have_descr = true;
      } else if (key == "fortran_order") {
        fortran = parseBool();
        have_fortran = true;
      } else if (key == "shape") {
        shape = parseShape();
        have_shape = true;
      } else {
        fail("unexpected header key '" + key + "'");
      }
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      skipSpace();
      expect('}');
      break;
    }
    if (!have_descr || !have_fortran || !have_shape)
      fail("header lacks 'descr', 'fortran_order' or 'shape'");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fs::path(name_), "bad .npy header: " + what);
  }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void skipSpace() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r'))
      ++pos_;
  }
  void expect(char c) {
    if (peek() != c) fail(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string parseString() {
    const char q = peek();
    if (q != '\'' && q != '"') fail("expected a quoted string");
    ++pos_;
    const std::size_t start = pos_;
    while (pos_ < s_.size() && s_[pos_] != q) ++pos_;
    if (pos_ >= s_.size()) fail("unterminated string");
    std::string out(s_.substr(start, pos_ - start));
    ++pos_;
    return out;
  }
  bool parseBool() {
    if (s_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (s_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    fail("fortran_order is not True or False");
  }
  std::vector<std::size_t> parseShape() {
    std::vector<std::size_t> shape;
    expect('(');
    while (true) {
      skipSpace();
      if (peek() == ')') {
        ++pos_;
        break;
      }
      if (peek() < '0' || peek() > '9') fail("shape is not a tuple of integers");
      std::size_t v = 0;
      while (peek() >= '0' && peek() <= '9') {
        const auto d = static_cast<std::size_t>(peek() - '0');
        if (v > (std::numeric_limits<std::size_t>::max() - d) / 10) fail("shape value overflows");
        v = v * 10 + d;
        ++pos_;
      }
      if (peek() == 'L') ++pos_;  // Python 2 long
      shape.push_back(v);
      skipSpace();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      skipSpace();
      expect(')');
      break;
    }
    return shape;
  }

  std::string_view s_;
  const std::string& name_;
  std::size_t pos_ = 0;
};

void byteswapElements(std::vector<std::byte>& data, std::size_t unit) {
  if (unit <= 1) return;
  for (std::size_t i = 0; i + unit <= data.size(); i += unit)
    std::reverse(data.begin() + static_cast<std::ptrdiff_t>(i),
                 data.begin() + static_cast<std::ptrdiff_t>(i + unit));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// NpyArray

std::size_t NpyArray::count() const {
  std::size_t n = 1;
  for (std::size_t s : shape) n *= s;
  return n;
}

template <class T>
std::vector<T> NpyArray::as() const {
  if (dtype == DType::Unicode)
    throw std::invalid_argument("NpyArray::as: Unicode array is not numeric");
  const std::size_t n = count();
  if (data.size() < n * item_size || item_size != dtypeSize(dtype))
    throw std::invalid_argument("NpyArray::as: data size does not match shape and dtype");
  std::vector<T> out(n);
  const std::byte* p = data.data();
  switch (dtype) {
    case DType::Bool:
      convertAll<T, std::uint8_t>(p, n, out);
      break;
    case DType::Int8:
      convertAll<T, std::int8_t>(p, n, out);
      break;
    case DType::UInt8:
      convertAll<T, std::uint8_t>(p, n, out);
      break;
    case DType::Int16:
      convertAll<T, std::int16_t>(p, n, out);
      break;
    case DType::UInt16:
      convertAll<T, std::uint16_t>(p, n, out);
      break;
    case DType::Int32:
      convertAll<T, std::int32_t>(p, n, out);
      break;
    case DType::UInt32:
      convertAll<T, std::uint32_t>(p, n, out);
      break;
    case DType::Int64:
      convertAll<T, std::int64_t>(p, n, out);
      break;
    case DType::UInt64:
      convertAll<T, std::uint64_t>(p, n, out);
      break;
    case DType::Float16:
      convertAllHalf<T>(p, n, out);
      break;
    case DType::Float32:
      convertAll<T, float>(p, n, out);
      break;
    case DType::Float64:
      convertAll<T, double>(p, n, out);
      break;
    case DType::Unicode:
      break;
  }
  if (needsReorder(*this)) {
    const std::vector<std::size_t> order = fortranToCOrder(shape, n);
    std::vector<T> c(n);
    for (std::size_t i = 0; i < n; ++i) c[i] = out[order[i]];
    return c;
  }
  return out;
}

std::vector<std::string> NpyArray::asStrings() const {
  if (dtype != DType::Unicode)
    throw std::invalid_argument("NpyArray::asStrings: not a Unicode array");
  const std::size_t n = count();
  if (item_size % 4 != 0 || data.size() < n * item_size)
    throw std::invalid_argument("NpyArray::asStrings: data size does not match shape");
  const std::size_t width = item_size / 4;
  std::vector<std::size_t> order;
  if (needsReorder(*this)) order = fortranToCOrder(shape, n);
  std::vector<std::string> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::byte* p = data.data() + (order.empty() ? i : order[i]) * item_size;
    std::size_t len = width;
    while (len > 0 && loadLE<std::uint32_t>(p + (len - 1) * 4) == 0) --len;
    for (std::size_t k = 0; k < len; ++k) appendUtf8(out[i], loadLE<std::uint32_t>(p + k * 4));
  }
  return out;
}

template <class T>
NpyArray NpyArray::from(std::span<const T> values, std::vector<std::size_t> shape) {
  NpyArray a;
  a.dtype = dtypeFor<T>();
  a.item_size = sizeof(T);
  a.shape = std::move(shape);
  if (a.count() != values.size())
    throw std::invalid_argument("NpyArray::from: shape does not match the number of values");
  a.data.resize(values.size() * sizeof(T));
  if constexpr (std::is_same_v<T, bool>) {
    for (std::size_t i = 0; i < values.size(); ++i)
      a.data[i] = std::byte{values[i] ? std::uint8_t{1} : std::uint8_t{0}};
  } else if (!values.empty()) {
    std::memcpy(a.data.data(), values.data(), a.data.size());
  }
  return a;
}

NpyArray NpyArray::float16From(std::span<const float> values, std::vector<std::size_t> shape) {
  NpyArray a;
  a.dtype = DType::Float16;
  a.item_size = 2;
  a.shape = std::move(shape);
  if (a.count() != values.size())
    throw std::invalid_argument("NpyArray::float16From: shape does not match the number of values");
  a.data.resize(values.size() * 2);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::uint16_t h = floatToHalf(values[i]);
    std::memcpy(a.data.data() + 2 * i, &h, 2);
  }
  return a;
}

NpyArray NpyArray::fromStrings(const std::vector<std::string>& strings) {
  std::vector<std::vector<std::uint32_t>> cps;
  cps.reserve(strings.size());
  std::size_t width = 1;
  for (const std::string& s : strings) {
    cps.push_back(decodeUtf8(s));
    width = std::max(width, cps.back().size());
  }
  NpyArray a;
  a.dtype = DType::Unicode;
  a.item_size = 4 * width;
  a.shape = {strings.size()};
  a.data.assign(strings.size() * a.item_size, std::byte{0});
  for (std::size_t i = 0; i < cps.size(); ++i)
    for (std::size_t k = 0; k < cps[i].size(); ++k)
      std::memcpy(a.data.data() + i * a.item_size + 4 * k, &cps[i][k], 4);
  return a;
}

#define OG_NPY_INSTANTIATE(T)                      \
  template std::vector<T> NpyArray::as<T>() const; \
  template NpyArray NpyArray::from<T>(std::span<const T>, std::vector<std::size_t>);
OG_NPY_INSTANTIATE(bool)
OG_NPY_INSTANTIATE(signed char)
OG_NPY_INSTANTIATE(unsigned char)
OG_NPY_INSTANTIATE(short)
OG_NPY_INSTANTIATE(unsigned short)
OG_NPY_INSTANTIATE(int)
OG_NPY_INSTANTIATE(unsigned int)
OG_NPY_INSTANTIATE(long)
OG_NPY_INSTANTIATE(unsigned long)
OG_NPY_INSTANTIATE(long long)
OG_NPY_INSTANTIATE(unsigned long long)
OG_NPY_INSTANTIATE(float)
OG_NPY_INSTANTIATE(double)
#undef OG_NPY_INSTANTIATE

// ---------------------------------------------------------------------------------------------
// parse / serialize

namespace {

/// Everything but the data; `data_offset` is where the n·item_size data bytes start.
NpyArray parseNpyHeader(std::span<const std::byte> bytes, const std::string& name,
                        std::size_t& data_offset, std::size_t& swap_unit) {
  const auto fail = [&](const std::string& what) -> InputError {
    return InputError(fs::path(name), what);
  };
  static constexpr unsigned char kMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kMagic, 6) != 0)
    throw fail(bytes.size() < 10 ? "not a .npy file (too short)" : "not a .npy file (bad magic)");
  const auto major = static_cast<unsigned>(bytes[6]);
  std::size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = loadLE<std::uint16_t>(bytes.data() + 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) throw fail("truncated .npy header");
    header_len = loadLE<std::uint32_t>(bytes.data() + 8);
    header_start = 12;
  } else {
    throw fail("unsupported .npy format version " + std::to_string(major));
  }
  if (header_len > bytes.size() - header_start) throw fail("truncated .npy header");
  const std::string_view header(reinterpret_cast<const char*>(bytes.data() + header_start),
                                header_len);

  std::string descr;
  NpyArray a;
  HeaderParser(header, name).parse(descr, a.fortran_order, a.shape);

  if (descr.size() < 2) throw fail("bad .npy header: dtype '" + descr + "'");
  char order = descr[0];
  std::string type = descr.substr(1);
  if (order != '<' && order != '>' && order != '|' && order != '=') {
    order = '|';
    type = descr;
  }
  const bool big = order == '>';
  std::size_t unit = 0;  // byte-swap unit
  if (type == "b1" || type == "?") {
    a.dtype = DType::Bool;
  } else if (type == "i1") {
    a.dtype = DType::Int8;
  } else if (type == "u1") {
    a.dtype = DType::UInt8;
  } else if (type == "i2") {
    a.dtype = DType::Int16;
  } else if (type == "u2") {
    a.dtype = DType::UInt16;
  } else if (type == "i4") {
    a.dtype = DType::Int32;
  } else if (type == "u4") {
    a.dtype = DType::UInt32;
  } else if (type == "i8") {
    a.dtype = DType::Int64;
  } else if (type == "u8") {
    a.dtype = DType::UInt64;
  } else if (type == "f2") {
    a.dtype = DType::Float16;
  } else if (type == "f4") {
    a.dtype = DType::Float32;
  } else if (type == "f8") {
    a.dtype = DType::Float64;
  } else if (type.size() >= 2 && type[0] == 'U') {
    std::size_t width = 0;
    for (std::size_t k = 1; k < type.size(); ++k) {
      if (type[k] < '0' || type[k] > '9' || width > (std::size_t{1} << 40))
        throw fail("bad .npy header: dtype '" + descr + "'");
      width = width * 10 + static_cast<std::size_t>(type[k] - '0');
    }
    if (width == 0) throw fail("bad .npy header: dtype '" + descr + "'");
    a.dtype = DType::Unicode;
    a.item_size = 4 * width;
    unit = 4;
  } else {
    throw fail("unsupported dtype '" + descr + "'");
  }
  if (a.dtype != DType::Unicode) {
    a.item_size = dtypeSize(a.dtype);
    unit = a.item_size;
  }

  std::size_t n = 1;
  for (std::size_t s : a.shape) {
    if (s != 0 && n > std::numeric_limits<std::size_t>::max() / s) throw fail("shape overflows");
    n *= s;
  }
  const std::size_t body = bytes.size() - header_start - header_len;
  if (n > body / a.item_size || n * a.item_size > body)
    throw fail("truncated .npy data: expected " + std::to_string(n * a.item_size) +
               " bytes, found " + std::to_string(body));
  data_offset = header_start + header_len;
  swap_unit = big ? unit : 0;
  return a;
}

}  // namespace

NpyArray parseNpy(std::span<const std::byte> bytes, const std::string& name) {
  std::size_t offset = 0, swap = 0;
  NpyArray a = parseNpyHeader(bytes, name, offset, swap);
  const std::byte* start = bytes.data() + offset;
  a.data.assign(start, start + a.count() * a.item_size);
  if (swap) byteswapElements(a.data, swap);
  return a;
}

NpyArray parseNpy(std::vector<std::byte>&& bytes, const std::string& name) {
  std::size_t offset = 0, swap = 0;
  NpyArray a = parseNpyHeader(bytes, name, offset, swap);
  bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(offset));
  bytes.resize(a.count() * a.item_size);
  a.data = std::move(bytes);
  if (swap) byteswapElements(a.data, swap);
  return a;
}

std::vector<std::byte> serializeNpy(const NpyArray& array) {
  const std::size_t expected_item =
      array.dtype == DType::Unicode ? array.item_size : dtypeSize(array.dtype);
  if (array.item_size == 0 || array.item_size != expected_item ||
      (array.dtype == DType::Unicode && array.item_size % 4 != 0))
    throw std::invalid_argument("serializeNpy: item_size does not match dtype");
  if (array.data.size() != array.count() * array.item_size)
    throw std::invalid_argument("serializeNpy: data size does not match shape");

  std::string dict = "{'descr': '" + descrOf(array) +
                     "', 'fortran_order': " + (array.fortran_order ? "True" : "False") +
                     ", 'shape': (";
  for (std::size_t k = 0; k < array.shape.size(); ++k) {
    if (k) dict += ", ";
    dict += std::to_string(array.shape[k]);
  }
  if (array.shape.size() == 1) dict += ",";
  dict += "), }";

  // Pad with spaces and a final newline so the data starts on a 64-byte boundary.
  std::size_t prefix = 10;
  std::size_t total = prefix + dict.size() + 1;
  if ((total + 63) / 64 * 64 - prefix > 0xffff) prefix = 12;
  total = prefix + dict.size() + 1;
  const std::size_t padded = (total + 63) / 64 * 64;
  dict.append(padded - total, ' ');
  dict += '\n';
  const std::size_t hlen = dict.size();

  std::vector<std::byte> out(prefix + hlen + array.data.size());
  static constexpr unsigned char kMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  std::memcpy(out.data(), kMagic, 6);
  out[6] = std::byte{static_cast<std::uint8_t>(prefix == 10 ? 1 : 2)};
  out[7] = std::byte{0};
  if (prefix == 10) {
    const auto l = static_cast<std::uint16_t>(hlen);
    std::memcpy(out.data() + 8, &l, 2);
  } else {
    const auto l = static_cast<std::uint32_t>(hlen);
    std::memcpy(out.data() + 8, &l, 4);
  }
  std::memcpy(out.data() + prefix, dict.data(), hlen);
  if (!array.data.empty())
    std::memcpy(out.data() + prefix + hlen, array.data.data(), array.data.size());
  return out;
}

NpyArray readNpy(const fs::path& file) {
  std::vector<std::byte> bytes = readFileBytes<std::byte>(file);
  return parseNpy(std::move(bytes), file.string());
}

void writeNpy(const fs::path& file, const NpyArray& array) {
  const std::vector<std::byte> bytes = serializeNpy(array);
  writeFileAtomic(file, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace og
