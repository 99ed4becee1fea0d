#pragma once
// Tiny datasets written by the tests: 8×6 frames, known depth, colours and poses.
#include <fmt/format.h>

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "og/core/image.hpp"
#include "og/io/image_io.hpp"

namespace og::fixtures {

namespace fs = std::filesystem;

constexpr int kW = 8, kH = 6;

/// Files written by numpy (tests/io/fixtures/make_fixtures.py), beside this header.
inline fs::path numpyFixture(const std::string& name) {
  return fs::path(__FILE__).parent_path() / "fixtures" / name;
}

inline void writeText(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
}

/// A depth PNG whose pixel (x, y) holds raw(x, y).
template <class F>
void writeDepthPng(const fs::path& file, F raw, int w = kW, int h = kH) {
  fs::create_directories(file.parent_path());
  Image<std::uint16_t> d(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d(x, y) = static_cast<std::uint16_t>(raw(x, y));
  writePng(file, d);
}

/// A constant-depth PNG.
inline void writeFlatDepth(const fs::path& file, std::uint16_t raw, int w = kW, int h = kH) {
  writeDepthPng(
      file, [raw](int, int) { return raw; }, w, h);
}

/// A PNG colour image with pixel (x, y) = (10x, 10y, seed).
inline ColorImage gradientImage(int seed, int w = kW, int h = kH) {
  ColorImage c(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      c(x, y) = {static_cast<std::uint8_t>(10 * x), static_cast<std::uint8_t>(10 * y),
                 static_cast<std::uint8_t>(seed)};
  return c;
}

inline void writeColorPng(const fs::path& file, int seed, int w = kW, int h = kH) {
  fs::create_directories(file.parent_path());
  writePng(file, gradientImage(seed, w, h));
}

/// A 4×4 as four lines of four numbers (ScanNet pose files).
inline std::string matrixText(const Eigen::Matrix4d& m) {
  std::string s;
  for (int r = 0; r < 4; ++r)
    s += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}\n", m(r, 0), m(r, 1), m(r, 2), m(r, 3));
  return s;
}

/// A 4×4 on one line, row-major (Replica traj.txt).
inline std::string matrixLine(const Eigen::Matrix4d& m) {
  std::string s;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) s += fmt::format("{}{:.17g}", (r || c) ? " " : "", m(r, c));
  return s + "\n";
}

/// A rigid transform: rotation by `angle` about z, then translation t.
inline Eigen::Matrix4d poseMatrix(double angle, const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = std::cos(angle);
  m(0, 1) = -std::sin(angle);
  m(1, 0) = std::sin(angle);
  m(1, 1) = std::cos(angle);
  m.topRightCorner<3, 1>() = t;
  return m;
}

/// A ScanNet SensReader export of n frames: depth raw 1000 + 100·i mm everywhere, colour PNGs
/// (or JPEGs) 8×6, pose i = translation (0.1·i, 0, 0), K fx = fy = 4, cx = 3.5, cy = 2.5.
inline void writeScanNet(const fs::path& folder, int n, bool jpeg = false) {
  for (int i = 0; i < n; ++i) {
    const std::string id = std::to_string(i);
    if (jpeg) {
      fs::create_directories(folder / "color");
      writeJpeg(folder / "color" / (id + ".jpg"), gradientImage(i), 95);
    } else {
      writeColorPng(folder / "color" / (id + ".png"), i);
    }
    writeFlatDepth(folder / "depth" / (id + ".png"), static_cast<std::uint16_t>(1000 + 100 * i));
    writeText(folder / "pose" / (id + ".txt"),
              matrixText(poseMatrix(0.0, Eigen::Vector3d(0.1 * i, 0, 0))));
  }
  writeText(folder / "intrinsic" / "intrinsic_depth.txt",
            "4 0 3.5 0\n0 4 2.5 0\n0 0 1 0\n0 0 0 1\n");
}

}  // namespace og::fixtures
