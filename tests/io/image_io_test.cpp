#include "og/io/image_io.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>

#include "og/core/error.hpp"
#include "testing.hpp"

namespace og {
namespace {

namespace fs = std::filesystem;

void be32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xff);
}

void chunk(std::string& png, const char* type, const std::string& data) {
  be32(png, static_cast<std::uint32_t>(data.size()));
  const std::string body = std::string(type, 4) + data;
  png += body;
  be32(png, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()),
                                             static_cast<uInt>(body.size()))));
}

/// A PNG assembled by hand: IHDR, optional PLTE, one IDAT of filter-0 rows, IEND.
std::string handPng(int w, int h, int depth, int color_type, const std::string& raw_rows,
                    const std::string& plte = "") {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  be32(ihdr, static_cast<std::uint32_t>(w));
  be32(ihdr, static_cast<std::uint32_t>(h));
  ihdr += static_cast<char>(depth);
  ihdr += static_cast<char>(color_type);
  ihdr += std::string(3, '\0');
  chunk(png, "IHDR", ihdr);
  if (!plte.empty()) chunk(png, "PLTE", plte);
  uLongf len = compressBound(static_cast<uLong>(raw_rows.size()));
  std::string z(len, '\0');
  compress(reinterpret_cast<Bytef*>(z.data()), &len,
           reinterpret_cast<const Bytef*>(raw_rows.data()), static_cast<uLong>(raw_rows.size()));
  z.resize(len);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", "");
  return png;
}

/// Filter-0 rows from per-row sample bytes.
std::string rows(const std::vector<std::string>& r) {
  std::string out;
  for (const std::string& row : r) out += '\0' + row;
  return out;
}

std::string be16(std::uint16_t v) {
  return {static_cast<char>(v >> 8), static_cast<char>(v & 0xff)};
}

ColorImage gradient(int w, int h) {
  ColorImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img(x, y) = {static_cast<std::uint8_t>(x * 255 / (w - 1)),
                   static_cast<std::uint8_t>(y * 255 / (h - 1)),
                   static_cast<std::uint8_t>((x + y) % 256)};
  return img;
}

// --- PNG -----------------------------------------------------------------------------------------

TEST(Png, RoundTripsEveryWriter) {
  testing::TempDir dir;
  const ColorImage c = gradient(37, 23);
  writePng(dir / "c.png", c);
  EXPECT_EQ(readColorImage(dir / "c.png"), c);

  GrayImage g(19, 7);
  for (std::size_t i = 0; i < g.size(); ++i) g.data()[i] = static_cast<std::uint8_t>(i * 37);
  writePng(dir / "g.png", g);
  EXPECT_EQ(readPng8(dir / "g.png"), g);
  const ColorImage gc = readColorImage(dir / "g.png");
  EXPECT_EQ(gc(3, 2), (Rgb8{g(3, 2), g(3, 2), g(3, 2)}));
  const Image<std::uint16_t> widened = readPng16(dir / "g.png");
  EXPECT_EQ(widened(5, 6), g(5, 6));

  Image<std::uint16_t> d(64, 48);
  for (std::size_t i = 0; i < d.size(); ++i)
    d.data()[i] = static_cast<std::uint16_t>(i * 21 + (i % 3) * 20000);
  d(0, 0) = 65535;
  d(1, 0) = 0;
  d(2, 0) = 0x0102;  // byte order
  writePng(dir / "d.png", d);
  EXPECT_EQ(readPng16(dir / "d.png"), d);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 3);
}

TEST(Png, WritersAreDeterministic) {
  testing::TempDir dir;
  writePng(dir / "a.png", gradient(50, 40));
  writePng(dir / "b.png", gradient(50, 40));
  EXPECT_EQ(testing::readFileBytes(dir / "a.png"), testing::readFileBytes(dir / "b.png"));
  EXPECT_THROW(writePng(dir / "e.png", ColorImage{}), std::invalid_argument);
  EXPECT_THROW(writePng(dir / "missing" / "a.png", gradient(4, 4)), InputError);
  EXPECT_FALSE(fs::exists(dir / "e.png"));
}

TEST(Png, HandAssembledFormats) {
  testing::TempDir dir;
  const fs::path f = dir / "h.png";
  // RGBA 16-bit: reduced to 8 bits (v·257 → v), alpha dropped.
  testing::writeFileBytes(
      f, handPng(2, 1, 16, 6,
                 rows({be16(10 * 257) + be16(20 * 257) + be16(65535) + be16(0) + be16(0) +
                       be16(128 * 257) + be16(255 * 257) + be16(65535)})));
  ColorImage c = readColorImage(f);
  ASSERT_EQ(c.width(), 2);
  EXPECT_EQ(c(0, 0), (Rgb8{10, 20, 255}));
  EXPECT_EQ(c(1, 0), (Rgb8{0, 128, 255}));
  EXPECT_THROW(readPng16(f), InputError);  // not single-channel

  // RGB 16-bit.
  testing::writeFileBytes(f, handPng(1, 2, 16, 2,
                                     rows({be16(257) + be16(2 * 257) + be16(3 * 257),
                                           be16(0xffff) + be16(0) + be16(0x8080)})));
  c = readColorImage(f);
  EXPECT_EQ(c(0, 0), (Rgb8{1, 2, 3}));
  EXPECT_EQ(c(0, 1), (Rgb8{255, 0, 128}));

  // 8-bit RGBA and gray+alpha.
  testing::writeFileBytes(f, handPng(1, 1, 8, 6, rows({"\x05\x06\x07\x08"})));
  EXPECT_EQ(readColorImage(f)(0, 0), (Rgb8{5, 6, 7}));
  testing::writeFileBytes(f, handPng(2, 1, 8, 4, rows({std::string("\x09\xff\x0a\x00", 4)})));
  EXPECT_EQ(readColorImage(f)(1, 0), (Rgb8{10, 10, 10}));
  EXPECT_THROW(readPng8(f), InputError);

  // Palette, 4-bit indices.
  testing::writeFileBytes(f, handPng(3, 1, 4, 3, rows({std::string("\x12\x00", 2)}),
                                     std::string("\x00\x00\x00\xff\x00\x00\x00\xff\x00", 9)));
  c = readColorImage(f);
  EXPECT_EQ(c(0, 0), (Rgb8{255, 0, 0}));
  EXPECT_EQ(c(1, 0), (Rgb8{0, 255, 0}));
  EXPECT_EQ(c(2, 0), (Rgb8{0, 0, 0}));
  EXPECT_THROW(readPng8(f), InputError);

  // 16-bit gray: big-endian samples.
  testing::writeFileBytes(f, handPng(3, 1, 16, 0, rows({be16(1) + be16(1000) + be16(65535)})));
  const Image<std::uint16_t> d = readPng16(f);
  EXPECT_EQ(std::vector<std::uint16_t>(d.pixels().begin(), d.pixels().end()),
            (std::vector<std::uint16_t>{1, 1000, 65535}));
  EXPECT_NE(testing::inputErrorOf([&] { readPng8(f); }).find("16-bit"), std::string::npos);
  EXPECT_EQ(readColorImage(f)(1, 0), (Rgb8{4, 4, 4}));  // 1000/257 rounded

  // 1-bit gray: expanded to 0/255.
  testing::writeFileBytes(f, handPng(4, 1, 1, 0, rows({"\xa0"})));
  const GrayImage g = readPng8(f);
  EXPECT_EQ(std::vector<std::uint8_t>(g.pixels().begin(), g.pixels().end()),
            (std::vector<std::uint8_t>{255, 0, 255, 0}));
}

// PNG filters applied by hand (the encoder's side of the five filter types).
std::string filterRows(const std::vector<std::uint8_t>& raw, std::size_t rowbytes, std::size_t bpp,
                       const std::vector<int>& filters) {
  const std::size_t h = raw.size() / rowbytes;
  std::string out;
  for (std::size_t y = 0; y < h; ++y) {
    const int f = filters[y % filters.size()];
    out += static_cast<char>(f);
    for (std::size_t x = 0; x < rowbytes; ++x) {
      const int a = x >= bpp ? raw[y * rowbytes + x - bpp] : 0;
      const int b = y ? raw[(y - 1) * rowbytes + x] : 0;
      const int c = (x >= bpp && y) ? raw[(y - 1) * rowbytes + x - bpp] : 0;
      int pred = 0;
      if (f == 1) pred = a;
      if (f == 2) pred = b;
      if (f == 3) pred = (a + b) / 2;
      if (f == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      out += static_cast<char>((raw[y * rowbytes + x] - pred) & 0xff);
    }
  }
  return out;
}

// The image data split over several IDAT chunks, as many encoders write it.
std::string splitIdat(std::string png) {
  const std::size_t at = png.find("IDAT") - 4;
  const std::uint32_t len = (std::uint32_t{static_cast<unsigned char>(png[at])} << 24) |
                            (std::uint32_t{static_cast<unsigned char>(png[at + 1])} << 16) |
                            (std::uint32_t{static_cast<unsigned char>(png[at + 2])} << 8) |
                            static_cast<unsigned char>(png[at + 3]);
  const std::string z = png.substr(at + 8, len);
  std::string out = png.substr(0, at);
  for (std::size_t k = 0; k < z.size(); k += 5) chunk(out, "IDAT", z.substr(k, 5));
  return out + png.substr(at + 12 + len);
}

// The direct decoder (8/16-bit gray, 8-bit RGB) reverses every filter type, in any mix, with
// the data in one IDAT chunk or many.
TEST(Png, EveryFilterTypeDecodesExactly) {
  testing::TempDir dir;
  const fs::path f = dir / "f.png";
  std::mt19937 rng(3);
  const int w = 37, h = 23;
  for (int depth_type : {0, 1, 2}) {  // gray16, gray8, rgb8
    const std::size_t bpp = depth_type == 0 ? 2 : depth_type == 1 ? 1 : 3;
    const std::size_t rowbytes = static_cast<std::size_t>(w) * bpp;
    std::vector<std::uint8_t> raw(rowbytes * h);
    for (std::size_t i = 0; i < raw.size(); ++i)  // smooth plus noise: every predictor matters
      raw[i] = static_cast<std::uint8_t>((i / bpp) % 200 + rng() % 40);
    for (const std::vector<int>& filters :
         std::vector<std::vector<int>>{{0}, {1}, {2}, {3}, {4}, {4, 2, 1, 3, 0}}) {
      const std::string body = filterRows(raw, rowbytes, bpp, filters);
      const int bit_depth = depth_type == 0 ? 16 : 8, colour = depth_type == 2 ? 2 : 0;
      for (bool split : {false, true}) {
        std::string png = handPng(w, h, bit_depth, colour, body);
        if (split) png = splitIdat(png);
        testing::writeFileBytes(f, png);
        if (depth_type == 0) {
          const auto img = readPng16(f);
          ASSERT_EQ(img.width(), w);
          for (std::size_t i = 0; i < img.size(); ++i)
            ASSERT_EQ(img.data()[i], (raw[2 * i] << 8) | raw[2 * i + 1]) << filters[0] << " " << i;
        } else if (depth_type == 1) {
          const auto img = readPng8(f);
          ASSERT_EQ(std::vector<std::uint8_t>(img.pixels().begin(), img.pixels().end()), raw);
        } else {
          const auto img = readColorImage(f);
          ASSERT_EQ(0, std::memcmp(img.data(), raw.data(), raw.size())) << filters[0];
        }
      }
    }
  }
  // An unknown filter type is an error (libpng's), not a wrong image.
  std::string bad = filterRows(std::vector<std::uint8_t>(8, 1), 4, 2, {0});
  bad[5] = 7;
  testing::writeFileBytes(f, handPng(2, 2, 16, 0, bad));
  EXPECT_NE(testing::inputErrorOf([&] { readPng16(f); }).find("corrupt PNG"), std::string::npos);
}

TEST(Png, TruncatedOrCorruptFilesGiveCleanErrors) {
  testing::TempDir dir;
  Image<std::uint16_t> d(40, 30);
  for (std::size_t i = 0; i < d.size(); ++i) d.data()[i] = static_cast<std::uint16_t>(i * 7919);
  writePng(dir / "d.png", d);
  writePng(dir / "c.png", gradient(40, 30));
  for (const char* name : {"d.png", "c.png"}) {
    const std::string bytes = testing::readFileBytes(dir / name);
    const fs::path cut = dir / "cut.png";
    // Up to the IEND chunk (12 bytes) every cut loses image data.
    for (std::size_t n = 0; n + 12 < bytes.size(); n += 7) {
      testing::writeFileBytes(cut, bytes.substr(0, n));
      const std::string msg = testing::inputErrorOf([&] {
        if (name[0] == 'd')
          readPng16(cut);
        else
          readColorImage(cut);
      });
      ASSERT_EQ(msg.rfind(cut.string() + ": ", 0), 0u) << n << " " << msg;
    }
    std::string corrupt = bytes;
    corrupt[bytes.size() / 2] = static_cast<char>(corrupt[bytes.size() / 2] ^ 0x10);
    testing::writeFileBytes(cut, corrupt);
    EXPECT_NE(testing::inputErrorOf([&] { readColorImage(cut); }).find("corrupt PNG"),
              std::string::npos);
  }
  testing::writeFileBytes(dir / "x.png", "hello, not an image");
  EXPECT_NE(testing::inputErrorOf([&] { readColorImage(dir / "x.png"); }).find("not a PNG or JPEG"),
            std::string::npos);
  EXPECT_NE(testing::inputErrorOf([&] { readPng16(dir / "x.png"); }).find("not a PNG"),
            std::string::npos);
  EXPECT_NE(testing::inputErrorOf([&] { readPng16(dir / "none.png"); }).find("none.png: file not found"),
            std::string::npos);
}

// --- JPEG ----------------------------------------------------------------------------------------

TEST(Jpeg, RoundTripIsCloseAndDeterministic) {
  testing::TempDir dir;
  const ColorImage c = gradient(96, 64);
  writeJpeg(dir / "a.jpg", c);
  writeJpeg(dir / "b.jpg", c);
  EXPECT_EQ(testing::readFileBytes(dir / "a.jpg"), testing::readFileBytes(dir / "b.jpg"));
  const ColorImage back = readColorImage(dir / "a.jpg");
  ASSERT_EQ(back.width(), 96);
  ASSERT_EQ(back.height(), 64);
  double err = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    err += std::abs(c.data()[i].r - back.data()[i].r) + std::abs(c.data()[i].g - back.data()[i].g) +
           std::abs(c.data()[i].b - back.data()[i].b);
  }
  EXPECT_LT(err / (3.0 * c.size()), 3.0);
  writeJpeg(dir / "q10.jpg", c, 10);
  EXPECT_LT(fs::file_size(dir / "q10.jpg"), fs::file_size(dir / "a.jpg"));
  EXPECT_THROW(writeJpeg(dir / "q.jpg", c, 0), std::invalid_argument);
  EXPECT_THROW(writeJpeg(dir / "missing" / "q.jpg", c), InputError);
  EXPECT_FALSE(fs::exists(dir / "q.jpg"));
}

TEST(Jpeg, TruncatedOrCorruptFilesGiveCleanErrors) {
  testing::TempDir dir;
  writeJpeg(dir / "a.jpg", gradient(64, 48));
  const std::string bytes = testing::readFileBytes(dir / "a.jpg");
  const fs::path cut = dir / "cut.jpg";
  for (std::size_t n = 3; n + 2 < bytes.size(); n += 11) {  // 2 = the EOI marker
    testing::writeFileBytes(cut, bytes.substr(0, n));
    const std::string msg = testing::inputErrorOf([&] { readColorImage(cut); });
    ASSERT_EQ(msg.rfind(cut.string() + ": corrupt JPEG", 0), 0u) << n << " " << msg;
  }
  testing::writeFileBytes(cut, bytes.substr(0, 200) + std::string(bytes.size() - 200, '\0'));
  EXPECT_THROW(readColorImage(cut), InputError);
}

// --- real data -----------------------------------------------------------------------------------

TEST(ImageRealData, LivingroomDepthAndColor) {
  OG_REQUIRE_DATA("livingroom1-micro/depth/00000.png");
  const fs::path root = testing::dataDir() / "livingroom1-micro";
  const Image<std::uint16_t> d = readPng16(root / "depth/00000.png");
  ASSERT_EQ(d.width(), 640);
  ASSERT_EQ(d.height(), 480);
  std::size_t valid = 0;
  std::uint16_t dmax = 0;
  for (std::uint16_t v : d.pixels()) {
    valid += v > 0;
    dmax = std::max(dmax, v);
  }
  EXPECT_GT(valid, d.size() / 2);  // a living room seen by a depth camera: mostly valid
  EXPECT_GT(dmax, 1000);           // millimetres: beyond one metre somewhere
  EXPECT_LT(dmax, 20000);
  EXPECT_THROW(readPng8(root / "depth/00000.png"), InputError);

  const ColorImage c = readColorImage(root / "color/00000.jpg");
  ASSERT_EQ(c.width(), 640);
  ASSERT_EQ(c.height(), 480);
  double mean = 0;
  for (const Rgb8& p : c.pixels()) mean += (p.r + p.g + p.b) / 3.0;
  mean /= static_cast<double>(c.size());
  EXPECT_GT(mean, 20);
  EXPECT_LT(mean, 235);

  // Re-encoding is lossless for PNG.
  testing::TempDir dir;
  writePng(dir / "d.png", d);
  EXPECT_EQ(readPng16(dir / "d.png"), d);
  writePng(dir / "c.png", c);
  EXPECT_EQ(readColorImage(dir / "c.png"), c);
}

}  // namespace
}  // namespace og
