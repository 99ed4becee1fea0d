#include "og/io/npy.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "og/core/error.hpp"
#include "dataset_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

namespace fs = std::filesystem;

std::vector<std::byte> toBytes(const std::string& s) {
  std::vector<std::byte> b(s.size());
  if (!s.empty()) std::memcpy(b.data(), s.data(), s.size());
  return b;
}

/// A .npy v1.0 file from a header dict and raw data bytes.
std::string npyBytes(const std::string& dict, const std::string& data, int major = 1) {
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  const std::size_t len = dict.size();
  out += static_cast<char>(len & 0xff);
  out += static_cast<char>((len >> 8) & 0xff);
  if (major >= 2) out += std::string(2, '\0');
  return out + dict + data;
}

std::string le32(std::int32_t v) {
  std::string s(4, '\0');
  std::memcpy(s.data(), &v, 4);
  return s;
}

// --- float16 -----------------------------------------------------------------------------------

TEST(Float16, KnownValues) {
  EXPECT_EQ(floatToHalf(1.0f), 0x3c00);
  EXPECT_EQ(floatToHalf(-2.0f), 0xc000);
  EXPECT_EQ(floatToHalf(0.0f), 0x0000);
  EXPECT_EQ(floatToHalf(-0.0f), 0x8000);
  EXPECT_EQ(floatToHalf(65504.0f), 0x7bff);
  EXPECT_EQ(floatToHalf(65519.996f), 0x7bff);
  EXPECT_EQ(floatToHalf(65520.0f), 0x7c00);  // tie → even → overflow to inf
  EXPECT_EQ(floatToHalf(std::ldexp(1.0f, -14)), 0x0400);
  EXPECT_EQ(floatToHalf(std::ldexp(1.0f, -24)), 0x0001);
  EXPECT_EQ(floatToHalf(std::ldexp(1.0f, -25)), 0x0000);            // tie → even (0)
  EXPECT_EQ(floatToHalf(std::ldexp(3.0f, -25)), 0x0002);            // 1.5 ulp → even (2)
  EXPECT_EQ(floatToHalf(std::ldexp(1.0f, -25) * 1.0001f), 0x0001);  // just above the tie
  EXPECT_EQ(floatToHalf(std::numeric_limits<float>::denorm_min()), 0x0000);
  EXPECT_EQ(floatToHalf(std::numeric_limits<float>::infinity()), 0x7c00);
  EXPECT_EQ(floatToHalf(-std::numeric_limits<float>::infinity()), 0xfc00);
  EXPECT_EQ(floatToHalf(1e30f), 0x7c00);
  const std::uint16_t nan = floatToHalf(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(nan & 0x7c00, 0x7c00);
  EXPECT_NE(nan & 0x03ff, 0);
  EXPECT_EQ(floatToHalf(0.1f), 0x2e66);  // numpy: np.float16(0.1).view('u2') == 11878

  EXPECT_EQ(halfToFloat(0x3c00), 1.0f);
  EXPECT_EQ(halfToFloat(0x7bff), 65504.0f);
  EXPECT_EQ(halfToFloat(0x0001), std::ldexp(1.0f, -24));
  EXPECT_EQ(halfToFloat(0x03ff), std::ldexp(1023.0f, -24));
  EXPECT_EQ(halfToFloat(0x0400), std::ldexp(1.0f, -14));
  EXPECT_TRUE(std::signbit(halfToFloat(0x8000)));
  EXPECT_EQ(halfToFloat(0x8000), 0.0f);
  EXPECT_EQ(halfToFloat(0x7c00), std::numeric_limits<float>::infinity());
  EXPECT_EQ(halfToFloat(0xfc00), -std::numeric_limits<float>::infinity());
  EXPECT_TRUE(std::isnan(halfToFloat(0x7e00)));
}

TEST(Float16, EveryHalfRoundTrips) {
  for (std::uint32_t h = 0; h <= 0xffff; ++h) {
    const auto hh = static_cast<std::uint16_t>(h);
    const float f = halfToFloat(hh);
    if ((h & 0x7c00) == 0x7c00 && (h & 0x3ff) != 0) {
      ASSERT_TRUE(std::isnan(f)) << h;
      ASSERT_EQ(floatToHalf(f) & 0x7fff, (h & 0x7fff) | 0x200) << h;  // quiet, payload kept
    } else {
      ASSERT_EQ(floatToHalf(f), hh) << h;
    }
  }
}

TEST(Float16, MidpointsRoundToNearestEven) {
  for (std::uint32_t h = 0; h < 0x7bff; ++h) {
    const float lo = halfToFloat(static_cast<std::uint16_t>(h));
    const float hi = halfToFloat(static_cast<std::uint16_t>(h + 1));
    const float mid = (lo + hi) / 2;  // exact: one bit more than a half's mantissa
    ASSERT_EQ(static_cast<double>(mid), (static_cast<double>(lo) + hi) / 2);
    const std::uint32_t even = (h % 2 == 0) ? h : h + 1;
    ASSERT_EQ(floatToHalf(mid), even) << h;
    ASSERT_EQ(floatToHalf(-mid), even | 0x8000) << h;
    ASSERT_EQ(floatToHalf(std::nextafter(mid, 1e9f)), h + 1) << h;
    ASSERT_EQ(floatToHalf(std::nextafter(mid, 0.0f)), h) << h;
  }
}

// --- parsing hand-written bytes --------------------------------------------------------------

TEST(Npy, ParsesHandWrittenHeader) {
  std::string data;
  for (std::int16_t v : {std::int16_t{-3}, std::int16_t{0}, std::int16_t{1234}})
    data.append(reinterpret_cast<const char*>(&v), 2);
  const std::string dict = "{'descr': '<i2', 'fortran_order': False, 'shape': (3,), }          \n";
  const NpyArray a = parseNpy(toBytes(npyBytes(dict, data)), "hand.npy");
  EXPECT_EQ(a.dtype, DType::Int16);
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{3}));
  EXPECT_EQ(a.item_size, 2u);
  EXPECT_FALSE(a.fortran_order);
  EXPECT_EQ(a.as<int>(), (std::vector<int>{-3, 0, 1234}));
  EXPECT_EQ(a.as<double>(), (std::vector<double>{-3, 0, 1234}));
}

TEST(Npy, ParsesUnusualHeaderSpelling) {
  // Keys in another order, double quotes, no trailing comma, Python 2 longs, version 2.0.
  const std::string dict = "{\"shape\": (2L, 1L), \"fortran_order\": False, \"descr\": \"<u4\"}\n";
  const NpyArray a = parseNpy(toBytes(npyBytes(dict, le32(7) + le32(9), 2)), "odd.npy");
  EXPECT_EQ(a.dtype, DType::UInt32);
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{2, 1}));
  EXPECT_EQ(a.as<std::uint32_t>(), (std::vector<std::uint32_t>{7, 9}));
}

TEST(Npy, FortranOrderIsReturnedInCOrder) {
  // 2×3 array [[0,1,2],[3,4,5]] stored column-major: 0 3 1 4 2 5.
  std::string data;
  for (int v : {0, 3, 1, 4, 2, 5}) data += le32(v);
  const std::string dict = "{'descr': '<i4', 'fortran_order': True, 'shape': (2, 3), }\n";
  const NpyArray a = parseNpy(toBytes(npyBytes(dict, data)), "f.npy");
  EXPECT_TRUE(a.fortran_order);
  EXPECT_EQ(a.as<int>(), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(a.as<float>(), (std::vector<float>{0, 1, 2, 3, 4, 5}));
}

TEST(Npy, BigEndianIsConverted) {
  const std::string be_i4 = std::string("\x00\x00\x01\x02", 4) + std::string("\xff\xff\xff\xfe", 4);
  const NpyArray a = parseNpy(
      toBytes(npyBytes("{'descr': '>i4', 'fortran_order': False, 'shape': (2,), }\n", be_i4)),
      "be.npy");
  EXPECT_EQ(a.as<int>(), (std::vector<int>{258, -2}));
  // The stored data is little-endian after parsing.
  EXPECT_EQ(serializeNpy(a),
            serializeNpy(NpyArray::from<std::int32_t>(std::vector<std::int32_t>{258, -2}, {2})));

  const std::string be_f2("\x3c\x00\xc1\x00", 4);  // 1.0, -2.5
  const NpyArray h = parseNpy(
      toBytes(npyBytes("{'descr': '>f2', 'fortran_order': False, 'shape': (2,), }\n", be_f2)),
      "be16.npy");
  EXPECT_EQ(h.as<float>(), (std::vector<float>{1.0f, -2.5f}));

  const std::string be_u2 = std::string("\x00\x00\x00\x41", 4) + std::string("\x00\x00\x00\xe9", 4);
  const NpyArray u = parseNpy(
      toBytes(npyBytes("{'descr': '>U2', 'fortran_order': False, 'shape': (1,), }\n", be_u2)),
      "beU.npy");
  EXPECT_EQ(u.asStrings(), (std::vector<std::string>{"A\xc3\xa9"}));
}

TEST(Npy, ScalarAndEmptyArrays) {
  const NpyArray s =
      parseNpy(toBytes(npyBytes("{'descr': '<f8', 'fortran_order': False, 'shape': (), }\n",
                                std::string("\0\0\0\0\0\0\x0c\x40", 8))),
               "s.npy");
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(s.count(), 1u);
  EXPECT_EQ(s.as<double>(), (std::vector<double>{3.5}));

  const NpyArray e = parseNpy(
      toBytes(npyBytes("{'descr': '<f4', 'fortran_order': False, 'shape': (0, 5), }\n", "")),
      "e.npy");
  EXPECT_EQ(e.count(), 0u);
  EXPECT_TRUE(e.as<float>().empty());
  const NpyArray back = parseNpy(serializeNpy(e), "e2.npy");
  EXPECT_EQ(back.shape, (std::vector<std::size_t>{0, 5}));
}

// --- round trips -------------------------------------------------------------------------------

template <class T>
void roundTrip(DType expected, std::vector<T> values) {
  const NpyArray a = NpyArray::from<T>(values, {2, values.size() / 2});
  EXPECT_EQ(a.dtype, expected);
  EXPECT_EQ(a.item_size, sizeof(T));
  const std::vector<std::byte> bytes = serializeNpy(a);
  // The data starts on a 64-byte boundary, as numpy writes it.
  EXPECT_EQ((bytes.size() - a.data.size()) % 64, 0u);
  const NpyArray b = parseNpy(bytes, "rt.npy");
  EXPECT_EQ(b.dtype, expected);
  EXPECT_EQ(b.shape, a.shape);
  EXPECT_EQ(b.data, a.data);
  EXPECT_EQ(b.as<T>(), values);
}

TEST(Npy, EveryNumericDTypeRoundTrips) {
  roundTrip<std::int8_t>(DType::Int8, {-128, 0, 5, 127});
  roundTrip<std::uint8_t>(DType::UInt8, {0, 1, 200, 255});
  roundTrip<std::int16_t>(DType::Int16, {-32768, -1, 1, 32767});
  roundTrip<std::uint16_t>(DType::UInt16, {0, 1, 40000, 65535});
  roundTrip<std::int32_t>(DType::Int32,
                          {std::numeric_limits<std::int32_t>::min(), -7, 7, 2147483647});
  roundTrip<std::uint32_t>(DType::UInt32, {0, 1, 3000000000u, 4294967295u});
  roundTrip<std::int64_t>(DType::Int64, {std::numeric_limits<std::int64_t>::min(), -1, 1,
                                         std::numeric_limits<std::int64_t>::max()});
  roundTrip<std::uint64_t>(DType::UInt64,
                           {0, 1, 1ull << 63, std::numeric_limits<std::uint64_t>::max()});
  roundTrip<float>(DType::Float32, {-1.5f, 0.0f, 3.25f, 1e-30f});
  roundTrip<double>(DType::Float64, {-1.5, 0.1, 1e300, -0.0});

  const bool flags[] = {true, false, false, true};
  const NpyArray b = NpyArray::from<bool>(flags, {4});
  EXPECT_EQ(b.dtype, DType::Bool);
  const NpyArray back = parseNpy(serializeNpy(b), "b.npy");
  EXPECT_EQ(back.dtype, DType::Bool);
  EXPECT_EQ(back.as<int>(), (std::vector<int>{1, 0, 0, 1}));
  EXPECT_EQ(back.as<bool>(), (std::vector<bool>{true, false, false, true}));
}

TEST(Npy, Float16ArraysRoundTrip) {
  const std::vector<float> v = {1.0f, -2.5f, 0.1f, 65504.0f, 1e-7f, 70000.0f};
  const NpyArray a = NpyArray::float16From(v, {3, 2});
  EXPECT_EQ(a.dtype, DType::Float16);
  EXPECT_EQ(a.item_size, 2u);
  const NpyArray b = parseNpy(serializeNpy(a), "h.npy");
  const std::vector<float> f = b.as<float>();
  ASSERT_EQ(f.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_EQ(f[i], halfToFloat(floatToHalf(v[i])));
  EXPECT_EQ(f[2], 0.0999755859375f);
  EXPECT_TRUE(std::isinf(f[5]));
}

TEST(Npy, UnicodeRoundTrips) {
  const std::vector<std::string> s = {"chair", "", "sof\xc3\xa1", "\xe6\x97\xa5\xe6\x9c\xac",
                                      "\xf0\x9f\xaa\x91"};
  const NpyArray a = NpyArray::fromStrings(s);
  EXPECT_EQ(a.dtype, DType::Unicode);
  EXPECT_EQ(a.item_size, 4u * 5);  // "chair" is the longest, in code points
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{5}));
  const NpyArray b = parseNpy(serializeNpy(a), "u.npy");
  EXPECT_EQ(b.asStrings(), s);
  EXPECT_THROW((void)b.as<float>(), std::invalid_argument);
  EXPECT_THROW((void)NpyArray::from<int>(std::vector<int>{1}, {}).asStrings(),
               std::invalid_argument);

  const NpyArray empty = NpyArray::fromStrings({});
  EXPECT_EQ(empty.item_size, 4u);
  EXPECT_TRUE(parseNpy(serializeNpy(empty), "e.npy").asStrings().empty());
}

TEST(Npy, ConversionsSaturateAndMapBool) {
  const std::vector<float> v = {-1e10f, -1.7f, 0.0f, 2.9f, 1e10f, std::nanf("")};
  const NpyArray a = NpyArray::from<float>(v, {6});
  EXPECT_EQ(a.as<std::int32_t>(),
            (std::vector<std::int32_t>{std::numeric_limits<std::int32_t>::min(), -1, 0, 2,
                                       std::numeric_limits<std::int32_t>::max(), 0}));
  EXPECT_EQ(a.as<std::uint8_t>(), (std::vector<std::uint8_t>{0, 0, 0, 2, 255, 0}));
  EXPECT_EQ(a.as<bool>(), (std::vector<bool>{true, true, false, true, true, true}));
  EXPECT_THROW((void)NpyArray::from<int>(std::vector<int>{1, 2, 3}, {2}), std::invalid_argument);
}

TEST(Npy, WritesAndReadsFilesAtomically) {
  testing::TempDir dir;
  const std::vector<double> v = {1, 2, 3, 4, 5, 6};
  writeNpy(dir / "a.npy", NpyArray::from<double>(v, {3, 2}));
  const NpyArray a = readNpy(dir / "a.npy");
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{3, 2}));
  EXPECT_EQ(a.as<double>(), v);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
  EXPECT_THROW(writeNpy(dir / "no-such-folder" / "a.npy", a), InputError);
  NpyArray broken = a;
  broken.data.pop_back();
  EXPECT_THROW(writeNpy(dir / "b.npy", broken), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "b.npy"));
}

TEST(Npy, LargeHeaderUsesVersion2) {
  NpyArray a;
  a.dtype = DType::UInt8;
  a.item_size = 1;
  a.shape.assign(25000, 1);  // a header longer than 65535 bytes
  a.data.assign(1, std::byte{42});
  const std::vector<std::byte> bytes = serializeNpy(a);
  EXPECT_EQ(static_cast<int>(bytes[6]), 2);
  const NpyArray b = parseNpy(bytes, "big-header.npy");
  EXPECT_EQ(b.shape.size(), 25000u);
  EXPECT_EQ(b.as<int>(), (std::vector<int>{42}));
}

// --- errors ------------------------------------------------------------------------------------

TEST(Npy, BadInputNamesTheSource) {
  const std::string good =
      npyBytes("{'descr': '<i4', 'fortran_order': False, 'shape': (2,), }\n", le32(1) + le32(2));
  EXPECT_NE(testing::inputErrorOf([&] {
              parseNpy(toBytes("PK\x03\x04 not npy at all"), "x.npy");
            }).find("x.npy: not a .npy file"),
            std::string::npos);
  EXPECT_NE(testing::inputErrorOf([&] {
              parseNpy(toBytes(good.substr(0, good.size() - 1)), "t.npy");
            }).find("t.npy: truncated"),
            std::string::npos);
  for (std::size_t cut = 0; cut < good.size(); ++cut)
    EXPECT_THROW(parseNpy(toBytes(good.substr(0, cut)), "cut.npy"), InputError) << cut;

  const auto header = [&](const std::string& dict) {
    return toBytes(npyBytes(dict + "\n", le32(1) + le32(2)));
  };
  EXPECT_THROW(
      parseNpy(header("{'descr': [('a', '<i4')], 'fortran_order': False, 'shape': (2,), }"),
               "s.npy"),
      InputError);
  EXPECT_THROW(
      parseNpy(header("{'descr': '<c8', 'fortran_order': False, 'shape': (1,), }"), "c.npy"),
      InputError);
  EXPECT_THROW(parseNpy(header("{'descr': '<i4', 'shape': (2,), }"), "m.npy"), InputError);
  EXPECT_THROW(
      parseNpy(header("{'descr': '<i4', 'fortran_order': Maybe, 'shape': (2,), }"), "b.npy"),
      InputError);
  EXPECT_THROW(
      parseNpy(header("{'descr': '<i4', 'fortran_order': False, 'shape': (2, x), }"), "b.npy"),
      InputError);
  EXPECT_THROW(
      parseNpy(
          header("{'descr': '<i4', 'fortran_order': False, 'shape': (99999999999999999999,), }"),
          "o.npy"),
      InputError);
  EXPECT_THROW(
      parseNpy(
          header(
              "{'descr': '<i4', 'fortran_order': False, 'shape': (4294967296, 4294967296, 16), }"),
          "o.npy"),
      InputError);
  std::string v9 = good;
  v9[6] = 9;
  EXPECT_NE(testing::inputErrorOf([&] { parseNpy(toBytes(v9), "v9.npy"); }).find("version 9"),
            std::string::npos);

  testing::TempDir dir;
  const fs::path file = dir / "truncated.npy";
  testing::writeFileBytes(file, good.substr(0, good.size() - 3));
  const std::string msg = testing::inputErrorOf([&] { readNpy(file); });
  EXPECT_EQ(msg.rfind(file.string() + ": ", 0), 0u) << msg;
  EXPECT_NE(
      testing::inputErrorOf([&] { readNpy(dir / "missing.npy"); }).find("missing.npy: file not found"),
      std::string::npos);
}

// --- files written by numpy --------------------------------------------------------------------

TEST(NpyNumpyFixtures, Float16EdgeValues) {
  const NpyArray a = readNpy(fixtures::numpyFixture("f16.npy"));
  EXPECT_EQ(a.dtype, DType::Float16);
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{3, 4}));
  std::vector<std::uint16_t> bits(12);
  std::memcpy(bits.data(), a.data.data(), 24);
  // numpy: np.array([...], dtype='<f2').view('<u2')
  EXPECT_EQ(bits, (std::vector<std::uint16_t>{0, 32768, 1, 1023, 1024, 31743, 31744, 64512, 32256,
                                              15360, 49408, 11878}));
  const std::vector<float> f = a.as<float>();
  EXPECT_EQ(f[2], std::ldexp(1.0f, -24));
  EXPECT_EQ(f[5], 65504.0f);
  EXPECT_TRUE(std::isinf(f[6]) && f[6] > 0);
  EXPECT_TRUE(std::isnan(f[8]));
  EXPECT_EQ(f[10], -2.5f);
  // Our conversion of the same doubles gives numpy's bits.
  EXPECT_EQ(floatToHalf(6.097555160522461e-05f), 1023);
  EXPECT_EQ(floatToHalf(0.1f), 11878);
}

TEST(NpyNumpyFixtures, FortranOrderBoolScalarAndVersions) {
  const NpyArray f = readNpy(fixtures::numpyFixture("fortran_i4.npy"));
  EXPECT_TRUE(f.fortran_order);
  EXPECT_EQ(f.shape, (std::vector<std::size_t>{2, 3, 4}));
  std::vector<int> iota(24);
  for (int i = 0; i < 24; ++i) iota[static_cast<std::size_t>(i)] = i;
  EXPECT_EQ(f.as<int>(), iota);
  EXPECT_EQ(f.as<std::int64_t>()[13], 13);

  const NpyArray b = readNpy(fixtures::numpyFixture("bool.npy"));
  EXPECT_EQ(b.dtype, DType::Bool);
  EXPECT_EQ(b.as<int>(), (std::vector<int>{1, 0, 1, 0, 0, 1}));

  const NpyArray s = readNpy(fixtures::numpyFixture("scalar_f8.npy"));
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(s.as<double>(), (std::vector<double>{3.5}));

  EXPECT_EQ(readNpy(fixtures::numpyFixture("u8_i8.npy")).as<int>(), (std::vector<int>{0, 255, 7}));
  for (const char* name : {"v2_i2.npy", "v3_i2.npy"}) {
    const NpyArray v = readNpy(fixtures::numpyFixture(name));
    EXPECT_EQ(v.dtype, DType::Int16) << name;
    EXPECT_EQ(v.as<int>(), (std::vector<int>{-3, 0, 12345})) << name;
  }
}

TEST(NpyNumpyFixtures, UnicodeAndBigEndian) {
  const NpyArray u = readNpy(fixtures::numpyFixture("unicode.npy"));
  EXPECT_EQ(u.dtype, DType::Unicode);
  EXPECT_EQ(u.item_size, 20u);  // <U5
  EXPECT_EQ(u.asStrings(), (std::vector<std::string>{"chair", "table", "sof\xc3\xa1",
                                                     "\xe6\x97\xa5\xe6\x9c\xac"}));

  const NpyArray d = readNpy(fixtures::numpyFixture("big_f8.npy"));
  EXPECT_EQ(d.dtype, DType::Float64);
  EXPECT_EQ(d.as<double>(), (std::vector<double>{0, 0.25, 0.5, 0.75, 1.0, 1.25}));
  EXPECT_EQ(readNpy(fixtures::numpyFixture("big_u2.npy")).as<int>(), (std::vector<int>{1, 256, 65535}));
}

// --- real data ---------------------------------------------------------------------------------

TEST(NpyRealData, ScanNetVertices) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_vert_all.npy");
  const NpyArray a = readNpy(testing::dataDir() / "scannet-scene0000/scene0000_00_vert_all.npy");
  EXPECT_EQ(a.dtype, DType::Float32);
  ASSERT_EQ(a.shape, (std::vector<std::size_t>{81369, 6}));
  const std::vector<float> v = a.as<float>();
  float zmin = 1e9f, zmax = -1e9f;
  for (std::size_t i = 0; i < 81369; ++i) {
    for (int k = 0; k < 6; ++k) ASSERT_TRUE(std::isfinite(v[i * 6 + static_cast<std::size_t>(k)]));
    for (int k = 3; k < 6; ++k) {
      ASSERT_GE(v[i * 6 + static_cast<std::size_t>(k)], 0.0f);
      ASSERT_LE(v[i * 6 + static_cast<std::size_t>(k)], 255.0f);
    }
    zmin = std::min(zmin, v[i * 6 + 2]);
    zmax = std::max(zmax, v[i * 6 + 2]);
  }
  // An axis-aligned room about 3 m high.
  EXPECT_GT(zmax - zmin, 2.0f);
  EXPECT_LT(zmax - zmin, 4.0f);
}

TEST(NpyRealData, ClipTextFeaturesAreUnitRows) {
  OG_REQUIRE_DATA("clip/scannet200_text_features_vitb.npy");
  const NpyArray a = readNpy(testing::dataDir() / "clip/scannet200_text_features_vitb.npy");
  EXPECT_EQ(a.dtype, DType::Float16);
  ASSERT_EQ(a.shape, (std::vector<std::size_t>{200, 512}));
  const std::vector<float> v = a.as<float>();
  for (std::size_t r = 0; r < 200; ++r) {
    double sq = 0;
    for (std::size_t c = 0; c < 512; ++c)
      sq += static_cast<double>(v[r * 512 + c]) * v[r * 512 + c];
    EXPECT_NEAR(std::sqrt(sq), 1.0, 2e-3) << "row " << r;
  }
  // Re-serialising gives numpy's exact data bytes back.
  EXPECT_EQ(parseNpy(serializeNpy(a), "again").data, a.data);
}

}  // namespace
}  // namespace og
