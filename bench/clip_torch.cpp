// TorchScript CLIP throughput: mask crops per second through a ViT-B/32-sized image tower with
// random weights (224², patch 32, width 768, 12 layers, 12 heads, 512-d), with 1 and 2 intra-op
// threads; and the crop + normalisation step alone. items_per_second = crops per second.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "../tests/perception/tiny_clip_torch.hpp"
#include "og/perception/clip_model.hpp"

namespace {

const std::filesystem::path& vitB32Dir() {
  static const std::filesystem::path dir = [] {
    og::testing::TinyClipSpec spec;
    spec.image_size = 224;
    spec.patch = 32;
    spec.width = 768;
    spec.layers = 12;
    spec.heads = 12;
    spec.text_width = 64;  // the text tower is not measured here
    spec.text_layers = 1;
    spec.embed_dim = 512;
    const auto d = std::filesystem::temp_directory_path() / "og-bench-vitb32";
    if (!std::filesystem::exists(d / "clip.json"))
      og::testing::writeClipModelDir(d, og::testing::makeTinyClip(spec),
                                     std::filesystem::path(OG_DATA_DIR) /
                                         "clip/bpe_simple_vocab_16e6.txt.gz");
    return d;
  }();
  return dir;
}

std::vector<og::MaskImage> masksOf(int w, int h, int n) {
  std::vector<og::MaskImage> masks;
  for (int k = 0; k < n; ++k) {
    og::MaskImage m(w, h);
    const int x0 = (k * 53) % (w - 120), y0 = (k * 37) % (h - 100);
    for (int y = y0; y < y0 + 60 + k % 40; ++y)
      for (int x = x0; x < x0 + 80 + k % 40; ++x) m(x, y) = 1;
    masks.push_back(std::move(m));
  }
  return masks;
}

og::ColorImage frameImage() {
  og::ColorImage image(640, 480);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x)
      image(x, y) = og::Rgb8{static_cast<std::uint8_t>(x), static_cast<std::uint8_t>(y),
                             static_cast<std::uint8_t>(x ^ y)};
  return image;
}

void BM_ClipViTB32Crops(benchmark::State& state) {
  og::ClipRuntimeConfig config;
  config.threads = static_cast<int>(state.range(0));
  config.batch_size = 16;
  const og::ClipImageEncoder encoder(vitB32Dir(), config);
  const og::ColorImage image = frameImage();
  const auto masks = masksOf(640, 480, 16);
  for (auto _ : state) benchmark::DoNotOptimize(encoder.encodeMasks(image, masks));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(masks.size()));
}
BENCHMARK(BM_ClipViTB32Crops)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CropMask(benchmark::State& state) {
  og::ClipModelInfo info;
  const og::ColorImage image = frameImage();
  const auto masks = masksOf(640, 480, 16);
  for (auto _ : state)
    for (const auto& m : masks) benchmark::DoNotOptimize(og::cropMask(image, m, info, {}));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(masks.size()));
}
BENCHMARK(BM_CropMask)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
