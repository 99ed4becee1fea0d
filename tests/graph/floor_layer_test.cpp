// The floor layer: what a scan saw at floor level, its estimate of the floor height, and its
// place in the .ogx file (format version 2; version 1 files still read); the volume layer
// beside it (version 3).
#include "og/graph/floor_layer.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>

#include "og/core/error.hpp"
#include "og/graph/ogx.hpp"
#include "staged_scenes.hpp"
#include "testing.hpp"

namespace og {
namespace {

using V3 = Eigen::Vector3f;

// A 2 × 1 m floor at z = 0.30 sampled every 2 cm, a box standing on it (x 1.0–1.2, y 0.4–0.6,
// up to 0.8 m), a few points below the floor, and a table top at 0.75 m over x 0.2–0.4.
std::vector<V3> roomPoints() {
  std::vector<V3> p;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 50; ++j) p.emplace_back(0.02f * i, 0.02f * j, 0.30f);
  for (const V3& q : staged::boxSurface(V3(1.0f, 0.4f, 0.30f), V3(1.2f, 0.6f, 1.10f))) p.push_back(q);
  for (int i = 0; i < 5; ++i) p.emplace_back(0.1f * i, 0.9f, -0.5f);
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 10; ++j) p.emplace_back(0.2f + 0.02f * i, 0.1f + 0.02f * j, 1.05f);
  return p;
}

FloorCell at(const FloorLayer& layer, double x, double y) {
  const auto cell = layer.cellAt(x, y);
  EXPECT_TRUE(cell) << x << ", " << y;
  return cell ? layer.cells[*cell] : FloorCell::Unknown;
}

TEST(FloorLayer, FloorHeightIsTheDominantLowSurface) {
  const auto z = estimateFloorHeight(roomPoints());
  ASSERT_TRUE(z);
  EXPECT_NEAR(*z, 0.30, 1e-6);
  EXPECT_FALSE(estimateFloorHeight(std::vector<V3>{}));
  const std::vector<V3> nan{V3(NAN, 0, 0)};
  EXPECT_FALSE(estimateFloorHeight(nan));
}

TEST(FloorLayer, CellsAreFloorObstacleTravelledOrUnknown) {
  const std::vector<Eigen::Vector3d> cameras{{0.5, 0.5, 1.7},    // over observed floor
                                             {3.0, 0.5, 1.7},    // beyond the cloud: traversed
                                             {5.0, 0.5, 9.0}};   // a drone: ignored
  FloorLayerConfig config;
  const FloorLayer layer = buildFloorLayer(roomPoints(), cameras, config);
  EXPECT_NEAR(layer.floor_z, 0.30, 1e-6);
  EXPECT_EQ(layer.resolution, 0.05);
  EXPECT_EQ(at(layer, 0.51, 0.51), FloorCell::Observed);
  EXPECT_EQ(at(layer, 1.11, 0.51), FloorCell::Occupied);  // the box, in the obstacle band
  EXPECT_EQ(at(layer, 0.31, 0.21), FloorCell::Occupied);  // floor under the table top
  EXPECT_EQ(at(layer, 3.01, 0.51), FloorCell::Traversed);
  EXPECT_EQ(at(layer, 2.55, 0.51), FloorCell::Unknown);   // between the cloud and the camera
  EXPECT_FALSE(layer.cellAt(4.9, 0.5));                   // the drone did not extend it
  EXPECT_EQ(layer.count(FloorCell::Observed) + layer.count(FloorCell::Occupied) +
                layer.count(FloorCell::Traversed) + layer.count(FloorCell::Unknown),
            layer.cells.size());
  // A table top above the band (a ground robot passes under it) is not an obstacle.
  config.max_height = 0.6;
  EXPECT_EQ(at(buildFloorLayer(roomPoints(), cameras, config), 0.31, 0.21), FloorCell::Observed);
  config.floor_z = 5.0;  // nothing lies at that floor
  const FloorLayer high = buildFloorLayer(roomPoints(), {}, config);
  EXPECT_EQ(high.count(FloorCell::Observed) + high.count(FloorCell::Occupied), 0u);
  EXPECT_THROW(buildFloorLayer(std::vector<V3>{}, cameras, {}), InputError);
  FloorLayerConfig bad;
  bad.resolution = 0;
  EXPECT_THROW(buildFloorLayer(roomPoints(), cameras, bad), ConfigError);
}

TEST(FloorLayer, DepthPixelsOnTheFloorMakeItObserved) {
  // No scene point on the floor at z = 0.3 except the box (x 1.0–1.2, y 0.4–0.6); a camera
  // 1 m above (0.6, 0.5, 1.3) looks straight down (camera z = world −z).
  const std::vector<V3> box = staged::boxSurface(V3(1.0f, 0.4f, 0.30f), V3(1.2f, 0.6f, 1.10f));
  std::vector<V3> points = box;
  points.emplace_back(0.0f, 0.0f, 0.30f);  // the floor at two corners: the layer's extent
  points.emplace_back(1.25f, 1.05f, 0.30f);
  FloorLayerConfig config;
  config.depth_pixel_step = 1;
  FloorLayer layer = buildFloorLayer(points, {}, config);
  ASSERT_NEAR(layer.floor_z, 0.30, 1e-6);
  EXPECT_EQ(at(layer, 0.61, 0.51), FloorCell::Unknown);
  Intrinsics K;
  K.fx = K.fy = 100;
  K.cx = K.cy = 50;
  K.width = K.height = 100;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // camera x → x, y → −y, z → −z
  m.topRightCorner<3, 1>() = Eigen::Vector3d(0.6, 0.5, 1.3);
  DepthImage depth(100, 100, 1.0f);  // the floor, 1 m below: x, y in 0.1–1.1, 0.0–1.0
  for (int v = 0; v < 10; ++v)
    for (int u = 0; u < 10; ++u) depth(u, v) = 0.5f;  // 0.8 m above the floor: not floor
  observeFloorInDepth(layer, depth, K, Pose::fromMatrix(m), config);
  EXPECT_EQ(at(layer, 0.61, 0.51), FloorCell::Observed);
  EXPECT_EQ(at(layer, 0.16, 0.06), FloorCell::Observed);
  EXPECT_EQ(at(layer, 1.11, 0.51), FloorCell::Occupied);  // a scene point in the band wins
  EXPECT_EQ(at(layer, 0.12, 0.97), FloorCell::Unknown);   // the pixels that saw 0.8 m up
  EXPECT_EQ(at(layer, 0.03, 0.51), FloorCell::Unknown);   // outside the view
  const std::size_t observed = layer.count(FloorCell::Observed);
  config.depth_max_range = 0.9;  // the floor lies beyond it: nothing more
  FloorLayer far = buildFloorLayer(points, {}, config);
  observeFloorInDepth(far, depth, K, Pose::fromMatrix(m), config);
  EXPECT_EQ(far.count(FloorCell::Observed), 2u);
  Eigen::Matrix4d nan = m;
  nan(0, 3) = NAN;
  observeFloorInDepth(far, depth, K, Pose::fromMatrix(nan), FloorLayerConfig{});
  EXPECT_EQ(far.count(FloorCell::Observed), 2u);
  EXPECT_GT(observed, 300u);
  FloorLayerConfig bad;
  bad.depth_pixel_step = 0;
  EXPECT_THROW(bad.validate(), ConfigError);
}

OctreeGraph graphWithLayer() {
  std::vector<NodeInput> in{staged::object("box", V3(1.0f, 0.4f, 0.3f), V3(1.2f, 0.6f, 1.1f), 4, 1)};
  OctreeGraph g = buildOctreeGraph(std::move(in));
  g.floor_layer = buildFloorLayer(roomPoints(), std::vector<Eigen::Vector3d>{{0.5, 0.5, 1.7}});
  return g;
}

std::uint32_t u32At(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

TEST(FloorLayer, OgxRoundTripsItRunLengthEncoded) {
  const OctreeGraph g = graphWithLayer();
  const auto bytes = serializeOgx(g);
  EXPECT_EQ(u32At(bytes, 8), kOgxVersion);
  EXPECT_EQ(kOgxVersion, 3u);
  const OctreeGraph back = parseOgx(bytes, "layer.ogx");
  ASSERT_TRUE(back.floor_layer);
  EXPECT_EQ(*back.floor_layer, *g.floor_layer);
  const OgxStorage s = ogxStorage(g);
  EXPECT_EQ(s.total(), bytes.size());
  EXPECT_GT(s.floor_layer, 4u);
  // Runs: fewer bytes than one per cell.
  EXPECT_LT(s.floor_layer, g.floor_layer->cells.size());
  OctreeGraph none = g;
  none.floor_layer.reset();
  EXPECT_FALSE(parseOgx(serializeOgx(none), "none.ogx").floor_layer);
  EXPECT_EQ(ogxStorage(none).floor_layer, 4u);
}

/// The bytes of an older file: the current file of a graph without layers, less its empty
/// volume-layer section (version 2) and floor-layer section (version 1), with the header's
/// version, payload size and checksum redone.
std::vector<std::uint8_t> asVersion(std::vector<std::uint8_t> b, std::uint32_t version) {
  b.resize(b.size() - 4 * (kOgxVersion - version));
  std::memcpy(b.data() + 8, &version, 4);
  const std::uint64_t payload = b.size() - kOgxHeaderBytes;
  std::memcpy(b.data() + 60, &payload, 8);
  const auto crc = static_cast<std::uint32_t>(
      crc32(0L, b.data() + kOgxHeaderBytes, static_cast<uInt>(payload)));
  std::memcpy(b.data() + 68, &crc, 4);
  return b;
}

TEST(FloorLayer, Version1And2FilesStillRead) {
  OctreeGraph g = graphWithLayer();
  g.floor_layer.reset();
  for (std::uint32_t version : {1u, 2u}) {
    SCOPED_TRACE(version);
    const OctreeGraph old = parseOgx(asVersion(serializeOgx(g), version), "old.ogx");
    EXPECT_FALSE(old.floor_layer);
    EXPECT_FALSE(old.volume_layer);
    ASSERT_EQ(old.nodes.size(), 1u);
    EXPECT_EQ(old.nodes[0].octree, g.nodes[0].octree);
  }
}

// The volume layer: voxels holding scene points, bit-packed in the file after the floor layer.
TEST(VolumeLayer, VoxelsHoldingPointsRoundTrip) {
  VolumeLayerConfig config;
  const VolumeLayer layer = buildVolumeLayer(roomPoints(), config);
  EXPECT_EQ(layer.resolution, 0.1);
  EXPECT_TRUE(layer.origin.isApprox(Eigen::Vector3d(0, 0, -0.5), 1e-6)) << layer.origin.transpose();
  // x 0–2 (21 voxels: 2.0 is in the last), y 0–1 (10: 0.9 and 1.0), z -0.5–1.1 (17).
  EXPECT_EQ(layer.size, Eigen::Vector3i(21, 11, 17));
  auto occupiedAt = [&](double x, double y, double z) {
    const Eigen::Vector3i c = ((Eigen::Vector3d(x, y, z) - layer.origin) / layer.resolution).array().floor().cast<int>();
    return layer.at(c.x(), c.y(), c.z());
  };
  EXPECT_TRUE(occupiedAt(0.55, 0.55, 0.35));   // the floor
  EXPECT_FALSE(occupiedAt(0.55, 0.55, 0.65));  // above it
  EXPECT_TRUE(occupiedAt(1.05, 0.45, 0.75));   // the box's side
  EXPECT_FALSE(occupiedAt(1.15, 0.55, 0.75));  // inside the box: no points
  EXPECT_TRUE(occupiedAt(0.25, 0.15, 1.05));   // the table top
  EXPECT_GT(layer.count(), 100u);

  OctreeGraph g = graphWithLayer();
  g.volume_layer = layer;
  const auto bytes = serializeOgx(g);
  const OctreeGraph back = parseOgx(bytes, "v.ogx");
  ASSERT_TRUE(back.volume_layer);
  EXPECT_EQ(*back.volume_layer, layer);
  ASSERT_TRUE(back.floor_layer);
  const OgxStorage s = ogxStorage(g);
  EXPECT_EQ(s.total(), bytes.size());
  EXPECT_EQ(s.volume_layer, 4 + 4 * 8 + 4 * 4 + (layer.occupied.size() + 7) / 8);  // not carved
  EXPECT_THROW(buildVolumeLayer(std::vector<V3>{V3(NAN, 0, 0)}), InputError);
  config.resolution = 0.001;
  EXPECT_THROW(buildVolumeLayer(roomPoints(), config), ConfigError);
}

// Carving: a ray marks the voxels before its end point's as observed free, never an occupied
// one, and is clipped to the layer; the carved layer round-trips through the file.
TEST(VolumeLayer, DepthRaysCarveObservedFreeSpace) {
  VolumeLayer layer;
  layer.origin = Eigen::Vector3d(0, 0, 0);
  layer.resolution = 0.1;
  layer.size = Eigen::Vector3i(20, 10, 10);
  layer.occupied.assign(2000, 0);
  layer.occupied[layer.index(8, 5, 5)] = 1;  // one occupied voxel on the ray's way
  // A camera at (-0.5, 0.55, 0.55) looking along +x (camera z = world x): pixel (1, 1) of a
  // 3 x 3 image with f = 1, c = 1 is the optical axis.
  Intrinsics K;
  K.fx = K.fy = 1;
  K.cx = K.cy = 1;
  K.width = K.height = 3;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera x → −y, y → −z, z → +x
  m.topRightCorner<3, 1>() = Eigen::Vector3d(-0.5, 0.55, 0.55);
  DepthImage depth(3, 3, 0.0f);
  depth(1, 1) = 1.65f;  // ends at x = 1.15: voxel 11
  carveVolumeLayer(layer, depth, K, Pose::fromMatrix(m), 1);
  ASSERT_TRUE(layer.carved());
  for (int x = 0; x < 20; ++x) {
    SCOPED_TRACE(x);
    EXPECT_EQ(layer.freeAt(x, 5, 5), x <= 10 && x != 8);  // the end voxel 11 and beyond stay unknown
  }
  EXPECT_EQ(layer.freeCount(), 10u);
  EXPECT_FALSE(layer.freeAt(5, 4, 5));
  depth(1, 1) = 9.0f;  // beyond max_range: nothing more
  carveVolumeLayer(layer, depth, K, Pose::fromMatrix(m), 1, 6.0);
  EXPECT_EQ(layer.freeCount(), 10u);

  OctreeGraph g = graphWithLayer();
  g.volume_layer = layer;
  const OctreeGraph back = parseOgx(serializeOgx(g), "carved.ogx");
  ASSERT_TRUE(back.volume_layer);
  EXPECT_EQ(*back.volume_layer, layer);
  EXPECT_EQ(ogxStorage(g).volume_layer, 4 + 4 * 8 + 4 * 4 + 2 * 250u);
}

TEST(VolumeLayer, CorruptLayersAreNamedErrors) {
  OctreeGraph g = graphWithLayer();
  g.volume_layer = buildVolumeLayer(roomPoints());
  auto bytes = serializeOgx(g);
  // The first size entry: after the section length (4) and origin, resolution (4 × 8).
  const std::size_t section = bytes.size() - ogxStorage(g).volume_layer;
  const std::uint32_t huge = 200'000;
  std::memcpy(bytes.data() + section + 4 + 32, &huge, 4);
  const std::uint64_t payload = bytes.size() - kOgxHeaderBytes;
  const auto crc = static_cast<std::uint32_t>(
      crc32(0L, bytes.data() + kOgxHeaderBytes, static_cast<uInt>(payload)));
  std::memcpy(bytes.data() + 68, &crc, 4);
  const std::string error = testing::inputErrorOf([&] { parseOgx(bytes, "bad_volume.ogx"); });
  EXPECT_NE(error.find("bad_volume.ogx"), std::string::npos) << error;
  EXPECT_NE(error.find("volume layer dimension 200000"), std::string::npos) << error;
}

TEST(FloorLayer, CorruptLayersAreNamedErrors) {
  const OctreeGraph g = graphWithLayer();
  auto bytes = serializeOgx(g);
  // The first run's state byte: after the section length (4), origin, resolution, floor (4 × 8),
  // width, height and run count (3 × 4) at the end of the edges.
  const std::size_t section = bytes.size() - ogxStorage(g).floor_layer - ogxStorage(g).volume_layer;
  const std::size_t state = section + 4 + 32 + 12;
  ASSERT_LE(bytes[state], 3u);
  bytes[state] = 7;
  const std::uint64_t payload = bytes.size() - kOgxHeaderBytes;
  const auto crc = static_cast<std::uint32_t>(
      crc32(0L, bytes.data() + kOgxHeaderBytes, static_cast<uInt>(payload)));
  std::memcpy(bytes.data() + 68, &crc, 4);
  try {
    parseOgx(bytes, "bad_layer.ogx");
    FAIL() << "no error for a corrupt floor layer";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_layer.ogx"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("floor layer run 0"), std::string::npos) << e.what();
  }
}

TEST(FloorLayer, PictureHasOnePixelBlockPerCell) {
  const OctreeGraph g = graphWithLayer();
  const ColorImage img = floorLayerImage(*g.floor_layer, 3);
  EXPECT_EQ(img.width(), g.floor_layer->width * 3);
  EXPECT_EQ(img.height(), g.floor_layer->height * 3);
  // The box's cell is red, north up: row y of the layer is image row (height − 1 − y).
  const auto cell = *g.floor_layer->cellAt(1.11, 0.51);
  const int x = static_cast<int>(cell % g.floor_layer->width), y = static_cast<int>(cell / g.floor_layer->width);
  const Rgb8 c = img(3 * x + 1, 3 * (g.floor_layer->height - 1 - y) + 1);
  EXPECT_EQ(c.r, 210);
  EXPECT_EQ(c.g, 40);
}

}  // namespace
}  // namespace og
