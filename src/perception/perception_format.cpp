#include "og/perception/perception_format.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <fmt/format.h>

#include "og/core/error.hpp"
#include "og/io/npz.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {

constexpr std::int64_t kFormatVersion = 1;

NpyArray rawArray(DType dtype, std::size_t item_size, std::vector<std::size_t> shape,
                  const void* data, std::size_t bytes) {
  NpyArray a;
  a.dtype = dtype;
  a.item_size = item_size;
  a.shape = std::move(shape);
  a.fortran_order = false;
  a.data.resize(bytes);
  if (bytes) std::memcpy(a.data.data(), data, bytes);
  return a;
}

NpyArray featureArray(const FeatureMatrix& m, bool half) {
  std::span<const float> values(m.data(), m.rows() * m.dim());
  if (half) return NpyArray::float16From(values, {m.rows(), m.dim()});
  return rawArray(DType::Float32, 4, {m.rows(), m.dim()}, values.data(), values.size_bytes());
}

std::string shapeString(const std::vector<std::size_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + (shape.size() == 1 ? ",)" : ")");
}

bool isFloat(DType t) { return t == DType::Float16 || t == DType::Float32 || t == DType::Float64; }
bool isInteger(DType t) {
  switch (t) {
    case DType::Int8: case DType::UInt8: case DType::Int16: case DType::UInt16:
    case DType::Int32: case DType::UInt32: case DType::Int64: case DType::UInt64:
      return true;
    default:
      return false;
  }
}

/// Validates and reads an (M, D) float member into a matrix with normalised rows.
FeatureMatrix readFeatures(const fs::path& file, const NpyArray& a, const std::string& member,
                           std::size_t m) {
  const auto bad = [&](const std::string& problem) {
    return InputError(file, "member '" + member + "': " + problem);
  };
  if (!isFloat(a.dtype)) throw bad("expected float16/float32/float64 values");
  if (m == 0 && a.count() == 0 && a.shape.size() <= 2)
    return FeatureMatrix(0, a.shape.size() == 2 ? a.shape[1] : 0);
  if (a.shape.size() != 2)
    throw bad("shape " + shapeString(a.shape) + " is not (M, D)");
  if (a.shape[0] != m)
    throw bad("shape " + shapeString(a.shape) + " but masks has M = " + std::to_string(m));
  if (a.shape[1] == 0) throw bad("feature dimension is 0");
  const auto values = a.as<float>();
  FeatureMatrix out(a.shape[0], a.shape[1]);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) throw bad("non-finite value in row " + std::to_string(i / a.shape[1]));
    out.data()[i] = values[i];
  }
  out.normalizeRows();
  return out;
}

}  // namespace

void writePerceptionFrame(const fs::path& file, const FrameDetections& d,
                          const PerceptionWriteOptions& options) {
  const std::size_t m = d.masks.size();
  const auto bad = [&](const std::string& problem) { return InputError(file, problem); };
  const int w = m ? d.masks[0].width() : 0, h = m ? d.masks[0].height() : 0;
  for (std::size_t i = 0; i < m; ++i)
    if (d.masks[i].width() != w || d.masks[i].height() != h)
      throw bad(fmt::format("mask {} is {}×{}, mask 0 is {}×{}", i, d.masks[i].width(),
                            d.masks[i].height(), w, h));
  if (d.scores.size() != m) throw bad(fmt::format("{} scores for {} masks", d.scores.size(), m));
  if (d.features.rows() != m && d.features.rows() != 0)
    throw bad(fmt::format("{} feature rows for {} masks", d.features.rows(), m));
  if (d.captions.size() != m && !d.captions.empty())
    throw bad(fmt::format("{} captions for {} masks", d.captions.size(), m));
  if (d.caption_features.rows() != m && d.caption_features.rows() != 0)
    throw bad(fmt::format("{} caption feature rows for {} masks", d.caption_features.rows(), m));

  NpzArchive archive;
  const std::size_t W = static_cast<std::size_t>(w), H = static_cast<std::size_t>(h);
  if (options.packed_masks) {
    const std::size_t wb = (W + 7) / 8;
    std::vector<std::uint8_t> bits(m * H * wb, 0);
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint8_t* src = d.masks[i].data();
      std::uint8_t* dst = bits.data() + i * H * wb;
      for (std::size_t y = 0; y < H; ++y)
        for (std::size_t x = 0; x < W; ++x)
          if (src[y * W + x]) dst[y * wb + x / 8] |= static_cast<std::uint8_t>(0x80u >> (x % 8));
    }
    archive["masks"] = rawArray(DType::UInt8, 1, {m, H, wb}, bits.data(), bits.size());
    const std::int64_t shape[3] = {static_cast<std::int64_t>(m), h, w};
    archive["mask_shape"] = rawArray(DType::Int64, 8, {3}, shape, sizeof shape);
  } else {
    std::vector<std::uint8_t> bytes(m * H * W);
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint8_t* src = d.masks[i].data();
      for (std::size_t k = 0; k < H * W; ++k) bytes[i * H * W + k] = src[k] ? 1 : 0;
    }
    archive["masks"] = rawArray(DType::Bool, 1, {m, H, W}, bytes.data(), bytes.size());
  }
  archive["scores"] = rawArray(DType::Float32, 4, {m}, d.scores.data(), m * sizeof(float));
  if (d.features.rows() == m && (m > 0 || d.features.dim() > 0))
    archive["features"] = featureArray(d.features, options.float16);
  if (m > 0 && d.captions.size() == m) archive["captions"] = NpyArray::fromStrings(d.captions);
  if (d.caption_features.rows() == m && (m > 0 || d.caption_features.dim() > 0))
    archive["caption_features"] = featureArray(d.caption_features, options.float16);
  const std::int64_t version = kFormatVersion;
  archive["version"] = rawArray(DType::Int64, 8, {}, &version, sizeof version);
  writeNpz(file, archive, options.compress);
}

namespace {

// Each byte's 8 bits (most significant first, np.packbits order) as 8 bytes of 0/1.
const std::array<std::uint64_t, 256>& bitsToBytes() {
  static const std::array<std::uint64_t, 256> table = [] {
    std::array<std::uint64_t, 256> t{};
    for (unsigned b = 0; b < 256; ++b) {
      std::uint8_t bytes[8];
      for (unsigned k = 0; k < 8; ++k) bytes[k] = (b >> (7 - k)) & 1u;
      std::memcpy(&t[b], bytes, 8);
    }
    return t;
  }();
  return table;
}

// Bytes to 0/1 in place, a word at a time (NumPy bools are 0/1 already; other bytes are rare).
void normaliseToBits(std::vector<std::uint8_t>& px) {
  constexpr std::uint64_t kHigh = 0xfefefefefefefefeull;
  std::size_t k = 0;
  for (; k + 8 <= px.size(); k += 8) {
    std::uint64_t w;
    std::memcpy(&w, px.data() + k, 8);
    if (w & kHigh)
      for (std::size_t j = k; j < k + 8; ++j) px[j] = px[j] ? 1 : 0;
  }
  for (; k < px.size(); ++k) px[k] = px[k] ? 1 : 0;
}

}  // namespace

FrameDetections readPerceptionFrame(const fs::path& file, int expected_width, int expected_height) {
  const NpzArchive archive = readNpz(file);
  const auto bad = [&](const std::string& member, const std::string& problem) {
    return InputError(file, "member '" + member + "': " + problem);
  };
  const auto find = [&](const std::string& member) -> const NpyArray* {
    auto it = archive.find(member);
    return it == archive.end() ? nullptr : &it->second;
  };

  if (const NpyArray* v = find("version")) {
    if (!isInteger(v->dtype) || v->count() != 1) throw bad("version", "expected one integer");
    const auto value = v->as<std::int64_t>()[0];
    if (value < 1 || value > kFormatVersion)
      throw bad("version", fmt::format("version {} is not supported (this reader knows 1..{})",
                                       value, kFormatVersion));
  }

  const NpyArray* masks = find("masks");
  if (!masks) throw InputError(file, "member 'masks' is missing");
  const NpyArray* mask_shape = find("mask_shape");
  std::size_t m = 0, H = 0, W = 0;
  bool packed = false;
  if (mask_shape) {
    if (!isInteger(mask_shape->dtype) || (mask_shape->count() != 3 && mask_shape->count() != 2))
      throw bad("mask_shape", "expected 3 integers (M, H, W)");
    const auto s = mask_shape->as<std::int64_t>();
    for (auto v : s)
      if (v < 0) throw bad("mask_shape", "negative size");
    if (masks->dtype != DType::UInt8 || masks->shape.size() != 3)
      throw bad("masks", "packed masks must be uint8 (M, H, ceil(W/8)), got shape " +
                             shapeString(masks->shape));
    const std::size_t k = s.size() - 2;
    m = masks->shape[0];
    H = static_cast<std::size_t>(s[k]);
    W = static_cast<std::size_t>(s[k + 1]);
    if (s.size() == 3 && static_cast<std::size_t>(s[0]) != m)
      throw bad("mask_shape", fmt::format("M = {} but masks has {} masks", s[0], m));
    if (masks->shape[1] != H || masks->shape[2] != (W + 7) / 8)
      throw bad("masks", fmt::format("packed shape {} does not fit mask_shape H = {}, W = {} "
                                     "(expected ({}, {}, {}))",
                                     shapeString(masks->shape), H, W, m, H, (W + 7) / 8));
    packed = true;
  } else {
    if (masks->dtype != DType::Bool && masks->dtype != DType::UInt8)
      throw bad("masks", "expected bool (M, H, W), or uint8 bits with a mask_shape member");
    if (masks->shape.size() == 1 && masks->shape[0] == 0) {
      m = 0;
    } else if (masks->shape.size() != 3) {
      throw bad("masks", "shape " + shapeString(masks->shape) + " is not (M, H, W)");
    } else {
      m = masks->shape[0];
      H = masks->shape[1];
      W = masks->shape[2];
    }
  }
  if (m > 0 && (H == 0 || W == 0)) throw bad("masks", "masks have zero size");
  if (m > 0 && expected_width > 0 && expected_height > 0 &&
      (W != static_cast<std::size_t>(expected_width) || H != static_cast<std::size_t>(expected_height)))
    throw bad("masks", fmt::format("masks are {}×{} (W×H) but the frame is {}×{}", W, H,
                                   expected_width, expected_height));

  FrameDetections out;
  {
    // C-order bytes are used where they lie (one copy per mask); Fortran order is converted.
    if (masks->item_size != 1 || masks->data.size() < masks->count())
      throw bad("masks", "data size does not match shape " + shapeString(masks->shape));
    std::vector<std::uint8_t> converted;
    const std::uint8_t* bytes = reinterpret_cast<const std::uint8_t*>(masks->data.data());
    if (masks->fortran_order) {
      converted = masks->as<std::uint8_t>();
      bytes = converted.data();
    }
    out.masks.reserve(m);
    const std::size_t wb = (W + 7) / 8;
    for (std::size_t i = 0; i < m; ++i) {
      if (packed) {
        MaskImage mask(static_cast<int>(W), static_cast<int>(H));
        std::uint8_t* dst = mask.data();
        const std::uint8_t* src = bytes + i * H * wb;
        const auto& spread = bitsToBytes();
        for (std::size_t y = 0; y < H; ++y) {
          const std::uint8_t* row = src + y * wb;
          std::uint8_t* out_row = dst + y * W;
          std::size_t x = 0;
          for (; x + 8 <= W; x += 8) std::memcpy(out_row + x, &spread[row[x / 8]], 8);
          for (; x < W; ++x) out_row[x] = (row[x / 8] >> (7 - x % 8)) & 1u;
        }
        out.masks.push_back(std::move(mask));
      } else {
        const std::uint8_t* src = bytes + i * H * W;
        std::vector<std::uint8_t> px(src, src + H * W);
        normaliseToBits(px);
        out.masks.emplace_back(static_cast<int>(W), static_cast<int>(H), std::move(px));
      }
    }
  }

  const NpyArray* scores = find("scores");
  if (!scores) throw InputError(file, "member 'scores' is missing");
  if (!isFloat(scores->dtype)) throw bad("scores", "expected float values");
  if (!(scores->count() == m && (scores->shape.size() == 1 || (m == 0 && scores->count() == 0))))
    throw bad("scores", "shape " + shapeString(scores->shape) + " but masks has M = " +
                            std::to_string(m));
  out.scores = scores->as<float>();
  for (std::size_t i = 0; i < m; ++i)
    if (!std::isfinite(out.scores[i])) throw bad("scores", "score " + std::to_string(i) + " is not finite");

  if (const NpyArray* f = find("features")) out.features = readFeatures(file, *f, "features", m);
  if (const NpyArray* c = find("captions")) {
    if (c->dtype != DType::Unicode) throw bad("captions", "expected a unicode string array");
    if (!(c->count() == m && (c->shape.size() == 1 || (m == 0 && c->count() == 0))))
      throw bad("captions", "shape " + shapeString(c->shape) + " but masks has M = " +
                                std::to_string(m));
    out.captions = c->asStrings();
  }
  if (const NpyArray* f = find("caption_features"))
    out.caption_features = readFeatures(file, *f, "caption_features", m);
  return out;
}

}  // namespace og
