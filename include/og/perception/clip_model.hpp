#pragma once
// CLIP image and text encoders exported as TorchScript (tools/export_clip.py), and mask crops.
// The models run in the libtorch plugin (libog_torch.so, built with OG_WITH_TORCH), loaded on
// the first model; without it, loading a model throws InputError saying so.
#include <array>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "og/core/feature_matrix.hpp"
#include "og/core/image.hpp"
#include "og/perception/text_encoder.hpp"

namespace og {

/// clip.json in a model folder: what the two TorchScript files expect and return.
struct ClipModelInfo {
  std::string name;                          ///< e.g. "ViT-B-32/openai"
  std::filesystem::path image_model;         ///< TorchScript: float (B,3,S,S) → (B,D)
  std::filesystem::path text_model;          ///< TorchScript: int64 (B,L) tokens → (B,D)
  std::filesystem::path vocabulary;  ///< CLIP BPE merges (bpe_simple_vocab_16e6.txt.gz); empty: built in
  int image_size = 224;                      ///< S
  std::array<float, 3> mean{0.48145466f, 0.4578275f, 0.40821073f};  ///< per RGB channel, 0..1
  std::array<float, 3> std{0.26862954f, 0.26130258f, 0.27577711f};
  int context_length = 77;                   ///< L
  int embed_dim = 512;                       ///< D
  bool normalize = true;                     ///< L2-normalise outputs (the models may not)
};

/// Reads DIR/clip.json; paths in it are relative to DIR. InputError on a missing file or key.
ClipModelInfo loadClipModelInfo(const std::filesystem::path& dir);

/// How a mask becomes the encoder's input image.
struct MaskCropConfig {
  double padding = 0.1;         ///< the mask's bbox grows by this share of its side on each side
  int min_side = 8;             ///< bbox side at least this many pixels (around the centre)
  /// Pixels outside the mask: "mean" (the model's mean colour, 0 after normalisation),
  /// "black", or "keep" (the image as it is).
  std::string background = "mean";
  template <class V>
  void fields(V& v) {
    v("padding", padding);
    v("min_side", min_side);
    v("background", background);
  }
  void validate() const;
};

/// The crop of one mask as an S×S colour image: bbox + padding, clipped to the image, the
/// background filled, padded to a square with the fill colour (centred), bilinearly resized.
ColorImage cropMask(const ColorImage& image, const MaskImage& mask, const ClipModelInfo& info,
                    const MaskCropConfig& config);

/// Runtime settings of the TorchScript encoders.
struct ClipRuntimeConfig {
  int threads = 0;       ///< intra-op threads; 0 = all hardware threads
  int batch_size = 32;   ///< crops per forward pass
  MaskCropConfig crop;
  template <class V>
  void fields(V& v) {
    v("threads", threads);
    v("batch_size", batch_size);
    v("crop", crop);
  }
  void validate() const;
};

/// The image tower. Checks at load that the model maps (1,3,S,S) to (1,D) as clip.json says.
class ClipImageEncoder {
 public:
  ClipImageEncoder(const std::filesystem::path& model_dir, const ClipRuntimeConfig& config = {});
  ~ClipImageEncoder();
  ClipImageEncoder(ClipImageEncoder&&) noexcept;
  ClipImageEncoder& operator=(ClipImageEncoder&&) noexcept;

  const ClipModelInfo& info() const;
  std::size_t dim() const;
  /// Features of S×S crops (rows in order), in batches.
  FeatureMatrix encodeImages(std::span<const ColorImage> crops) const;
  /// Features of masks of one image: cropMask then encodeImages. Empty masks are an error.
  FeatureMatrix encodeMasks(const ColorImage& image, std::span<const MaskImage> masks) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The text tower behind the TextEncoder interface: CLIP tokenizer + TorchScript model.
class TorchScriptTextEncoder : public TextEncoder {
 public:
  explicit TorchScriptTextEncoder(const std::filesystem::path& model_dir,
                                  const ClipRuntimeConfig& config = {});
  ~TorchScriptTextEncoder() override;
  std::string name() const override;
  std::size_t dim() const override;
  FeatureMatrix encode(const std::vector<std::string>& texts) const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// True when the libtorch plugin loads (a build with OG_WITH_TORCH).
bool torchAvailable() noexcept;

}  // namespace og
