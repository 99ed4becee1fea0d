// The TorchScript encoders against tiny CLIP-shaped models the test builds, checked against the
// same computation done directly with tensor ops.
#include <gtest/gtest.h>

#include <fstream>

#include "og/core/error.hpp"
#include "og/perception/clip_model.hpp"
#include "og/perception/clip_tokenizer.hpp"
#include "og/perception/segmenter.hpp"
#include "testing.hpp"
#include "tiny_clip_torch.hpp"

namespace og {
namespace {

const std::filesystem::path& vocabulary() {
  static const auto p = testing::dataDir() / "clip/bpe_simple_vocab_16e6.txt.gz";
  return p;
}

struct TinyModelDir {
  testing::TempDir dir;
  testing::TinyClip model = testing::makeTinyClip();
  TinyModelDir() { testing::writeClipModelDir(dir.path(), model, vocabulary()); }
};

const TinyModelDir& tinyModel() {
  static const TinyModelDir m;
  return m;
}

/// What the encoder must feed the model for a crop: (x/255 − mean)/std, planar RGB.
torch::Tensor normalised(const ColorImage& crop, const ClipModelInfo& info) {
  torch::Tensor t = torch::empty({1, 3, crop.height(), crop.width()});
  for (int y = 0; y < crop.height(); ++y)
    for (int x = 0; x < crop.width(); ++x) {
      const Rgb8 p = crop(x, y);
      const float v[3] = {float(p.r), float(p.g), float(p.b)};
      for (int c = 0; c < 3; ++c)
        t[0][c][y][x] = (v[c] / 255.0f - info.mean[c]) / info.std[c];
    }
  return t;
}

std::vector<float> unitRow(const torch::Tensor& row) {
  const torch::Tensor r = row / row.norm();
  return std::vector<float>(r.data_ptr<float>(), r.data_ptr<float>() + r.numel());
}

void expectNear(std::span<const float> a, const std::vector<float>& b, float tol = 1e-4f) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], tol) << "at " << i;
}

ColorImage patternImage(int w, int h, int seed) {
  ColorImage image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      image(x, y) = Rgb8{static_cast<std::uint8_t>((x * 7 + seed * 31) % 256),
                         static_cast<std::uint8_t>((y * 11 + seed * 17) % 256),
                         static_cast<std::uint8_t>((x * y + seed) % 256)};
  return image;
}

TEST(ClipImageEncoder, MatchesTheDirectComputationInBatches) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const TinyModelDir& m = tinyModel();
  ClipRuntimeConfig config;
  config.batch_size = 2;  // 5 crops → batches of 2, 2, 1
  config.threads = 1;
  const ClipImageEncoder encoder(m.dir.path(), config);
  EXPECT_EQ(encoder.dim(), 16u);
  std::vector<ColorImage> crops;
  for (int k = 0; k < 5; ++k) crops.push_back(patternImage(32, 32, k));
  const FeatureMatrix features = encoder.encodeImages(crops);
  ASSERT_EQ(features.rows(), 5u);
  torch::NoGradGuard no_grad;
  for (int k = 0; k < 5; ++k) {
    const torch::Tensor ref =
        testing::referenceImage(m.model.spec, m.model.image, normalised(crops[k], encoder.info()));
    expectNear(features.row(k), unitRow(ref[0]));
  }
}

TEST(ClipImageEncoder, EncodesMasksThroughTheirCrops) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const TinyModelDir& m = tinyModel();
  const ClipImageEncoder encoder(m.dir.path());
  const ColorImage image = patternImage(80, 60, 3);
  std::vector<MaskImage> masks(2, MaskImage(80, 60));
  for (int y = 10; y < 30; ++y)
    for (int x = 5; x < 45; ++x) masks[0](x, y) = 1;
  for (int y = 35; y < 55; ++y)
    for (int x = 50; x < 70; ++x) masks[1](x, y) = 1;
  const FeatureMatrix features = encoder.encodeMasks(image, masks);
  ASSERT_EQ(features.rows(), 2u);
  torch::NoGradGuard no_grad;
  for (int k = 0; k < 2; ++k) {
    const ColorImage crop = cropMask(image, masks[k], encoder.info(), MaskCropConfig{});
    const torch::Tensor ref =
        testing::referenceImage(m.model.spec, m.model.image, normalised(crop, encoder.info()));
    expectNear(features.row(k), unitRow(ref[0]));
  }
  EXPECT_THROW(encoder.encodeMasks(image, std::vector<MaskImage>{MaskImage(80, 60)}), InputError);
}

TEST(TorchScriptTextEncoder, MatchesTheDirectComputationOnClipTokens) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const TinyModelDir& m = tinyModel();
  const TorchScriptTextEncoder encoder(m.dir.path());
  EXPECT_EQ(encoder.dim(), 16u);
  EXPECT_EQ(encoder.name().rfind("torchscript:", 0), 0u);
  const std::vector<std::string> texts{"a chair", "the table next to the door", "a chair"};
  const FeatureMatrix features = encoder.encode(texts);
  ASSERT_EQ(features.rows(), 3u);
  const ClipTokenizer tokenizer(vocabulary());
  torch::NoGradGuard no_grad;
  for (std::size_t k = 0; k < texts.size(); ++k) {
    const auto ids = tokenizer.tokenize(texts[k]);
    const torch::Tensor tokens =
        torch::tensor(std::vector<int64_t>(ids.begin(), ids.end()), torch::kInt64).reshape({1, 77});
    expectNear(features.row(k), unitRow(testing::referenceText(m.model.spec, m.model.text, tokens)[0]));
  }
  // Same text, same row; different texts differ.
  expectNear(features.row(0), std::vector<float>(features.row(2).begin(), features.row(2).end()), 1e-6f);
  EXPECT_LT(dot(features.row(0), features.row(1)), 0.999f);
}

TEST(ClipModels, MismatchedModelsAreClearErrors) {
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  testing::TempDir dir;
  testing::TinyClip model = testing::makeTinyClip();
  testing::writeClipModelDir(dir.path(), model, vocabulary());
  const auto json = dir.path() / "clip.json";
  std::string text = testing::readFileBytes(json);

  // Wrong embedding size in clip.json.
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    testing::writeFileBytes(json, t);
  };
  replaced("\"embed_dim\": 16", "\"embed_dim\": 512");
  std::string e = testing::inputErrorOf([&] { ClipImageEncoder enc(dir.path()); });
  EXPECT_NE(e.find("image.pt"), std::string::npos) << e;
  EXPECT_NE(e.find("(1,16)"), std::string::npos) << e;
  EXPECT_NE(e.find("embed_dim 512"), std::string::npos) << e;
  e = testing::inputErrorOf([&] { TorchScriptTextEncoder enc(dir.path()); });
  EXPECT_NE(e.find("text.pt"), std::string::npos) << e;

  // Wrong input size: the positional embedding does not fit a 64×64 image.
  replaced("\"image_size\": 32", "\"image_size\": 64");
  e = testing::inputErrorOf([&] { ClipImageEncoder enc(dir.path()); });
  EXPECT_NE(e.find("image.pt: fails on image_size 64"), std::string::npos) << e;

  // Not a TorchScript file at all.
  testing::writeFileBytes(json, text);
  testing::writeFileBytes(dir.path() / "image.pt", "not a zip");
  e = testing::inputErrorOf([&] { ClipImageEncoder enc(dir.path()); });
  EXPECT_NE(e.find("image.pt: not a TorchScript model"), std::string::npos) << e;
}

/// A mask model: the pixels brighter than 128 (red channel) as one mask, the rest as another.
std::filesystem::path writeThresholdMaskModel(const std::filesystem::path& dir) {
  torch::jit::Module m("Threshold");
  m.define(R"(
def forward(self, image):
    r = image[0, 0].float()
    bright = r > 128.0
    masks = torch.stack([bright, bright.logical_not()], 0)
    return masks, torch.tensor([0.9, 0.4])
)");
  const auto file = dir / "masks.pt";
  m.save(file.string());
  return file;
}

TEST(TorchScriptSegmenter, RunsAnExportedMaskModel) {
  testing::TempDir dir;
  const auto segmenter = loadTorchScriptSegmenter(writeThresholdMaskModel(dir.path()), 1);
  Frame frame;
  frame.color = ColorImage(6, 4, Rgb8{10, 0, 0});
  for (int y = 0; y < 4; ++y) frame.color(0, y) = frame.color(1, y) = Rgb8{200, 0, 0};
  const SegmentedMasks out = segmenter->segment(frame);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out.scores[0], 0.9f);
  EXPECT_FLOAT_EQ(out.scores[1], 0.4f);
  EXPECT_EQ(out.masks[0](0, 0), 1);
  EXPECT_EQ(out.masks[0](2, 0), 0);
  EXPECT_EQ(out.masks[1](2, 3), 1);
  std::size_t area = 0;
  for (auto v : out.masks[0].pixels()) area += v;
  EXPECT_EQ(area, 8u);
}

TEST(TorchScriptSegmenter, ModelsBreakingTheContractAreClearErrors) {
  testing::TempDir dir;
  torch::jit::Module m("Wrong");
  m.define(R"(
def forward(self, image):
    return torch.zeros([2, 3, 3])
)");
  m.save((dir.path() / "wrong.pt").string());
  Frame frame;
  frame.color = ColorImage(6, 4);
  const auto segmenter = loadTorchScriptSegmenter(dir.path() / "wrong.pt");
  const std::string e = testing::inputErrorOf([&] { segmenter->segment(frame); });
  EXPECT_NE(e.find("wrong.pt: forward must return a tuple (masks, scores)"), std::string::npos) << e;
  EXPECT_NE(testing::inputErrorOf([&] { loadTorchScriptSegmenter(dir.path() / "absent.pt"); }).find("absent.pt"),
            std::string::npos);
}

}  // namespace
}  // namespace og
