// clip.json, mask crops and the encoders' configs: the parts that need no libtorch.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/perception/clip_model.hpp"

namespace og {
namespace {

template <class T>
T required(const nlohmann::json& j, const char* key, const std::filesystem::path& file) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(file, fmt::format("missing key \"{}\"", key));
  try {
    return it->get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(file, fmt::format("\"{}\" has the wrong type", key));
  }
}

std::filesystem::path existingFile(const std::filesystem::path& dir, const std::string& name,
                                   const std::filesystem::path& json_file, const char* key) {
  const std::filesystem::path p = dir / name;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    throw InputError(json_file, fmt::format("\"{}\": {} not found", key, p.string()));
  return p;
}

}  // namespace

ClipModelInfo loadClipModelInfo(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw InputError(dir, "CLIP model folder not found (see docs/perception-models.md)");
  const std::filesystem::path file = dir / "clip.json";
  const nlohmann::json j = loadJsonFile(file);
  if (!j.is_object()) throw InputError(file, "must be a JSON object");
  static const char* known[] = {"name",  "image_model", "text_model",     "vocabulary", "image_size",
                                "mean",  "std",         "context_length", "embed_dim",  "normalize"};
  for (const auto& item : j.items()) {
    const std::string& key = item.key();  // not a structured binding: clang 14 cannot capture one
    if (std::find_if(std::begin(known), std::end(known), [&](const char* k) { return key == k; }) ==
        std::end(known))
      throw InputError(file, fmt::format("unknown key \"{}\"", key));
  }
  ClipModelInfo info;
  info.name = j.value("name", dir.filename().string());
  info.image_model = existingFile(dir, required<std::string>(j, "image_model", file), file, "image_model");
  info.text_model = existingFile(dir, required<std::string>(j, "text_model", file), file, "text_model");
  if (j.contains("vocabulary"))  // else the built-in one (ClipTokenizer::builtin)
    info.vocabulary = existingFile(dir, required<std::string>(j, "vocabulary", file), file, "vocabulary");
  info.image_size = required<int>(j, "image_size", file);
  info.embed_dim = required<int>(j, "embed_dim", file);
  info.context_length = j.contains("context_length") ? required<int>(j, "context_length", file) : 77;
  info.normalize = j.contains("normalize") ? required<bool>(j, "normalize", file) : true;
  for (const char* key : {"mean", "std"}) {
    if (!j.contains(key)) continue;
    const auto v = required<std::vector<float>>(j, key, file);
    if (v.size() != 3) throw InputError(file, fmt::format("\"{}\" must have 3 values (RGB)", key));
    std::array<float, 3>& target = std::string(key) == "mean" ? info.mean : info.std;
    std::copy(v.begin(), v.end(), target.begin());
  }
  if (info.image_size < 8 || info.image_size > 2048)
    throw InputError(file, fmt::format("image_size {} is outside 8..2048", info.image_size));
  if (info.embed_dim < 1 || info.embed_dim > 65536)
    throw InputError(file, fmt::format("embed_dim {} is outside 1..65536", info.embed_dim));
  if (info.context_length < 2 || info.context_length > 4096)
    throw InputError(file, fmt::format("context_length {} is outside 2..4096", info.context_length));
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(info.mean[c]) || !(info.std[c] > 0) || !std::isfinite(info.std[c]))
      throw InputError(file, "mean must be finite and std positive");
  }
  return info;
}

void MaskCropConfig::validate() const {
  configCheck(padding >= 0 && padding <= 2, "padding must be in [0, 2]");
  configCheck(min_side >= 1, "min_side must be >= 1");
  configCheck(background == "mean" || background == "black" || background == "keep",
              "background must be \"mean\", \"black\" or \"keep\"");
}

void ClipRuntimeConfig::validate() const {
  configCheck(threads >= 0 && threads <= 1024, "threads must be in [0, 1024] (0 = all)");
  configCheck(batch_size >= 1 && batch_size <= 4096, "batch_size must be in [1, 4096]");
  crop.validate();
}

ColorImage cropMask(const ColorImage& image, const MaskImage& mask, const ClipModelInfo& info,
                    const MaskCropConfig& config) {
  if (mask.width() != image.width() || mask.height() != image.height())
    throw InputError(fmt::format("mask is {}×{} but the image is {}×{}", mask.width(), mask.height(),
                                 image.width(), image.height()));
  int x0 = mask.width(), y0 = mask.height(), x1 = -1, y1 = -1;
  for (int y = 0; y < mask.height(); ++y)
    for (int x = 0; x < mask.width(); ++x)
      if (mask(x, y)) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
  if (x1 < 0) throw InputError("mask is empty: nothing to crop");

  // Grow by the padding share of each side, at least min_side, then clip to the image.
  auto grow = [&](int lo, int hi, int limit, int& out_lo, int& out_hi) {
    const int side = hi - lo + 1;
    const int pad = static_cast<int>(std::lround(config.padding * side));
    int a = lo - pad, b = hi + pad;
    if (b - a + 1 < config.min_side) {
      const int missing = config.min_side - (b - a + 1);
      a -= missing / 2;
      b += missing - missing / 2;
    }
    out_lo = std::max(0, a);
    out_hi = std::min(limit - 1, b);
  };
  int cx0, cx1, cy0, cy1;
  grow(x0, x1, image.width(), cx0, cx1);
  grow(y0, y1, image.height(), cy0, cy1);
  const int cw = cx1 - cx0 + 1, ch = cy1 - cy0 + 1;

  Rgb8 fill{};
  if (config.background != "black") {
    fill = Rgb8{static_cast<std::uint8_t>(std::lround(std::clamp(info.mean[0], 0.f, 1.f) * 255)),
                static_cast<std::uint8_t>(std::lround(std::clamp(info.mean[1], 0.f, 1.f) * 255)),
                static_cast<std::uint8_t>(std::lround(std::clamp(info.mean[2], 0.f, 1.f) * 255))};
  }
  const bool keep = config.background == "keep";
  const int side = std::max(cw, ch);
  ColorImage square(side, side, fill);
  const int ox = (side - cw) / 2, oy = (side - ch) / 2;
  for (int y = 0; y < ch; ++y)
    for (int x = 0; x < cw; ++x) {
      const int sx = cx0 + x, sy = cy0 + y;
      if (keep || mask(sx, sy)) square(ox + x, oy + y) = image(sx, sy);
    }
  return resizeBilinear(square, info.image_size, info.image_size);
}

}  // namespace og
