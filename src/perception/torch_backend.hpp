#pragma once
// The libtorch plugin's interface (private): libog_torch.so is loaded with dlopen on the first
// TorchScript model, so programs that never run one never pay libtorch's start-up.
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "og/perception/clip_model.hpp"
#include "og/perception/segmenter.hpp"

namespace og::detail {

/// A loaded CLIP image tower (shape-checked at load).
class ImageTower {
 public:
  virtual ~ImageTower() = default;
  virtual const ClipModelInfo& info() const = 0;
  virtual FeatureMatrix encodeImages(std::span<const ColorImage> crops) const = 0;
};

/// A loaded CLIP text tower with its tokenizer.
class TextTower {
 public:
  virtual ~TextTower() = default;
  virtual const ClipModelInfo& info() const = 0;
  virtual FeatureMatrix encode(const std::vector<std::string>& texts) const = 0;
};

/// What the plugin provides.
struct TorchBackend {
  std::unique_ptr<ImageTower> (*image)(const std::filesystem::path& model_dir,
                                       const ClipRuntimeConfig& config) = nullptr;
  std::unique_ptr<TextTower> (*text)(const std::filesystem::path& model_dir,
                                     const ClipRuntimeConfig& config) = nullptr;
  std::unique_ptr<Segmenter> (*segmenter)(const std::filesystem::path& file, int threads) = nullptr;
};

/// The plugin, loaded once ($OG_TORCH_PLUGIN, beside the program in ../lib/octree-graph/, or
/// the build tree's). InputError when this build has no libtorch or the plugin cannot load.
const TorchBackend& torchBackend();

}  // namespace og::detail

/// Exported by libog_torch.so: fills the backend's function pointers.
extern "C" void og_torch_backend(og::detail::TorchBackend* out);
