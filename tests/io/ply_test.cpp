#include "og/io/ply.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "og/core/error.hpp"
#include "og/io/npy.hpp"
#include "testing.hpp"

namespace og {
namespace {

namespace fs = std::filesystem;
using Face = std::array<std::uint32_t, 3>;

const char* kAsciiPly =
    "ply\n"
    "format ascii 1.0\n"
    "comment made by hand\n"
    "obj_info nothing\n"
    "element vertex 4\n"
    "property float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty float ny\nproperty float nz\n"
    "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
    "property float quality\n"
    "property ushort label\n"
    "property int instance\n"
    "element face 2\n"
    "property list uchar int vertex_indices\n"
    "property uchar flags\n"
    "element edge 1\n"
    "property int vertex1\nproperty int vertex2\n"
    "end_header\n"
    "0 0 0 0 0 1 255 0 0 255 0.5 3 10\n"
    "1 0 0 0 0 1 0 255 0 255 0.5 3 10\n"
    "1 1 0 0 0 1 0 0 255 255 0.5 7 11\n"
    "0 1 0.5 0 0 -1 10 20 30 255 1.5 65535 -1\n"
    "4 0 1 2 3 9\n"
    "3 0 2 3 1\n"
    "0 1\n";

TEST(Ply, ReadsHandWrittenAscii) {
  testing::TempDir dir;
  testing::writeFileBytes(dir / "a.ply", kAsciiPly);
  const PlyMesh m = readPly(dir / "a.ply");
  ASSERT_EQ(m.cloud.size(), 4u);
  EXPECT_EQ(m.cloud.positions[3], Eigen::Vector3f(0, 1, 0.5f));
  ASSERT_TRUE(m.cloud.hasColors());
  EXPECT_EQ(m.cloud.colors[0], (Rgb8{255, 0, 0}));
  EXPECT_EQ(m.cloud.colors[3], (Rgb8{10, 20, 30}));
  ASSERT_TRUE(m.cloud.hasNormals());
  EXPECT_EQ(m.cloud.normals[3], Eigen::Vector3f(0, 0, -1));
  ASSERT_EQ(m.vertex_labels.size(), 2u);  // alpha and quality are not labels
  EXPECT_EQ(m.vertex_labels.at("label"), (std::vector<std::int64_t>{3, 3, 7, 65535}));
  EXPECT_EQ(m.vertex_labels.at("instance"), (std::vector<std::int64_t>{10, 10, 11, -1}));
  EXPECT_EQ(m.faces, (std::vector<Face>{{0, 1, 2}, {0, 2, 3}, {0, 2, 3}}));  // quad fan + triangle
}

/// Little builder for binary PLY bodies.
struct Body {
  std::string s;
  bool big = false;
  template <class T>
  Body& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    s.append(b, sizeof(T));
    return *this;
  }
};

std::string binaryPly() {
  std::string h =
      "ply\r\n"
      "format binary_little_endian 1.0\r\n"
      "element vertex 3\r\n"
      "property double x\r\nproperty double y\r\nproperty double z\r\n"
      "property uchar diffuse_red\r\nproperty uchar diffuse_green\r\nproperty uchar "
      "diffuse_blue\r\n"
      "property list uchar float texcoord\r\n"
      "property int label\r\n"
      "element material 2\r\n"
      "property list int uchar name\r\n"
      "property float shininess\r\n"
      "element face 2\r\n"
      "property float w\r\n"
      "property list uchar uint vertex_index\r\n"
      "property int tag\r\n"
      "end_header\r\n";
  Body b;
  const double xyz[3][3] = {{1.5, -2.25, 3}, {0.1, 0.2, 0.3}, {-1e3, 0, 1e-3}};
  for (int i = 0; i < 3; ++i) {
    b.put(xyz[i][0]).put(xyz[i][1]).put(xyz[i][2]);
    b.put<std::uint8_t>(static_cast<std::uint8_t>(10 * i))
        .put<std::uint8_t>(20)
        .put<std::uint8_t>(250);
    b.put<std::uint8_t>(static_cast<std::uint8_t>(i));  // texcoord list of i floats
    for (int k = 0; k < i; ++k) b.put(0.5f);
    b.put<std::int32_t>(100 + i);
  }
  for (int m = 0; m < 2; ++m) {
    b.put<std::int32_t>(3);
    b.s += "abc";
    b.put(0.75f);
  }
  b.put(9.0f)
      .put<std::uint8_t>(3)
      .put<std::uint32_t>(0)
      .put<std::uint32_t>(1)
      .put<std::uint32_t>(2)
      .put<std::int32_t>(-5);
  b.put(9.0f).put<std::uint8_t>(5);
  for (std::uint32_t v : {2u, 1u, 0u, 1u, 2u}) b.put(v);
  b.put<std::int32_t>(-6);
  return h + b.s;
}

TEST(Ply, ReadsHandAssembledBinaryLittleEndian) {
  testing::TempDir dir;
  testing::writeFileBytes(dir / "b.ply", binaryPly());
  const PlyMesh m = readPly(dir / "b.ply");
  ASSERT_EQ(m.cloud.size(), 3u);
  EXPECT_EQ(m.cloud.positions[0], Eigen::Vector3f(1.5f, -2.25f, 3.0f));
  EXPECT_EQ(m.cloud.positions[1], Eigen::Vector3f(0.1f, 0.2f, 0.3f));  // double → float
  EXPECT_EQ(m.cloud.positions[2], Eigen::Vector3f(-1000.0f, 0.0f, 1e-3f));
  EXPECT_EQ(m.cloud.colors[2], (Rgb8{20, 20, 250}));
  EXPECT_FALSE(m.cloud.hasNormals());
  EXPECT_EQ(m.vertex_labels.at("label"), (std::vector<std::int64_t>{100, 101, 102}));
  EXPECT_EQ(m.vertex_labels.size(), 1u);
  EXPECT_EQ(m.faces, (std::vector<Face>{{0, 1, 2}, {2, 1, 0}, {2, 0, 1}, {2, 1, 2}}));
}

TEST(Ply, ReadsBinaryBigEndian) {
  std::string h =
      "ply\nformat binary_big_endian 1.0\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\nproperty short label\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  Body b;
  b.big = true;
  for (int i = 0; i < 3; ++i)
    b.put(static_cast<float>(i)).put(0.5f).put(-2.0f).put(static_cast<std::int16_t>(-i));
  b.put<std::uint8_t>(3).put<std::int32_t>(2).put<std::int32_t>(0).put<std::int32_t>(1);
  testing::TempDir dir;
  testing::writeFileBytes(dir / "be.ply", h + b.s);
  const PlyMesh m = readPly(dir / "be.ply");
  ASSERT_EQ(m.cloud.size(), 3u);
  EXPECT_EQ(m.cloud.positions[2], Eigen::Vector3f(2, 0.5f, -2));
  EXPECT_EQ(m.vertex_labels.at("label"), (std::vector<std::int64_t>{0, -1, -2}));
  EXPECT_EQ(m.faces, (std::vector<Face>{{2, 0, 1}}));
}

PlyMesh randomMesh(std::size_t n, bool colors, bool normals) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-10, 10);
  PlyMesh m;
  for (std::size_t i = 0; i < n; ++i) {
    m.cloud.positions.emplace_back(u(rng), u(rng), u(rng) * 1e-3f);
    if (colors)
      m.cloud.colors.push_back({static_cast<std::uint8_t>(rng()), static_cast<std::uint8_t>(rng()),
                                static_cast<std::uint8_t>(rng())});
    if (normals) m.cloud.normals.push_back(Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized());
    m.vertex_labels["label"].push_back(static_cast<std::int64_t>(rng() % 200));
    m.vertex_labels["instance"].push_back(static_cast<std::int64_t>(rng() % 1000) - 500);
  }
  for (std::size_t i = 0; i + 2 < n; i += 2)
    m.faces.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1),
                       static_cast<std::uint32_t>(i + 2)});
  return m;
}

void expectSameMesh(const PlyMesh& a, const PlyMesh& b) {
  EXPECT_EQ(a.cloud.positions, b.cloud.positions);
  EXPECT_EQ(a.cloud.colors, b.cloud.colors);
  EXPECT_EQ(a.cloud.normals, b.cloud.normals);
  EXPECT_EQ(a.vertex_labels, b.vertex_labels);
  EXPECT_EQ(a.faces, b.faces);
}

TEST(Ply, WriterRoundTripsBothFormats) {
  testing::TempDir dir;
  for (bool colors : {false, true})
    for (bool normals : {false, true})
      for (PlyFormat f : {PlyFormat::Ascii, PlyFormat::BinaryLittleEndian}) {
        const PlyMesh m = randomMesh(101, colors, normals);
        const fs::path file = dir / "m.ply";
        writePly(file, m, f);
        expectSameMesh(readPly(file), m);
        const std::string bytes = testing::readFileBytes(file);
        EXPECT_NE(bytes.find(f == PlyFormat::Ascii ? "format ascii 1.0"
                                                   : "format binary_little_endian 1.0"),
                  std::string::npos);
      }
  // An empty cloud is a valid file.
  writePly(dir / "empty.ply", PlyMesh{});
  EXPECT_TRUE(readPly(dir / "empty.ply").cloud.empty());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 2);
}

TEST(Ply, WriterRejectsInconsistentMeshes) {
  testing::TempDir dir;
  PlyMesh m = randomMesh(5, true, false);
  m.cloud.colors.pop_back();
  EXPECT_THROW(writePly(dir / "x.ply", m), std::invalid_argument);
  m = randomMesh(5, false, false);
  m.faces.push_back({0, 1, 5});
  EXPECT_THROW(writePly(dir / "x.ply", m), std::invalid_argument);
  m = randomMesh(5, false, false);
  m.vertex_labels["label"][0] = 1ll << 40;
  EXPECT_THROW(writePly(dir / "x.ply", m), std::invalid_argument);
  m = randomMesh(5, false, false);
  m.vertex_labels["bad name"] = std::vector<std::int64_t>(5, 0);
  EXPECT_THROW(writePly(dir / "x.ply", m), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "x.ply"));
  EXPECT_THROW(writePly(dir / "no-folder" / "x.ply", randomMesh(3, false, false)), InputError);
}

TEST(Ply, BadFilesAreInputErrorsNamingTheFile) {
  testing::TempDir dir;
  const fs::path f = dir / "bad.ply";
  const auto check = [&](const std::string& bytes, const std::string& expected) {
    testing::writeFileBytes(f, bytes);
    const std::string msg = testing::inputErrorOf([&] { readPly(f); });
    EXPECT_EQ(msg.rfind(f.string() + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << msg;
  };
  check("PLY\nformat ascii 1.0\n", "bad magic");
  check("", "bad magic");
  check("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header");
  check("ply\nformat utf8 1.0\nend_header\n", "unknown PLY format");
  check(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 "
      "2\n",
      "x, y or z");
  check("ply\nformat ascii 1.0\nelement vertex 1\nproperty complex x\nend_header\n",
        "property type");
  check("ply\nformat ascii 1.0\nelement face 0\nend_header\n", "no vertex element");

  const std::string ascii = kAsciiPly;
  const std::string header = ascii.substr(0, ascii.find("end_header\n") + 11);
  std::string five = ascii;
  five.replace(five.find("vertex 4"), 8, "vertex 5");
  check(five, "truncated");
  std::string one_face = ascii;
  one_face.replace(one_face.find("face 2"), 6, "face 1");
  check(one_face, "more data than the header declares");
  std::string bad_index = ascii;
  bad_index.replace(bad_index.find("3 0 2 3 1"), 9, "3 0 2 4 1");
  check(bad_index, "refers to vertex 4 of 4");
  std::string bad_number = ascii;
  bad_number.replace(bad_number.find("0.5 7 11"), 3, "0,5");
  check(bad_number, "bad number '0,5'");
  // Every cut of the ASCII body before its last token fails.
  const std::size_t last = ascii.rfind("0 1\n");
  for (std::size_t n = header.size(); n < last; n += 5) check(ascii.substr(0, n), "PLY");

  // Every cut of a binary file fails, header or body.
  const std::string bin = binaryPly();
  for (std::size_t n = 0; n < bin.size(); n += 3) check(bin.substr(0, n), "");
  check(bin + "x", "more data than the header declares");

  EXPECT_NE(
      testing::inputErrorOf([&] { readPly(dir / "missing.ply"); }).find("missing.ply: file not found"),
      std::string::npos);
}

TEST(PlyRealData, ScanNetVerticesRoundTrip) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_vert_all.npy");
  const NpyArray a = readNpy(testing::dataDir() / "scannet-scene0000/scene0000_00_vert_all.npy");
  const NpyArray l =
      readNpy(testing::dataDir() / "scannet-scene0000/scene0000_00_sem_label_all.npy");
  const std::vector<float> v = a.as<float>();
  PlyMesh m;
  const std::size_t n = a.shape[0];
  for (std::size_t i = 0; i < n; ++i) {
    m.cloud.positions.emplace_back(v[6 * i], v[6 * i + 1], v[6 * i + 2]);
    m.cloud.colors.push_back({static_cast<std::uint8_t>(v[6 * i + 3]),
                              static_cast<std::uint8_t>(v[6 * i + 4]),
                              static_cast<std::uint8_t>(v[6 * i + 5])});
  }
  m.vertex_labels["label"] = l.as<std::int64_t>();
  ASSERT_EQ(m.vertex_labels["label"].size(), n);
  testing::TempDir dir;
  writePly(dir / "scene.ply", m);
  EXPECT_EQ(fs::file_size(dir / "scene.ply"),
            testing::readFileBytes(dir / "scene.ply").find("end_header\n") + 11 + n * 19);
  expectSameMesh(readPly(dir / "scene.ply"), m);
  writePly(dir / "scene_ascii.ply", m, PlyFormat::Ascii);
  expectSameMesh(readPly(dir / "scene_ascii.ply"), m);
}

}  // namespace
}  // namespace og
