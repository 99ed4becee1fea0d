// ClipImageEncoder, TorchScriptTextEncoder and TorchScript mask models, forwarding to the
// libtorch plugin (clip_model_torch.cpp), which is loaded on first use.
#include <dlfcn.h>
#include <unistd.h>

#include <mutex>

#include "og/core/error.hpp"
#include "og/core/resources.hpp"
#include "og/perception/clip_model.hpp"
#include "og/perception/segmenter.hpp"
#include "torch_backend.hpp"

namespace og {
namespace detail {
namespace {

[[maybe_unused]] const char* kNoTorch =
    "this octree-graph was built without libtorch; rebuild with -DOG_WITH_TORCH=ON (Debian "
    "package libtorch-dev) to use TorchScript models";

std::vector<std::filesystem::path> pluginCandidates() {
  std::vector<std::filesystem::path> out;
  if (const char* env = std::getenv("OG_TORCH_PLUGIN"); env && *env) out.emplace_back(env);
  if (const auto exe = runningProgram(); !exe.empty())
    out.push_back(exe.parent_path().parent_path() / "lib/octree-graph/libog_torch.so");
#ifdef OG_TORCH_PLUGIN_PATH
  out.emplace_back(OG_TORCH_PLUGIN_PATH);
#endif
  return out;
}

struct Loaded {
  TorchBackend backend;
  std::string error;
};

Loaded load() {
  Loaded out;
#ifndef OG_TORCH_PLUGIN_PATH
  if (!std::getenv("OG_TORCH_PLUGIN")) {
    out.error = kNoTorch;
    return out;
  }
#endif
  std::string tried;
  for (const auto& path : pluginCandidates()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      tried += (tried.empty() ? "" : ", ") + path.string() + " (missing)";
      continue;
    }
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char* e = dlerror();
      tried += (tried.empty() ? "" : ", ") + path.string() + " (" + (e ? e : "cannot load") + ")";
      continue;
    }
    auto* fill = reinterpret_cast<void (*)(TorchBackend*)>(dlsym(handle, "og_torch_backend"));
    if (!fill) {
      tried += (tried.empty() ? "" : ", ") + path.string() + " (not an octree-graph plugin)";
      continue;
    }
    fill(&out.backend);
    return out;  // the plugin stays loaded for the life of the process
  }
  out.error = "cannot load the libtorch plugin libog_torch.so: tried " + tried;
  return out;
}

}  // namespace

const TorchBackend& torchBackend() {
  static const Loaded loaded = load();
  if (!loaded.backend.image) throw InputError(loaded.error);
  return loaded.backend;
}

}  // namespace detail

struct ClipImageEncoder::Impl {
  std::unique_ptr<detail::ImageTower> tower;
  MaskCropConfig crop;
};

ClipImageEncoder::ClipImageEncoder(const std::filesystem::path& model_dir,
                                   const ClipRuntimeConfig& config)
    : impl_(std::make_unique<Impl>()) {
  config.validate();
  impl_->crop = config.crop;
  impl_->tower = detail::torchBackend().image(model_dir, config);
}
ClipImageEncoder::~ClipImageEncoder() = default;
ClipImageEncoder::ClipImageEncoder(ClipImageEncoder&&) noexcept = default;
ClipImageEncoder& ClipImageEncoder::operator=(ClipImageEncoder&&) noexcept = default;

const ClipModelInfo& ClipImageEncoder::info() const { return impl_->tower->info(); }
std::size_t ClipImageEncoder::dim() const { return static_cast<std::size_t>(info().embed_dim); }

FeatureMatrix ClipImageEncoder::encodeImages(std::span<const ColorImage> crops) const {
  return impl_->tower->encodeImages(crops);
}

FeatureMatrix ClipImageEncoder::encodeMasks(const ColorImage& image,
                                            std::span<const MaskImage> masks) const {
  std::vector<ColorImage> crops;
  crops.reserve(masks.size());
  for (const MaskImage& m : masks) crops.push_back(cropMask(image, m, info(), impl_->crop));
  return encodeImages(crops);
}

struct TorchScriptTextEncoder::Impl {
  std::unique_ptr<detail::TextTower> tower;
  std::filesystem::path dir;
};

TorchScriptTextEncoder::TorchScriptTextEncoder(const std::filesystem::path& model_dir,
                                               const ClipRuntimeConfig& config)
    : impl_(std::make_unique<Impl>()) {
  config.validate();
  std::error_code ec;
  impl_->dir = std::filesystem::absolute(model_dir, ec).lexically_normal();
  impl_->tower = detail::torchBackend().text(model_dir, config);
}
TorchScriptTextEncoder::~TorchScriptTextEncoder() = default;

std::string TorchScriptTextEncoder::name() const { return "torchscript:" + impl_->dir.string(); }
std::size_t TorchScriptTextEncoder::dim() const {
  return static_cast<std::size_t>(impl_->tower->info().embed_dim);
}
FeatureMatrix TorchScriptTextEncoder::encode(const std::vector<std::string>& texts) const {
  return impl_->tower->encode(texts);
}

std::unique_ptr<Segmenter> loadTorchScriptSegmenter(const std::filesystem::path& file, int threads) {
  return detail::torchBackend().segmenter(file, threads);
}

bool torchAvailable() noexcept {
  try {
    detail::torchBackend();
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace og
