// Without libtorch (OG_WITH_TORCH=OFF): loading a TorchScript model says how to get one.
#include "og/core/error.hpp"
#include "og/perception/clip_model.hpp"
#include "og/perception/segmenter.hpp"

namespace og {
namespace {

[[noreturn]] void noTorch(const std::filesystem::path& what) {
  const std::string problem =
      "this octree-graph was built without libtorch; rebuild with -DOG_WITH_TORCH=ON (Debian "
      "package libtorch-dev) to use TorchScript models";
  if (what.empty()) throw InputError(problem);
  throw InputError(what, problem);
}

}  // namespace

struct ClipImageEncoder::Impl {};
struct TorchScriptTextEncoder::Impl {};

ClipImageEncoder::ClipImageEncoder(const std::filesystem::path& model_dir, const ClipRuntimeConfig&) {
  noTorch(model_dir);
}
ClipImageEncoder::~ClipImageEncoder() = default;
ClipImageEncoder::ClipImageEncoder(ClipImageEncoder&&) noexcept = default;
ClipImageEncoder& ClipImageEncoder::operator=(ClipImageEncoder&&) noexcept = default;
const ClipModelInfo& ClipImageEncoder::info() const { noTorch({}); }
std::size_t ClipImageEncoder::dim() const { noTorch({}); }
FeatureMatrix ClipImageEncoder::encodeImages(std::span<const ColorImage>) const { noTorch({}); }
FeatureMatrix ClipImageEncoder::encodeMasks(const ColorImage&, std::span<const MaskImage>) const {
  noTorch({});
}

TorchScriptTextEncoder::TorchScriptTextEncoder(const std::filesystem::path& model_dir,
                                               const ClipRuntimeConfig&) {
  noTorch(model_dir);
}
TorchScriptTextEncoder::~TorchScriptTextEncoder() = default;
std::string TorchScriptTextEncoder::name() const { noTorch({}); }
std::size_t TorchScriptTextEncoder::dim() const { noTorch({}); }
FeatureMatrix TorchScriptTextEncoder::encode(const std::vector<std::string>&) const { noTorch({}); }

std::unique_ptr<Segmenter> loadTorchScriptSegmenter(const std::filesystem::path& file, int) {
  noTorch(file);
}

bool torchAvailable() noexcept { return false; }

}  // namespace og
