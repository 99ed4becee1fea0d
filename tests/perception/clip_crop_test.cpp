// Mask crops and clip.json: the parts of the CLIP encoders that need no libtorch.
#include <gtest/gtest.h>

#include <fstream>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/perception/clip_model.hpp"
#include "og/perception/segmenter.hpp"
#include "testing.hpp"

namespace og {
namespace {

ClipModelInfo infoOfSize(int s) {
  ClipModelInfo info;
  info.image_size = s;
  return info;
}

TEST(CropMask, SquareMaskWithoutPaddingIsTheMaskedRegionResized) {
  ColorImage image(20, 10, Rgb8{10, 20, 30});
  MaskImage mask(20, 10);
  for (int y = 2; y < 6; ++y)
    for (int x = 4; x < 8; ++x) {
      mask(x, y) = 1;
      image(x, y) = Rgb8{200, 100, 50};
    }
  MaskCropConfig config;
  config.padding = 0;
  config.min_side = 1;
  const ColorImage crop = cropMask(image, mask, infoOfSize(8), config);
  ASSERT_EQ(crop.width(), 8);
  ASSERT_EQ(crop.height(), 8);
  for (const Rgb8& p : crop.pixels()) EXPECT_EQ(p, (Rgb8{200, 100, 50}));
}

TEST(CropMask, BackgroundIsTheModelMeanAndTheCropIsCentredOnASquare) {
  ColorImage image(10, 10, Rgb8{0, 0, 0});
  MaskImage mask(10, 10);
  for (int x = 2; x < 6; ++x) {  // a 4×2 bar at y = 4, 5
    mask(x, 4) = mask(x, 5) = 1;
    image(x, 4) = image(x, 5) = Rgb8{255, 255, 255};
  }
  MaskCropConfig config;
  config.padding = 0;
  config.min_side = 1;
  const ClipModelInfo info = infoOfSize(4);
  const ColorImage crop = cropMask(image, mask, info, config);
  // 4×2 padded to 4×4 with one fill row above and below; resizing 4 → 4 keeps pixels.
  const Rgb8 mean{123, 117, 104};  // CLIP's mean × 255, rounded
  for (int x = 0; x < 4; ++x) {
    EXPECT_EQ(crop(x, 0), mean);
    EXPECT_EQ(crop(x, 1), (Rgb8{255, 255, 255}));
    EXPECT_EQ(crop(x, 2), (Rgb8{255, 255, 255}));
    EXPECT_EQ(crop(x, 3), mean);
  }
  config.background = "black";
  EXPECT_EQ(cropMask(image, mask, info, config)(0, 0), (Rgb8{0, 0, 0}));
}

TEST(CropMask, PaddingKeepsContextOnlyWhenAskedAndClipsAtTheBorder) {
  ColorImage image(10, 10, Rgb8{50, 60, 70});
  MaskImage mask(10, 10);
  mask(0, 0) = mask(1, 0) = mask(0, 1) = mask(1, 1) = 1;  // 2×2 in the corner
  MaskCropConfig config;
  config.padding = 0.5;  // one pixel each side, clipped at x, y < 0
  config.min_side = 1;
  config.background = "keep";
  const ColorImage crop = cropMask(image, mask, infoOfSize(3), config);
  for (const Rgb8& p : crop.pixels()) EXPECT_EQ(p, (Rgb8{50, 60, 70}));
  config.background = "mean";
  const ColorImage masked = cropMask(image, mask, infoOfSize(3), config);
  EXPECT_EQ(masked(0, 0), (Rgb8{50, 60, 70}));
  EXPECT_EQ(masked(2, 2), (Rgb8{123, 117, 104}));
}

TEST(CropMask, EmptyOrMismatchedMasksAreErrors) {
  ColorImage image(8, 8);
  EXPECT_THROW(cropMask(image, MaskImage(8, 8), infoOfSize(4), {}), InputError);
  EXPECT_THROW(cropMask(image, MaskImage(4, 8, 1), infoOfSize(4), {}), InputError);
}

TEST(ClipConfigs, ValidateRejectsBadValues) {
  MaskCropConfig crop;
  crop.background = "grey";
  EXPECT_THROW(crop.validate(), ConfigError);
  ClipRuntimeConfig runtime;
  runtime.batch_size = 0;
  EXPECT_THROW(runtime.validate(), ConfigError);
  const ClipRuntimeConfig loaded = loadConfig<ClipRuntimeConfig>(
      nlohmann::json::parse(R"({"threads": 2, "crop": {"padding": 0.2}})"), "clip.json");
  EXPECT_EQ(loaded.threads, 2);
  EXPECT_DOUBLE_EQ(loaded.crop.padding, 0.2);
  EXPECT_THROW(loadConfig<ClipRuntimeConfig>(nlohmann::json::parse(R"({"thread": 2})"), "c.json"),
               InputError);
}

void writeText(const std::filesystem::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(ClipModelInfo, ReadsClipJsonAndNamesMissingPieces) {
  testing::TempDir dir;
  const auto d = dir.path();
  writeText(d / "image.pt", "x");
  writeText(d / "text.pt", "x");
  writeText(d / "vocab.txt.gz", "x");
  writeText(d / "clip.json", R"({"image_model": "image.pt", "text_model": "text.pt",
    "vocabulary": "vocab.txt.gz", "image_size": 224, "embed_dim": 512, "name": "ViT-B-32"})");
  const ClipModelInfo info = loadClipModelInfo(d);
  EXPECT_EQ(info.name, "ViT-B-32");
  EXPECT_EQ(info.image_size, 224);
  EXPECT_EQ(info.embed_dim, 512);
  EXPECT_EQ(info.context_length, 77);
  EXPECT_EQ(info.image_model, d / "image.pt");
  EXPECT_EQ(info.vocabulary, d / "vocab.txt.gz");
  // Without "vocabulary" the tokenizer uses the one compiled in.
  writeText(d / "clip.json", R"({"image_model": "image.pt", "text_model": "text.pt",
    "image_size": 224, "embed_dim": 512})");
  EXPECT_TRUE(loadClipModelInfo(d).vocabulary.empty());

  auto expectError = [&](const std::string& json, const std::string& needle) {
    writeText(d / "clip.json", json);
    try {
      loadClipModelInfo(d);
      ADD_FAILURE() << "accepted " << json;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("clip.json"), std::string::npos) << e.what();
    }
  };
  expectError(R"({"image_model": "image.pt", "text_model": "text.pt", "vocabulary": "vocab.txt.gz",
    "embed_dim": 512})", "image_size");
  expectError(R"({"image_model": "nope.pt", "text_model": "text.pt", "vocabulary": "vocab.txt.gz",
    "image_size": 224, "embed_dim": 512})", "nope.pt not found");
  expectError(R"({"image_model": "image.pt", "text_model": "text.pt", "vocabulary": "gone.txt.gz",
    "image_size": 224, "embed_dim": 512})", "gone.txt.gz not found");
  expectError(R"({"image_model": "image.pt", "text_model": "text.pt", "vocabulary": "vocab.txt.gz",
    "image_size": 224, "embed_dim": 512, "mean": [0.5, 0.5]})", "3 values");
  expectError(R"({"image_model": "image.pt", "text_model": "text.pt", "vocabulary": "vocab.txt.gz",
    "image_size": 224, "embed_dim": 512, "colour": 1})", "unknown key \"colour\"");
  EXPECT_THROW(loadClipModelInfo(d / "absent"), InputError);
}

TEST(TorchScriptModels, WithoutLibtorchLoadingSaysHowToGetIt) {
  if (torchAvailable()) GTEST_SKIP() << "built with libtorch";
  testing::TempDir dir;
  try {
    ClipImageEncoder encoder(dir.path());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("without libtorch"), std::string::npos);
  }
  EXPECT_THROW(TorchScriptTextEncoder(dir.path()), InputError);
  EXPECT_THROW(loadTorchScriptSegmenter(dir.path() / "m.pt"), InputError);
}

}  // namespace
}  // namespace og
