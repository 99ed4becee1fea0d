#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "og/core/error.hpp"
#include "og/io/npz.hpp"
#include "og/perception/perception_directory.hpp"
#include "og/perception/perception_format.hpp"
#include "testing.hpp"

namespace og {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

FrameDetections sampleDetections(int m, int w, int h, std::size_t d, unsigned seed) {
  std::mt19937 rng(seed);
  FrameDetections det;
  det.features = FeatureMatrix(0, d);
  det.caption_features = FeatureMatrix(0, 4);
  for (int i = 0; i < m; ++i) {
    MaskImage mask(w, h);
    for (auto& p : mask.pixels()) p = rng() % 3 == 0 ? 1 : 0;
    det.masks.push_back(mask);
    det.scores.push_back(0.1f * static_cast<float>(i + 1));
    std::vector<float> f(d), c(4);
    for (auto& x : f) x = static_cast<float>(rng() % 1000) / 1000.0f - 0.4f;
    for (auto& x : c) x = static_cast<float>(rng() % 1000) / 1000.0f + 0.1f;
    det.features.appendRow(f);
    det.caption_features.appendRow(c);
  }
  const std::vector<std::string> captions{"a brown wooden chair", "un café crème", "椅子",
                                          "x"};
  for (int i = 0; i < m; ++i) det.captions.push_back(captions[static_cast<std::size_t>(i) % 4]);
  return det;
}

void expectSameDetections(const FrameDetections& a, const FrameDetections& b, float tol) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.masks[i], b.masks[i]) << "mask " << i;
  EXPECT_EQ(a.scores, b.scores);
  EXPECT_EQ(a.captions, b.captions);
  for (const auto* pair : {&a.features, &a.caption_features}) {
    const FeatureMatrix& fa = *pair;
    const FeatureMatrix& fb = pair == &a.features ? b.features : b.caption_features;
    ASSERT_EQ(fa.rows(), fb.rows());
    ASSERT_EQ(fa.dim(), fb.dim());
    for (std::size_t r = 0; r < fa.rows(); ++r) {
      std::vector<float> expected(fa.row(r).begin(), fa.row(r).end());
      normalize(expected);
      for (std::size_t k = 0; k < fa.dim(); ++k) EXPECT_NEAR(fb.row(r)[k], expected[k], tol);
      EXPECT_NEAR(norm(fb.row(r)), 1.0f, 1e-3f);
    }
  }
}

TEST(PerceptionFormat, RoundTripBoolMasksFloat32) {
  testing::TempDir dir;
  const auto det = sampleDetections(4, 37, 23, 6, 1);  // W not a multiple of 8
  writePerceptionFrame(dir / "0.npz", det);
  const auto archive = readNpz(dir / "0.npz");
  EXPECT_EQ(archive.at("masks").dtype, DType::Bool);
  EXPECT_EQ(archive.at("masks").shape, (std::vector<std::size_t>{4, 23, 37}));
  EXPECT_EQ(archive.at("features").dtype, DType::Float32);
  EXPECT_EQ(archive.at("captions").dtype, DType::Unicode);
  EXPECT_FALSE(archive.count("mask_shape"));
  expectSameDetections(det, readPerceptionFrame(dir / "0.npz", 37, 23), 1e-6f);
}

TEST(PerceptionFormat, RoundTripPackedMasksFloat16) {
  testing::TempDir dir;
  const auto det = sampleDetections(3, 29, 11, 8, 2);
  writePerceptionFrame(dir / "5.npz", det, {.packed_masks = true, .float16 = true});
  const auto archive = readNpz(dir / "5.npz");
  EXPECT_EQ(archive.at("masks").dtype, DType::UInt8);
  EXPECT_EQ(archive.at("masks").shape, (std::vector<std::size_t>{3, 11, 4}));  // ceil(29/8)
  EXPECT_EQ(archive.at("mask_shape").as<long>(), (std::vector<long>{3, 11, 29}));
  EXPECT_EQ(archive.at("features").dtype, DType::Float16);
  EXPECT_EQ(archive.at("caption_features").dtype, DType::Float16);
  expectSameDetections(det, readPerceptionFrame(dir / "5.npz"), 2e-3f);
}

TEST(PerceptionFormat, PackedBitsAreNumpyBigEndianOrder) {
  testing::TempDir dir;
  FrameDetections det;
  MaskImage mask(10, 2);
  mask(0, 0) = 1;  // first bit of byte 0 → 0x80
  mask(9, 0) = 1;  // second pixel of byte 1 → 0x40
  mask(7, 1) = 1;  // last bit of byte 0 in row 1 → 0x01
  det.masks.push_back(mask);
  det.scores = {0.9f};
  writePerceptionFrame(dir / "a.npz", det, {.packed_masks = true});
  const auto bytes = readNpz(dir / "a.npz").at("masks").as<std::uint8_t>();
  EXPECT_EQ(bytes, (std::vector<std::uint8_t>{0x80, 0x40, 0x01, 0x00}));
  EXPECT_EQ(readPerceptionFrame(dir / "a.npz").masks[0], mask);
}

TEST(PerceptionFormat, EmptyFrameRoundTrips) {
  testing::TempDir dir;
  FrameDetections det;
  det.features = FeatureMatrix(0, 512);
  writePerceptionFrame(dir / "e.npz", det);
  const auto back = readPerceptionFrame(dir / "e.npz", 640, 480);
  EXPECT_EQ(back.size(), 0u);
  EXPECT_EQ(back.features.rows(), 0u);
  EXPECT_EQ(back.features.dim(), 512u);
}

// An archive as a user's np.savez_compressed(masks=bool, scores=float64, features=float16,
// captions=np.array([...])) writes it: no version member, float64 scores.
TEST(PerceptionFormat, ReadsArchiveAsNumpyWritesIt) {
  testing::TempDir dir;
  NpzArchive a;
  std::vector<std::uint8_t> bits{1, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 1};  // (2, 2, 3)
  NpyArray masks;
  masks.dtype = DType::Bool;
  masks.item_size = 1;
  masks.shape = {2, 2, 3};
  masks.data.resize(bits.size());
  std::memcpy(masks.data.data(), bits.data(), bits.size());
  a["masks"] = masks;
  const std::vector<double> scores{0.75, 0.5};
  a["scores"] = NpyArray::from<double>(scores, {2});
  const std::vector<float> f{3, 4, 0, 0, 0, 2};
  a["features"] = NpyArray::float16From(f, {2, 3});
  a["captions"] = NpyArray::fromStrings({"a chair", "a lamp"});
  writeNpz(dir / "12.npz", a, true);
  const auto d = readPerceptionFrame(dir / "12.npz", 3, 2);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d.masks[0](0, 0), 1);
  EXPECT_EQ(d.masks[0](1, 0), 0);
  EXPECT_EQ(d.masks[0](0, 1), 1);
  EXPECT_EQ(d.masks[1](2, 1), 1);
  EXPECT_EQ(d.scores, (std::vector<float>{0.75f, 0.5f}));
  EXPECT_NEAR(d.features.row(0)[0], 0.6f, 1e-6f);  // normalised on read
  EXPECT_NEAR(d.features.row(0)[1], 0.8f, 1e-6f);
  EXPECT_NEAR(d.features.row(1)[2], 1.0f, 1e-6f);
  EXPECT_EQ(d.captions, (std::vector<std::string>{"a chair", "a lamp"}));
  EXPECT_TRUE(d.caption_features.empty());
}

// uint8 masks of any non-zero value and Fortran-order arrays read as 0/1 masks in C order.
TEST(PerceptionFormat, NonBinaryBytesAndFortranOrderMasks) {
  testing::TempDir dir;
  for (bool fortran : {false, true}) {
    // Two 3×5 masks (M, H, W); mask k has value (k + 2)·17 at (x, y) where (x + y + k) % 3 == 0.
    const std::size_t M = 2, H = 3, W = 5;
    std::vector<std::uint8_t> c_order(M * H * W, 0);
    for (std::size_t k = 0; k < M; ++k)
      for (std::size_t y = 0; y < H; ++y)
        for (std::size_t x = 0; x < W; ++x)
          if ((x + y + k) % 3 == 0) c_order[(k * H + y) * W + x] = static_cast<std::uint8_t>((k + 2) * 17);
    NpyArray masks;
    masks.dtype = DType::UInt8;
    masks.item_size = 1;
    masks.shape = {M, H, W};
    masks.fortran_order = fortran;
    masks.data.resize(c_order.size());
    for (std::size_t k = 0; k < M; ++k)
      for (std::size_t y = 0; y < H; ++y)
        for (std::size_t x = 0; x < W; ++x) {
          const std::size_t c = (k * H + y) * W + x, f = k + M * (y + H * x);
          masks.data[fortran ? f : c] = static_cast<std::byte>(c_order[c]);
        }
    NpzArchive a;
    a["masks"] = masks;
    const std::vector<float> scores{0.9f, 0.8f};
    a["scores"] = NpyArray::from<float>(scores, {2});
    writeNpz(dir / "1.npz", a, true);
    const auto d = readPerceptionFrame(dir / "1.npz", 5, 3);
    ASSERT_EQ(d.size(), 2u);
    for (std::size_t k = 0; k < M; ++k)
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x)
          EXPECT_EQ(d.masks[k](x, y), (x + y + static_cast<int>(k)) % 3 == 0 ? 1 : 0)
              << fortran << " " << k << " " << x << " " << y;
  }
}

class PerceptionFormatErrors : public ::testing::Test {
 protected:
  testing::TempDir dir;
  NpzArchive valid() const {
    const auto det = sampleDetections(2, 9, 5, 3, 7);
    writePerceptionFrame(dir / "valid.npz", det);
    return readNpz(dir / "valid.npz");
  }
  std::string errorOf(const NpzArchive& a, int w = 0, int h = 0) const {
    writeNpz(dir / "bad.npz", a, true);
    try {
      readPerceptionFrame(dir / "bad.npz", w, h);
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), dir / "bad.npz");
      return e.what();
    }
    ADD_FAILURE() << "no InputError";
    return {};
  }
};

TEST_F(PerceptionFormatErrors, MissingMembers) {
  auto a = valid();
  a.erase("masks");
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("bad.npz"), HasSubstr("'masks' is missing")));
  a = valid();
  a.erase("scores");
  EXPECT_THAT(errorOf(a), HasSubstr("'scores' is missing"));
}

TEST_F(PerceptionFormatErrors, InconsistentM) {
  auto a = valid();
  const std::vector<float> three{0.5f, 0.5f, 0.5f};
  a["scores"] = NpyArray::from<float>(three, {3});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'scores'"), HasSubstr("M = 2")));
  a = valid();
  const std::vector<float> f(9, 1.0f);
  a["features"] = NpyArray::from<float>(f, {3, 3});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'features'"), HasSubstr("(3, 3)"), HasSubstr("M = 2")));
  a = valid();
  a["caption_features"] = NpyArray::from<float>(f, {9});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'caption_features'"), HasSubstr("not (M, D)")));
  a = valid();
  a["captions"] = NpyArray::fromStrings({"only one"});
  EXPECT_THAT(errorOf(a), HasSubstr("'captions'"));
}

TEST_F(PerceptionFormatErrors, WrongShapesAndTypes) {
  auto a = valid();
  EXPECT_THAT(errorOf(a, 10, 5), AllOf(HasSubstr("'masks'"), HasSubstr("9×5"), HasSubstr("10×5")));
  const std::vector<float> flat(10, 1.0f);
  a["masks"] = NpyArray::from<float>(flat, {2, 5});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'masks'"), HasSubstr("expected bool")));
  a = valid();
  const std::vector<std::uint8_t> m2(10, 1);
  a["masks"] = NpyArray::from<std::uint8_t>(m2, {2, 5});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'masks'"), HasSubstr("(2, 5)"), HasSubstr("not (M, H, W)")));
  a = valid();
  const std::vector<int> ints{1, 2};
  a["scores"] = NpyArray::from<int>(ints, {2});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'scores'"), HasSubstr("float")));
  a = valid();
  a["captions"] = NpyArray::from<int>(ints, {2});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'captions'"), HasSubstr("unicode")));
}

TEST_F(PerceptionFormatErrors, PackedShapeMustFit) {
  FrameDetections det = sampleDetections(2, 17, 4, 3, 3);
  writePerceptionFrame(dir / "p.npz", det, {.packed_masks = true});
  auto a = readNpz(dir / "p.npz");
  const std::vector<long> wide{2, 4, 25};  // needs 4 bytes per row, file has 3
  a["mask_shape"] = NpyArray::from<long>(wide, {3});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'masks'"), HasSubstr("mask_shape")));
  const std::vector<long> count{3, 4, 17};
  a["mask_shape"] = NpyArray::from<long>(count, {3});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'mask_shape'"), HasSubstr("M = 3")));
}

TEST_F(PerceptionFormatErrors, NonFiniteValuesAndVersion) {
  auto a = valid();
  std::vector<float> f{1, 0, 0, 0, NAN, 0};
  a["features"] = NpyArray::from<float>(f, {2, 3});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'features'"), HasSubstr("non-finite")));
  a = valid();
  const std::vector<float> s{0.5f, INFINITY};
  a["scores"] = NpyArray::from<float>(s, {2});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'scores'"), HasSubstr("not finite")));
  a = valid();
  const std::vector<long> v{2};
  a["version"] = NpyArray::from<long>(v, {});
  EXPECT_THAT(errorOf(a), AllOf(HasSubstr("'version'"), HasSubstr("not supported")));
}

TEST(PerceptionFormat, CorruptFileIsAnInputError) {
  testing::TempDir dir;
  testing::writeFileBytes(dir / "0.npz", "PK\x03\x04 definitely not a zip");
  EXPECT_THROW(readPerceptionFrame(dir / "0.npz"), InputError);
}

TEST(PerceptionFormat, WriterRejectsInconsistentDetectionsAndLeavesNoFile) {
  testing::TempDir dir;
  auto det = sampleDetections(2, 8, 8, 3, 4);
  det.scores.pop_back();
  try {
    writePerceptionFrame(dir / "x.npz", det);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("x.npz"), HasSubstr("1 scores for 2 masks")));
  }
  det = sampleDetections(2, 8, 8, 3, 4);
  det.masks[1] = MaskImage(8, 9);
  EXPECT_THROW(writePerceptionFrame(dir / "x.npz", det), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.npz"));
}

// ---------------------------------------------------------------------------------------------

Frame frameWithId(const std::string& id, int w, int h) {
  Frame f;
  f.id = id;
  f.depth = DepthImage(w, h);
  f.color = ColorImage(w, h);
  return f;
}

TEST(PerceptionDirectory, ReadsFramesByIdAndTreatsMissingFilesAsEmpty) {
  testing::TempDir dir;
  const auto d0 = sampleDetections(3, 16, 12, 5, 5);
  const auto d7 = sampleDetections(1, 16, 12, 5, 6);
  writePerceptionFrame(dir / "0.npz", d0);
  writePerceptionFrame(dir / "7.npz", d7, {.packed_masks = true});
  PerceptionDirectory source(dir.path());
  EXPECT_EQ(source.fileFor(frameWithId("7", 16, 12)), dir / "7.npz");
  expectSameDetections(d0, source.detect(frameWithId("0", 16, 12)), 1e-6f);
  expectSameDetections(d7, source.detect(frameWithId("7", 16, 12)), 1e-6f);
  EXPECT_EQ(source.detect(frameWithId("3", 16, 12)).size(), 0u);
  Frame by_index = frameWithId("", 16, 12);
  by_index.index = 7;
  EXPECT_EQ(source.detect(by_index).size(), 1u);
  EXPECT_FALSE(source.canExtract());
}

TEST(PerceptionDirectory, WrongFrameSizeAndCorruptFilesAreErrors) {
  testing::TempDir dir;
  writePerceptionFrame(dir / "0.npz", sampleDetections(2, 16, 12, 5, 5));
  testing::writeFileBytes(dir / "1.npz", "garbage");
  PerceptionDirectory source(dir.path());
  try {
    source.detect(frameWithId("0", 32, 24));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr("0.npz"), HasSubstr("'masks'"), HasSubstr("32×24")));
  }
  EXPECT_THROW(source.detect(frameWithId("1", 16, 12)), InputError);

  PerceptionDirectory resizing(dir.path(), {.resize_masks = true});
  const auto d = resizing.detect(frameWithId("0", 32, 24));
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d.masks[0].width(), 32);
  EXPECT_EQ(d.masks[0].height(), 24);
}

TEST(PerceptionDirectory, FolderMustExistAndHoldNpzFiles) {
  testing::TempDir dir;
  EXPECT_THROW(PerceptionDirectory(dir / "nope"), InputError);
  testing::writeFileBytes(dir / "notes.txt", "x");
  try {
    PerceptionDirectory source(dir.path());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no .npz files"));
  }
}

}  // namespace
}  // namespace og
