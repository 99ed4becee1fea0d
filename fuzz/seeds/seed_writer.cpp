// Writes the binary seed corpora of the fuzz targets with the project's own writers:
//   fuzz_seed_writer CORPUS_DIR   (scripts/fuzz --seeds runs it on fuzz/corpus)
// ply, npy, npz, png, jpeg, ogx and perception; the text corpora are checked-in files.
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "og/core/feature_matrix.hpp"
#include "og/core/image.hpp"
#include "og/core/point_cloud.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/image_io.hpp"
#include "og/io/npy.hpp"
#include "og/io/npz.hpp"
#include "og/io/ply.hpp"
#include "og/perception/perception_format.hpp"

namespace fs = std::filesystem;
using namespace og;

namespace {

void plySeeds(const fs::path& dir) {
  PlyMesh m;
  m.cloud.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.cloud.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {9, 9, 9}};
  m.vertex_labels["label"] = {1, 2, 3, 4};
  m.vertex_labels["instance"] = {0, 0, 7, 7};
  m.faces = {{0, 1, 2}, {0, 1, 3}, {1, 2, 3}};
  writePly(dir / "mesh_ascii.ply", m, PlyFormat::Ascii);
  writePly(dir / "mesh_binary.ply", m, PlyFormat::BinaryLittleEndian);
  PlyMesh c;
  c.cloud.positions = {{0.5f, 0.25f, -1}, {2, 3, 4}};
  c.cloud.normals = {{0, 0, 1}, {1, 0, 0}};
  writePly(dir / "cloud_normals_binary.ply", c);
  writePly(dir / "cloud_normals_ascii.ply", c, PlyFormat::Ascii);
  writePly(dir / "empty.ply", PlyMesh{}, PlyFormat::Ascii);
}

std::vector<std::pair<std::string, NpyArray>> npyArrays() {
  const std::vector<float> f = {0.5f, -1, 2, 3.25f, 4, 5};
  const std::vector<double> d = {1, 2, 3, 4};
  const std::vector<std::uint8_t> u8 = {0, 1, 255};
  const std::vector<std::int64_t> i64 = {-7};
  const std::vector<std::uint16_t> u16 = {1, 65535};
  const std::vector<std::int32_t> i32 = {1, -2, 3};
  const std::vector<std::uint32_t> u32 = {};
  std::vector<std::pair<std::string, NpyArray>> out;
  out.emplace_back("f32_2x3", NpyArray::from<float>(f, {2, 3}));
  NpyArray fortran = NpyArray::from<double>(d, {2, 2});
  fortran.fortran_order = true;
  out.emplace_back("f64_fortran", fortran);
  out.emplace_back("u8", NpyArray::from<std::uint8_t>(u8, {3}));
  out.emplace_back("i64_scalar", NpyArray::from<std::int64_t>(i64, {}));
  out.emplace_back("u16", NpyArray::from<std::uint16_t>(u16, {2}));
  out.emplace_back("i32_1x3x1", NpyArray::from<std::int32_t>(i32, {1, 3, 1}));
  out.emplace_back("u32_empty", NpyArray::from<std::uint32_t>(u32, {0, 5}));
  out.emplace_back("f16", NpyArray::float16From(f, {6}));
  out.emplace_back("unicode", NpyArray::fromStrings({"chair", "a lamp", "\xc3\xa9t\xc3\xa9"}));
  const bool b[] = {true, false};
  out.emplace_back("bool", NpyArray::from<bool>(std::span<const bool>(b, 2), {2}));
  return out;
}

void npySeeds(const fs::path& dir) {
  for (const auto& [name, a] : npyArrays()) writeNpy(dir / (name + ".npy"), a);
}

void npzSeeds(const fs::path& dir) {
  NpzArchive small;
  for (const auto& [name, a] : npyArrays())
    if (name == "f32_2x3" || name == "unicode" || name == "u8") small[name] = a;
  writeNpz(dir / "deflated.npz", small, true);
  writeNpz(dir / "stored.npz", small, false);
  NpzArchive one;
  one["x"] = npyArrays()[3].second;
  writeNpz(dir / "one_stored.npz", one, false);
  writeNpz(dir / "one_deflated.npz", one, true);
  writeNpz(dir / "empty.npz", NpzArchive{}, false);
}

void imageSeeds(const fs::path& png, const fs::path& jpeg) {
  ColorImage rgb(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x)
      rgb(x, y) = Rgb8{static_cast<std::uint8_t>(40 * x), static_cast<std::uint8_t>(80 * y), 128};
  GrayImage g8(4, 2);
  for (int i = 0; i < 8; ++i) g8(i % 4, i / 4) = static_cast<std::uint8_t>(i * 30);
  Image<std::uint16_t> g16(3, 3);
  for (int i = 0; i < 9; ++i) g16(i % 3, i / 3) = static_cast<std::uint16_t>(i * 7000);
  writePng(png / "rgb8.png", rgb);
  writePng(png / "gray8.png", g8);
  writePng(png / "gray16.png", g16);
  writePng(png / "one_pixel.png", GrayImage(1, 1, 7));
  ColorImage big(16, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      big(x, y) = Rgb8{static_cast<std::uint8_t>(16 * x), static_cast<std::uint8_t>(16 * y),
                       static_cast<std::uint8_t>(x * y)};
  writeJpeg(jpeg / "rgb16x16_q50.jpg", big, 50);
  writeJpeg(jpeg / "rgb5x3_q90.jpg", rgb, 90);
  writeJpeg(jpeg / "flat8x8_q10.jpg", ColorImage(8, 8, Rgb8{200, 10, 10}), 10);
}

NodeInput node(std::string label, Eigen::Vector3f lo, Eigen::Vector3f hi, std::size_t dim, float seed) {
  NodeInput in;
  in.label = std::move(label);
  in.confidence = 0.8f;
  in.caption = "a " + in.label;
  in.points = boxSurfacePoints(Box3f(lo, hi), 0.25f);
  for (std::size_t k = 0; k < dim; ++k) {
    in.visual_feature.push_back(std::sin(seed + 0.37f * float(k)));
    in.caption_feature.push_back(std::cos(seed + 0.11f * float(k)));
  }
  return in;
}

void ogxSeeds(const fs::path& dir) {
  using V = Eigen::Vector3f;
  OctreeGraph g = buildOctreeGraph({node("table", V(0, 0, 0), V(1, 1, 0.75f), 4, 0),
                                    node("cup", V(0.4f, 0.4f, 0.75f), V(0.5f, 0.5f, 0.85f), 4, 1),
                                    node("chair", V(-1, 0, 0), V(-0.5f, 0.5f, 0.9f), 4, 2)});
  g.metadata = R"({"encoder": "hash-4"})";
  saveOgx(g, dir / "three_nodes_f16.ogx");
  saveOgx(g, dir / "three_nodes_f32.ogx", OgxOptions{false});
  OctreeGraph one = buildOctreeGraph({node("box", V(0, 0, 0), V(0.5f, 0.5f, 0.5f), 0, 0)});
  saveOgx(one, dir / "one_node_no_features.ogx");
  saveOgx(OctreeGraph{}, dir / "empty.ogx");
}

void perceptionSeeds(const fs::path& dir) {
  FrameDetections d;
  MaskImage a(4, 3, 0), b(4, 3, 0);
  a(0, 0) = a(1, 0) = a(1, 1) = 1;
  b(3, 2) = b(2, 2) = 1;
  d.masks = {a, b};
  d.scores = {0.9f, 0.4f};
  d.features = FeatureMatrix(2, 4);
  d.features.row(0)[0] = 1;
  d.features.row(1)[2] = 0.5f;
  d.captions = {"a red chair", "a lamp"};
  d.caption_features = FeatureMatrix(2, 3, 0.25f);
  writePerceptionFrame(dir / "full_deflated.npz", d);
  writePerceptionFrame(dir / "full_stored.npz", d, {false, false, false});
  writePerceptionFrame(dir / "packed_f16.npz", d, {true, true, false});
  FrameDetections masks_only;
  masks_only.masks = {a};
  masks_only.scores = {1.0f};
  writePerceptionFrame(dir / "masks_only.npz", masks_only, {false, false, false});
  writePerceptionFrame(dir / "no_detections.npz", FrameDetections{}, {false, false, false});
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seed_writer CORPUS_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  for (const char* t : {"ply", "npy", "npz", "png", "jpeg", "ogx", "perception"})
    fs::create_directories(root / t);
  plySeeds(root / "ply");
  npySeeds(root / "npy");
  npzSeeds(root / "npz");
  imageSeeds(root / "png", root / "jpeg");
  ogxSeeds(root / "ogx");
  perceptionSeeds(root / "perception");
  return 0;
}
