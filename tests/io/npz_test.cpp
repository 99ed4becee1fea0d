#include "og/io/npz.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>

#include "og/core/error.hpp"
#include "dataset_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

namespace fs = std::filesystem;

void expectSameArray(const NpyArray& a, const NpyArray& b) {
  EXPECT_EQ(a.dtype, b.dtype);
  EXPECT_EQ(a.shape, b.shape);
  EXPECT_EQ(a.item_size, b.item_size);
  EXPECT_EQ(a.fortran_order, b.fortran_order);
  EXPECT_EQ(a.data, b.data);
}

NpzArchive perceptionLike() {
  NpzArchive z;
  std::vector<std::uint8_t> mask(2 * 6 * 8);
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = (i % 7) < 3;
  std::vector<bool> bits(mask.begin(), mask.end());
  bool raw[96];
  for (std::size_t i = 0; i < 96; ++i) raw[i] = bits[i];
  z["masks"] = NpyArray::from<bool>(raw, {2, 6, 8});
  z["scores"] = NpyArray::from<float>(std::vector<float>{0.9f, 0.4f}, {2});
  z["features"] = NpyArray::float16From(std::vector<float>{1, 0, -1, 0.5f, 0.25f, 2}, {2, 3});
  z["captions"] = NpyArray::fromStrings({"a wooden chair", "lamp"});
  z["ids"] = NpyArray::from<std::int64_t>(std::vector<std::int64_t>{-1, 1ll << 40}, {2});
  return z;
}

TEST(Npz, RoundTripsCompressedAndStored) {
  testing::TempDir dir;
  const NpzArchive z = perceptionLike();
  for (bool compress : {true, false}) {
    const fs::path file = dir / (compress ? "c.npz" : "s.npz");
    writeNpz(file, z, compress);
    const NpzArchive back = readNpz(file);
    ASSERT_EQ(back.size(), z.size());
    for (const auto& [name, array] : z) {
      ASSERT_TRUE(back.count(name)) << name;
      expectSameArray(back.at(name), array);
    }
    EXPECT_EQ(back.at("captions").asStrings(),
              (std::vector<std::string>{"a wooden chair", "lamp"}));
  }
  // Stored members hold the raw .npy bytes; deflated ones are smaller for this data.
  EXPECT_LT(fs::file_size(dir / "c.npz"), fs::file_size(dir / "s.npz"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 2);
}

TEST(Npz, OutputIsByteIdenticalForIdenticalInput) {
  testing::TempDir dir;
  writeNpz(dir / "a.npz", perceptionLike());
  writeNpz(dir / "b.npz", perceptionLike());
  const std::string a = testing::readFileBytes(dir / "a.npz");
  EXPECT_EQ(a, testing::readFileBytes(dir / "b.npz"));
  // Fixed DOS date 1980-01-01 00:00 in the first local header.
  ASSERT_GT(a.size(), 14u);
  EXPECT_EQ(a.substr(0, 4), std::string("PK\x03\x04", 4));
  EXPECT_EQ(a.substr(10, 4), std::string("\x00\x00\x21\x00", 4));
}

TEST(Npz, EmptyArchiveAndLargeMember) {
  testing::TempDir dir;
  writeNpz(dir / "empty.npz", {});
  EXPECT_TRUE(readNpz(dir / "empty.npz").empty());

  // A (12, 48, 64) mask stack: several deflate blocks.
  std::vector<std::uint8_t> m(12 * 48 * 64);
  for (std::size_t i = 0; i < m.size(); ++i)
    m[i] = ((i / 64) % 48 > 10 && (i % 64) < 20 + i / 3072) ? 1 : 0;
  NpyArray masks;
  masks.dtype = DType::Bool;
  masks.item_size = 1;
  masks.shape = {12, 48, 64};
  masks.data.resize(m.size());
  std::memcpy(masks.data.data(), m.data(), m.size());
  writeNpz(dir / "m.npz", {{"masks", masks}});
  expectSameArray(readNpz(dir / "m.npz").at("masks"), masks);
}

// --- archives written by numpy ---------------------------------------------------------------

void checkNumpyPerception(const NpzArchive& z) {
  ASSERT_EQ(z.size(), 4u);
  const NpyArray& masks = z.at("masks");
  EXPECT_EQ(masks.dtype, DType::Bool);
  EXPECT_EQ(masks.shape, (std::vector<std::size_t>{2, 4, 5}));
  const std::vector<int> m = masks.as<int>();
  EXPECT_EQ(std::vector<int>(m.begin(), m.begin() + 5), (std::vector<int>{1, 0, 0, 1, 1}));
  EXPECT_EQ(std::vector<int>(m.begin() + 20, m.begin() + 25), (std::vector<int>{0, 1, 0, 1, 0}));
  EXPECT_EQ(z.at("scores").as<float>(), (std::vector<float>{0.5f, 0.25f}));
  EXPECT_EQ(z.at("features").dtype, DType::Float16);
  EXPECT_EQ(z.at("features").as<float>(),
            (std::vector<float>{1.0f, -0.5f, 0.25f, 0.0f, 2.0f, -1.0f}));
  EXPECT_EQ(z.at("captions").asStrings(), (std::vector<std::string>{"a chair", "a lamp"}));
}

TEST(NpzNumpyFixtures, SavezAndSavezCompressed) {
  // numpy writes a zip64 extra field in every local header (force_zip64).
  checkNumpyPerception(readNpz(fixtures::numpyFixture("stored.npz")));
  checkNumpyPerception(readNpz(fixtures::numpyFixture("compressed.npz")));
}

TEST(NpzNumpyFixtures, DataDescriptors) {
  // Written to an unseekable stream: sizes follow the data (flag bit 3), local sizes are 0.
  const NpzArchive z = readNpz(fixtures::numpyFixture("descriptor.npz"));
  ASSERT_EQ(z.size(), 2u);
  EXPECT_EQ(z.at("ids").as<std::int64_t>(), (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(z.at("big").as<float>(), (std::vector<float>{1.5f, 2.5f}));
}

// --- a hand-built zip64 archive ----------------------------------------------------------------

struct Bytes {
  std::string s;
  void u16(std::uint64_t v) {
    s += static_cast<char>(v & 0xff);
    s += static_cast<char>((v >> 8) & 0xff);
  }
  void u32(std::uint64_t v) {
    u16(v & 0xffff);
    u16(v >> 16);
  }
  void u64(std::uint64_t v) {
    u32(v & 0xffffffff);
    u32(v >> 32);
  }
};

TEST(Npz, ReadsZip64CentralDirectory) {
  const std::vector<std::byte> npy =
      serializeNpy(NpyArray::from<std::int32_t>(std::vector<std::int32_t>{5, -6, 7}, {3}));
  const std::string data(reinterpret_cast<const char*>(npy.data()), npy.size());
  const auto crc = static_cast<std::uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(data.data()), static_cast<uInt>(data.size())));
  const std::string name = "vals.npy";
  Bytes b;
  b.u32(0x04034b50);
  b.u16(45);
  b.u16(0);
  b.u16(0);
  b.u16(0);
  b.u16(0x21);
  b.u32(crc);
  b.u32(0xffffffff);
  b.u32(0xffffffff);
  b.u16(name.size());
  b.u16(20);
  b.s += name;
  b.u16(1);
  b.u16(16);
  b.u64(data.size());
  b.u64(data.size());
  b.s += data;
  const std::uint64_t cd = b.s.size();
  b.u32(0x02014b50);
  b.u16(45);
  b.u16(45);
  b.u16(0);
  b.u16(0);
  b.u16(0);
  b.u16(0x21);
  b.u32(crc);
  b.u32(0xffffffff);
  b.u32(0xffffffff);
  b.u16(name.size());
  b.u16(9 + 4 + 24);
  b.u16(0);
  b.u16(0);
  b.u16(0);
  b.u32(0);
  b.u32(0xffffffff);  // offset in the extra field
  b.s += name;
  b.u16(0x5455);  // an unrelated extra field first (extended timestamp)
  b.u16(5);
  b.s += std::string(5, '\x01');
  b.u16(1);
  b.u16(24);
  b.u64(data.size());
  b.u64(data.size());
  b.u64(0);
  const std::uint64_t cd_size = b.s.size() - cd;
  const std::uint64_t z64 = b.s.size();
  b.u32(0x06064b50);
  b.u64(44);
  b.u16(45);
  b.u16(45);
  b.u32(0);
  b.u32(0);
  b.u64(1);
  b.u64(1);
  b.u64(cd_size);
  b.u64(cd);
  b.u32(0x07064b50);
  b.u32(0);
  b.u64(z64);
  b.u32(1);
  b.u32(0x06054b50);
  b.u16(0);
  b.u16(0);
  b.u16(0xffff);
  b.u16(0xffff);
  b.u32(0xffffffff);
  b.u32(0xffffffff);
  b.u16(0);

  testing::TempDir dir;
  testing::writeFileBytes(dir / "z64.npz", b.s);
  const NpzArchive z = readNpz(dir / "z64.npz");
  ASSERT_EQ(z.size(), 1u);
  EXPECT_EQ(z.at("vals").as<int>(), (std::vector<int>{5, -6, 7}));
}

// --- errors ------------------------------------------------------------------------------------

TEST(Npz, EveryTruncationIsAnInputError) {
  testing::TempDir dir;
  writeNpz(dir / "ok.npz", perceptionLike());
  const std::string bytes = testing::readFileBytes(dir / "ok.npz");
  const fs::path cut = dir / "cut.npz";
  for (std::size_t n = 0; n < bytes.size(); n += 9) {
    testing::writeFileBytes(cut, bytes.substr(0, n));
    const std::string msg = testing::inputErrorOf([&] { readNpz(cut); });
    ASSERT_EQ(msg.rfind(cut.string() + ": ", 0), 0u) << n << ": " << msg;
  }
}

TEST(Npz, CorruptionIsDetected) {
  testing::TempDir dir;
  const fs::path file = dir / "x.npz";
  writeNpz(file, perceptionLike());
  std::string bytes = testing::readFileBytes(file);
  // Flip a byte inside the first member's compressed data.
  std::string flipped = bytes;
  flipped[60] = static_cast<char>(flipped[60] ^ 0x55);
  testing::writeFileBytes(file, flipped);
  EXPECT_NE(testing::inputErrorOf([&] { readNpz(file); }).find("member 'captions.npy'"),
            std::string::npos);

  // An unknown compression method.
  std::string bzip = bytes;
  const std::size_t cd = bzip.find(std::string("PK\x01\x02", 4));
  ASSERT_NE(cd, std::string::npos);
  bzip[cd + 10] = 12;
  testing::writeFileBytes(file, bzip);
  EXPECT_NE(testing::inputErrorOf([&] { readNpz(file); }).find("compression method 12"),
            std::string::npos);

  testing::writeFileBytes(file, "garbage");
  EXPECT_NE(testing::inputErrorOf([&] { readNpz(file); }).find("not a zip"), std::string::npos);
  EXPECT_NE(testing::inputErrorOf([&] { readNpz(dir / "none.npz"); }).find("none.npz: file not found"),
            std::string::npos);
  EXPECT_THROW(writeNpz(dir / "missing-folder" / "a.npz", perceptionLike()), InputError);
}

TEST(Npz, BadMemberIsReportedWithArchiveName) {
  testing::TempDir dir;
  const fs::path file = dir / "m.npz";
  NpzArchive z;
  z["x"] = NpyArray::from<int>(std::vector<int>{1, 2}, {2});
  writeNpz(file, z, false);
  std::string bytes = testing::readFileBytes(file);
  const std::size_t magic = bytes.find("NUMPY");
  ASSERT_NE(magic, std::string::npos);
  bytes[magic] = 'X';  // breaks the .npy magic but keeps the zip valid except for the CRC
  // Recompute the CRC so the zip layer accepts the member.
  const std::size_t data_start = magic - 1;
  const std::size_t npy_size = serializeNpy(z["x"]).size();
  const auto crc = static_cast<std::uint32_t>(crc32(
      0, reinterpret_cast<const Bytef*>(bytes.data() + data_start), static_cast<uInt>(npy_size)));
  for (std::size_t pos : {std::size_t{14}, bytes.find(std::string("PK\x01\x02", 4)) + 16})
    for (int k = 0; k < 4; ++k)
      bytes[pos + static_cast<std::size_t>(k)] = static_cast<char>((crc >> (8 * k)) & 0xff);
  testing::writeFileBytes(file, bytes);
  const std::string msg = testing::inputErrorOf([&] { readNpz(file); });
  EXPECT_EQ(msg.rfind(file.string() + ": member 'x.npy': not a .npy file", 0), 0u) << msg;
}

}  // namespace
}  // namespace og
