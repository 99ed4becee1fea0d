// openDataset: format detection, options, and the frame-list Dataset every reader returns.
#include "og/io/dataset.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <mutex>
#include <numbers>
#include <sstream>

#include "dataset_common.hpp"
#include "og/core/config.hpp"
#include "og/core/image.hpp"
#include "og/io/image_io.hpp"
#include "og/io/npy.hpp"
#include "og/io/file_bytes.hpp"
#include "og/io/ply.hpp"

namespace og {
namespace detail {

std::string readTextFile(const fs::path& file) { return og::readTextFile(file); }

std::vector<double> parseNumbers(std::string_view text, const fs::path& file) {
  std::vector<double> out;
  auto separator = [](char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == ',' || c == '\f' || c == '\v';
  };
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && separator(text[i])) ++i;
    if (i == text.size()) break;
    std::size_t j = i;
    while (j < text.size() && !separator(text[j])) ++j;
    const std::string_view token = text.substr(i, j - i);
    const char* begin = token.data();
    const char* end = token.data() + token.size();
    if (begin != end && *begin == '+') ++begin;
    double value = 0;
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec != std::errc{} || ptr != end)
      throw InputError(file, fmt::format("not a number: '{}'", token));
    out.push_back(value);
    i = j;
  }
  return out;
}

Eigen::Matrix4d matrixFromNumbers(const std::vector<double>& v, const fs::path& file) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (v.size() == 16) {
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<std::size_t>(r * 4 + c)];
  } else if (v.size() == 9) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = v[static_cast<std::size_t>(r * 3 + c)];
  } else {
    throw InputError(file,
                     fmt::format("expected a 4×4 matrix (16 numbers), found {} numbers", v.size()));
  }
  return m;
}

Intrinsics readIntrinsicsMatrixFile(const fs::path& file) {
  const Eigen::Matrix4d m = matrixFromNumbers(parseNumbers(readTextFile(file), file), file);
  Intrinsics k{m(0, 0), m(1, 1), m(0, 2), m(1, 2), 0, 0};
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0 && std::isfinite(k.cx) &&
        std::isfinite(k.cy)))
    throw InputError(file, "intrinsics must have positive finite focal lengths");
  return k;
}

namespace {

std::optional<double> jsonNumber(const nlohmann::json& j, std::initializer_list<const char*> keys,
                                 const fs::path& file) {
  for (const char* key : keys) {
    auto it = j.find(key);
    if (it == j.end()) continue;
    if (!it->is_number()) throw InputError(file, fmt::format("'{}' must be a number", key));
    return it->get<double>();
  }
  return std::nullopt;
}

}  // namespace

Intrinsics intrinsicsFromJson(const nlohmann::json& j0, const fs::path& file) {
  if (!j0.is_object()) throw InputError(file, "intrinsics must be a JSON object");
  const nlohmann::json& j = (j0.contains("camera") && j0["camera"].is_object()) ? j0["camera"] : j0;
  Intrinsics k;
  const auto width = jsonNumber(j, {"width", "w"}, file);
  const auto height = jsonNumber(j, {"height", "h"}, file);
  if (width.has_value() != height.has_value())
    throw InputError(file, "intrinsics need both width and height (or neither)");
  if (width) {
    if (!(*width >= 1 && *height >= 1 && *width == std::floor(*width) &&
          *height == std::floor(*height) && *width < 1e6 && *height < 1e6))
      throw InputError(file, "image width and height must be positive integers");
    k.width = static_cast<int>(*width);
    k.height = static_cast<int>(*height);
  }
  if (auto it = j.find("intrinsic_matrix"); it != j.end()) {
    // Open3D PinholeCameraIntrinsic: 3×3 in column-major order.
    if (!it->is_array() || it->size() != 9)
      throw InputError(file, "'intrinsic_matrix' must be an array of 9 numbers");
    std::array<double, 9> m{};
    for (std::size_t i = 0; i < 9; ++i) {
      if (!(*it)[i].is_number())
        throw InputError(file, "'intrinsic_matrix' must be an array of 9 numbers");
      m[i] = (*it)[i].get<double>();
    }
    k.fx = m[0];
    k.fy = m[4];
    k.cx = m[6];
    k.cy = m[7];
  } else if (auto fx = jsonNumber(j, {"fx"}, file)) {
    k.fx = *fx;
    k.fy = jsonNumber(j, {"fy"}, file).value_or(*fx);
    const auto cx = jsonNumber(j, {"cx"}, file), cy = jsonNumber(j, {"cy"}, file);
    if (!cx || !cy) throw InputError(file, "intrinsics need cx and cy with fx");
    k.cx = *cx;
    k.cy = *cy;
  } else if (auto hfov = jsonNumber(j, {"hfov"}, file)) {
    if (!width) throw InputError(file, "'hfov' needs width and height");
    if (!(*hfov > 0 && *hfov < 180)) throw InputError(file, "'hfov' must be in (0, 180) degrees");
    k.fx = k.fy = 0.5 * k.width / std::tan(0.5 * *hfov * std::numbers::pi / 180.0);
    k.cx = 0.5 * k.width;
    k.cy = 0.5 * k.height;
  } else {
    throw InputError(file, "no intrinsics found (expected fx/fy/cx/cy, intrinsic_matrix or hfov)");
  }
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0 && std::isfinite(k.cx) &&
        std::isfinite(k.cy)))
    throw InputError(file, "intrinsics must have positive finite focal lengths");
  return k;
}

std::optional<Intrinsics> readCameraFile(const fs::path& folder) {
  const fs::path file = firstExisting(
      folder, {"camera_intrinsic.json", "intrinsic.json", "intrinsics.json", "camera.json"});
  if (file.empty()) return std::nullopt;
  return intrinsicsFromJson(loadJsonFile(file), file);
}

namespace {
[[noreturn]] void throwSameNumber(const fs::path& dir, const fs::path& a, const fs::path& b) {
  std::string x = a.filename().string(), y = b.filename().string();
  if (y < x) std::swap(x, y);
  throw InputError(dir, fmt::format("{} and {} have the same frame number", x, y));
}
}  // namespace

std::map<long long, fs::path> numberedFiles(const fs::path& dir, const std::string& prefix,
                                            const std::string& suffix) {
  std::map<long long, fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size()) continue;
    if (!name.starts_with(prefix) || !name.ends_with(suffix)) continue;
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.size() > 17 ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    if (!entry.is_regular_file(ec)) continue;
    const long long number = std::stoll(digits);
    auto [it, inserted] = out.emplace(number, entry.path());
    if (!inserted) throwSameNumber(dir, it->second, entry.path());
  }
  return out;
}

std::map<long long, fs::path> numberedFiles(const fs::path& dir, const std::string& prefix,
                                            const std::vector<std::string>& suffixes) {
  std::map<long long, fs::path> out;
  for (const auto& suffix : suffixes) {
    for (auto& [number, file] : numberedFiles(dir, prefix, suffix)) {
      auto [it, inserted] = out.emplace(number, file);
      if (!inserted) throwSameNumber(dir, it->second, file);
    }
  }
  return out;
}

std::string numberText(const fs::path& file, const std::string& prefix, const std::string& suffix) {
  const std::string name = file.filename().string();
  return name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
}

fs::path firstExisting(const fs::path& folder, std::initializer_list<const char*> names) {
  std::error_code ec;
  for (const char* name : names)
    if (fs::is_regular_file(folder / name, ec)) return folder / name;
  return {};
}

fs::path normalFolder(const fs::path& folder) {
  fs::path p = fs::absolute(folder).lexically_normal();
  if (p.filename().empty() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

void requireSameNumbers(const fs::path& folder, const std::string& what_a,
                        const std::map<long long, fs::path>& a, const std::string& what_b,
                        const std::map<long long, fs::path>& b) {
  if (a.size() != b.size())
    throw InputError(folder, fmt::format("{} {} but {} {}", a.size(), what_a, b.size(), what_b));
  for (const auto& [number, file] : a)
    if (!b.count(number))
      throw InputError(file, fmt::format("has no matching file among the {}", what_b));
}

namespace {

/// Width and height of a PNG from its header, without decoding it.
std::pair<int, int> pngSize(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::error_code ec;
  if (!in) throw InputError(file, fs::exists(file, ec) ? "cannot read file" : "no such file");
  std::array<unsigned char, 24> h{};
  in.read(reinterpret_cast<char*>(h.data()), static_cast<std::streamsize>(h.size()));
  if (in.gcount() != static_cast<std::streamsize>(h.size()))
    throw InputError(file, "truncated PNG file");
  static constexpr std::array<unsigned char, 8> kSig{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!std::equal(kSig.begin(), kSig.end(), h.begin()) || h[12] != 'I' || h[13] != 'H' ||
      h[14] != 'D' || h[15] != 'R')
    throw InputError(file, "not a PNG file");
  auto be32 = [&](int at) {
    return (static_cast<std::uint32_t>(h[at]) << 24) |
           (static_cast<std::uint32_t>(h[at + 1]) << 16) |
           (static_cast<std::uint32_t>(h[at + 2]) << 8) | static_cast<std::uint32_t>(h[at + 3]);
  };
  const std::uint32_t w = be32(16), hh = be32(20);
  if (w == 0 || hh == 0 || w > (1u << 20) || hh > (1u << 20))
    throw InputError(file, "PNG has an invalid size");
  return {static_cast<int>(w), static_cast<int>(hh)};
}

std::string lowerExtension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

/// Depth in metres from a uint16 PNG or a numeric .npy of shape (H, W) or (H, W, 1).
DepthImage loadDepth(const fs::path& file, double scale) {
  const std::string ext = lowerExtension(file);
  if (ext == ".png") {
    const Image<std::uint16_t> raw = readPng16(file);
    // Every raw value's metres, computed once per thread and scale (the same expression per
    // value, so the same floats as a division per pixel).
    thread_local std::vector<float> metres;
    thread_local double metres_scale = 0;
    if (metres.empty() || metres_scale != scale) {
      metres.resize(65536);
      metres[0] = 0.0f;
      for (std::size_t v = 1; v < metres.size(); ++v)
        metres[v] = static_cast<float>(static_cast<double>(v) / scale);
      metres_scale = scale;
    }
    std::vector<float> px(raw.size());
    const std::uint16_t* src = raw.data();
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = metres[src[i]];
    return DepthImage(raw.width(), raw.height(), std::move(px));
  }
  if (ext == ".npy") {
    const NpyArray a = readNpy(file);
    const bool shape_ok = (a.shape.size() == 2 || (a.shape.size() == 3 && a.shape[2] == 1)) &&
                          a.shape[0] > 0 && a.shape[1] > 0 && a.shape[0] < (1u << 20) &&
                          a.shape[1] < (1u << 20);
    if (!shape_ok) throw InputError(file, "depth array must have shape (H, W) or (H, W, 1)");
    if (a.dtype == DType::Unicode) throw InputError(file, "depth array must be numeric");
    const std::vector<float> values = a.as<float>();
    DepthImage out(static_cast<int>(a.shape[1]), static_cast<int>(a.shape[0]));
    auto dst = out.pixels();
    for (std::size_t i = 0; i < values.size(); ++i) {
      const float v = values[i];
      dst[i] = (std::isfinite(v) && v > 0) ? static_cast<float>(v / scale) : 0.0f;
    }
    return out;
  }
  throw InputError(file, "unsupported depth file (expected .png or .npy)");
}

std::pair<int, int> depthSize(const fs::path& file) {
  if (lowerExtension(file) == ".png") return pngSize(file);
  const DepthImage d = loadDepth(file, 1.0);
  return {d.width(), d.height()};
}

class ListDataset final : public Dataset {
 public:
  ListDataset(DatasetSpec spec, const DatasetOptions& options)
      : spec_(std::move(spec)), options_(options) {
    if (spec_.frames.empty()) throw InputError(spec_.folder, "the dataset has no frames");
    for (std::size_t i = 0; i < spec_.frames.size(); i += static_cast<std::size_t>(options.stride))
      frames_.push_back(spec_.frames[i]);
    scale_ = options.depth_scale.value_or(spec_.depth_scale);
    if (!(std::isfinite(scale_) && scale_ > 0))
      throw InputError(spec_.folder, "depth scale must be a positive number");

    const auto [w, h] = depthSize(spec_.frames.front().depth);
    native_ = spec_.K;
    if (native_.width == 0 || native_.height == 0) {
      native_.width = w;
      native_.height = h;
    } else if (native_.width != w || native_.height != h) {
      native_ = native_.scaledTo(w, h);
    }
    int tw = options.width, th = options.height;
    if (tw == 0 && th == 0) {
      tw = w;
      th = h;
    } else if (th == 0) {
      th = std::max(1, static_cast<int>(std::lround(static_cast<double>(tw) * h / w)));
    } else if (tw == 0) {
      tw = std::max(1, static_cast<int>(std::lround(static_cast<double>(th) * w / h)));
    }
    target_ = (tw == w && th == h) ? native_ : native_.scaledTo(tw, th);

    if (!options.scene_cloud.empty()) {
      std::error_code ec;
      if (!fs::is_regular_file(options.scene_cloud, ec))
        throw InputError(options.scene_cloud, "no such file (scene cloud)");
      cloud_file_ = options.scene_cloud;
      own_cloud_ =
          !spec_.scene_cloud.empty() && fs::equivalent(options.scene_cloud, spec_.scene_cloud, ec);
    } else {
      cloud_file_ = spec_.scene_cloud;
      own_cloud_ = true;
    }
  }

  std::string format() const override { return spec_.format; }
  const fs::path& path() const override { return spec_.folder; }
  std::size_t frameCount() const override { return frames_.size(); }

  Frame frame(std::size_t i) const override { return frame(i, FrameParts::all()); }

  Frame frame(std::size_t i, FrameParts parts) const override {
    const FrameFiles& files = at(i);
    Frame f;
    f.index = i;
    f.id = files.id;
    f.pose = files.pose;
    f.K = target_;
    if (parts.depth) {
      DepthImage depth = loadDepth(files.depth, scale_);
      if (depth.width() != native_.width || depth.height() != native_.height)
        throw InputError(files.depth,
                         fmt::format("depth image is {}×{}, the dataset's are {}×{}", depth.width(),
                                     depth.height(), native_.width, native_.height));
      if (depth.width() != target_.width || depth.height() != target_.height)
        depth = resizeNearest(depth, target_.width, target_.height);
      f.depth = std::move(depth);
    }
    if (parts.color) {
      ColorImage color = readColorImage(files.color);
      if (color.empty()) throw InputError(files.color, "empty image");
      if (color.width() != target_.width || color.height() != target_.height)
        color = resizeBilinear(color, target_.width, target_.height);
      f.color = std::move(color);
    }
    return f;
  }

  Pose pose(std::size_t i) const override { return at(i).pose; }
  Intrinsics intrinsics() const override { return target_; }
  double depthScale() const override { return scale_; }
  bool hasSceneCloud() const override { return !cloud_file_.empty(); }
  fs::path sceneCloudFile() const override { return cloud_file_; }

  const PointCloud& sceneCloud(Progress* progress) const override {
    std::lock_guard lock(cloud_mutex_);
    if (!cloud_) {
      if (!cloud_file_.empty()) {
        PlyMesh mesh = readPly(cloud_file_);
        if (mesh.cloud.empty()) throw InputError(cloud_file_, "the scene cloud has no vertices");
        cloud_ = std::move(mesh.cloud);
      } else {
        cloud_ = fuseDepthFrames(*this, options_.fusion_voxel, options_.max_fusion_depth, progress);
      }
    }
    return *cloud_;
  }

  std::optional<GroundTruth> groundTruth() const override {
    if (!spec_.ground_truth || !own_cloud_) return std::nullopt;
    const std::size_t count = sceneCloud(nullptr).size();
    std::lock_guard lock(gt_mutex_);
    if (!gt_) gt_ = spec_.ground_truth(count);
    return *gt_;
  }

 private:
  const FrameFiles& at(std::size_t i) const {
    if (i >= frames_.size())
      throw std::out_of_range(fmt::format("frame {} of a dataset of {} frames", i, frames_.size()));
    return frames_[i];
  }

  DatasetSpec spec_;
  DatasetOptions options_;
  std::vector<FrameFiles> frames_;
  Intrinsics native_, target_;
  double scale_ = 1000.0;
  fs::path cloud_file_;
  bool own_cloud_ = true;
  mutable std::mutex cloud_mutex_, gt_mutex_;
  mutable std::optional<PointCloud> cloud_;
  mutable std::optional<std::optional<GroundTruth>> gt_;
};

const std::vector<Reader>& readers() {
  static const std::vector<Reader> all{manifestReader(), scannetReader(), replicaReader(),
                                       tumReader(),      redwoodReader(), hm3dReader()};
  return all;
}

void validateOptions(const DatasetOptions& o) {
  auto fail = [](const std::string& m) { throw InputError("dataset options: " + m); };
  if (o.stride < 1) fail(fmt::format("stride must be at least 1 (got {})", o.stride));
  if (o.width < 0 || o.height < 0) fail("width and height must not be negative");
  if (o.depth_scale && !(std::isfinite(*o.depth_scale) && *o.depth_scale > 0))
    fail("depth scale must be a positive number");
  if (!(std::isfinite(o.fusion_voxel) && o.fusion_voxel > 0))
    fail("fusion voxel must be a positive number");
  if (!(std::isfinite(o.max_fusion_depth) && o.max_fusion_depth >= 0))
    fail("maximum fusion depth must be zero or positive");
}

}  // namespace

std::unique_ptr<Dataset> makeDataset(DatasetSpec spec, const DatasetOptions& options) {
  return std::make_unique<ListDataset>(std::move(spec), options);
}

}  // namespace detail

namespace fs = std::filesystem;

const std::vector<std::string>& datasetFormats() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& r : detail::readers()) out.push_back(r.name);
    return out;
  }();
  return names;
}

std::string detectDatasetFormat(const std::filesystem::path& folder) {
  std::error_code ec;
  if (fs::is_regular_file(folder, ec))
    return folder.extension() == ".json" ? "manifest" : std::string{};
  if (!fs::is_directory(folder, ec)) return {};
  for (const auto& r : detail::readers())
    if (r.detect(folder)) return r.name;
  return {};
}

namespace {

std::unique_ptr<Dataset> openDatasetLayout(const std::filesystem::path& folder, const DatasetOptions& options) {
  detail::validateOptions(options);
  std::error_code ec;
  if (!fs::exists(folder, ec)) throw InputError(folder, "no such folder");
  const auto& all = detail::readers();
  std::string name = options.format;
  if (name.empty()) {
    name = detectDatasetFormat(folder);
    if (name.empty()) {
      if (!fs::is_directory(folder, ec)) throw InputError(folder, "not a folder");
      std::string looked;
      for (const auto& r : all)
        looked += fmt::format("{}  {}: {}", looked.empty() ? "" : "\n", r.name, r.looks_for);
      throw InputError(folder, "no supported dataset layout found; looked for\n" + looked);
    }
  }
  auto it = std::find_if(all.begin(), all.end(), [&](const auto& r) { return r.name == name; });
  if (it == all.end()) {
    std::string known;
    for (const auto& r : all) known += (known.empty() ? "" : ", ") + r.name;
    throw InputError(fmt::format("unknown dataset format '{}' (known: {})", name, known));
  }
  return detail::makeDataset(it->read(folder, options), options);
}

}  // namespace

std::unique_ptr<Dataset> openDataset(const std::filesystem::path& folder,
                                     const DatasetOptions& options) {
  // A path the system refuses (too long a name, a file where a folder should be) is bad input.
  try {
    return openDatasetLayout(folder, options);
  } catch (const fs::filesystem_error& e) {
    throw InputError(e.path1().empty() ? folder : e.path1(), e.code().message());
  }
}

std::string sceneNameOf(const fs::path& folder) {
  fs::path p = folder.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..")
    throw InputError(folder, "cannot name a scene after this folder");
  return name;
}

}  // namespace og
