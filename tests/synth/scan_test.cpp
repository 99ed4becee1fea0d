#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <unordered_map>

#include "og/core/config.hpp"
#include "og/io/dataset.hpp"
#include "og/io/image_io.hpp"
#include "og/io/npy.hpp"
#include "og/io/ply.hpp"
#include "og/synth/scan_writer.hpp"
#include "og/synth/make_scan.hpp"
#include "og/synth/synth_scan.hpp"
#include "testing.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

SynthScanConfig smallConfig(std::uint64_t seed, int frames) {
  SynthScanConfig c;
  c.scene.seed = seed;
  c.camera.width = 160;
  c.camera.height = 120;
  c.max_frames = frames;
  c.cloud_spacing = 0.04;
  return c;
}

std::map<std::string, std::string> allFiles(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = og::testing::readFileBytes(e.path());
  return out;
}

Pose readPose(const fs::path& file) {
  std::ifstream in(file);
  Pose p;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) in >> p.matrix(r, c);
  return p;
}

/// Per frame: share of depth-visible ground-truth vertices whose instance-image pixel agrees.
double projectionAgreement(const fs::path& scan, const std::string& scene, const Intrinsics& K, std::size_t frames,
                           double tolerance, std::size_t* visible_out = nullptr) {
  const PlyMesh cloud = readPly(scan / (scene + "_vh_clean_2.ply"));
  const auto segs = loadJsonFile(scan / (scene + "_vh_clean_2.0.010000.segs.json"))["segIndices"].get<std::vector<std::uint32_t>>();
  EXPECT_EQ(segs.size(), cloud.cloud.size());
  std::size_t agree = 0, visible = 0;
  for (std::size_t f = 0; f < frames; ++f) {
    const std::string id = std::to_string(f);
    const auto depth = readPng16(scan / "depth" / (id + ".png"));
    const auto inst = readPng16(scan / "instance" / (id + ".png"));
    const Pose pose = readPose(scan / "pose" / (id + ".txt"));
    const Eigen::Matrix3d Rt = pose.rotation().transpose();
    const Eigen::Vector3d t = pose.translation();
    for (std::size_t i = 0; i < cloud.cloud.size(); ++i) {
      const Eigen::Vector3d p = Rt * (cloud.cloud.positions[i].cast<double>() - t);
      if (p.z() < 0.1) continue;
      const int x = static_cast<int>(std::lround(K.fx * p.x() / p.z() + K.cx));
      const int y = static_cast<int>(std::lround(K.fy * p.y() / p.z() + K.cy));
      if (!depth.contains(x, y) || depth(x, y) == 0) continue;
      if (std::abs(depth(x, y) / 1000.0 - p.z()) > tolerance) continue;
      ++visible;
      agree += inst(x, y) == segs[i];
    }
  }
  if (visible_out) *visible_out = visible;
  return visible ? static_cast<double>(agree) / static_cast<double>(visible) : 0.0;
}

TEST(SynthScan, SameSeedGivesByteIdenticalFiles) {
  og::testing::TempDir a, b, c;
  const auto sa = writeSynthScan(smallConfig(4, 5), a.path(), "synth_small_s4");
  writeSynthScan(smallConfig(4, 5), b.path(), "synth_small_s4");
  writeSynthScan(smallConfig(5, 5), c.path(), "synth_small_s4");
  const auto fa = allFiles(a.path()), fb = allFiles(b.path()), fc = allFiles(c.path());
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    ASSERT_TRUE(fb.count(name)) << name;
    EXPECT_TRUE(bytes == fb.at(name)) << name << " differs between two runs with the same seed";
  }
  EXPECT_NE(fa.at("synth_small_s4_vh_clean_2.ply"), fc.at("synth_small_s4_vh_clean_2.ply"));
  // Layout.
  EXPECT_EQ(sa.frames, 5u);
  for (const char* f : {"synth_small_s4_vh_clean_2.ply", "synth_small_s4_vh_clean_2.0.010000.segs.json",
                        "synth_small_s4.aggregation.json", "scannetv2-labels.combined.tsv", "gt/objects.json",
                        "gt/free_space.json", "gt/mesh.ply", "intrinsic/intrinsic_depth.txt",
                        "intrinsic/intrinsic_color.txt", "color/0.jpg", "depth/4.png", "instance/4.png", "pose/4.txt"})
    EXPECT_TRUE(fa.count(f)) << f;
  EXPECT_FALSE(fa.count("color/5.jpg"));
}

TEST(SynthScan, InstanceImagesAgreeWithVertexLabelsAndTheReaderReadsIt) {
  og::testing::TempDir dir;
  SynthScanConfig config = smallConfig(2, 8);
  config.cloud_spacing = 0.02;
  config.camera.width = 320;
  config.camera.height = 240;
  const auto summary = writeSynthScan(config, dir.path(), "synth_small_s2");
  const Intrinsics K = config.camera.intrinsics();
  std::size_t visible = 0;
  const double share = projectionAgreement(dir.path(), "synth_small_s2", K, summary.frames, 0.01, &visible);
  EXPECT_GT(visible, 20000u);
  EXPECT_GE(share, 0.95) << "share of depth-visible vertices whose instance pixel agrees";

  const auto objects = loadJsonFile(dir.path() / "gt" / "objects.json");
  EXPECT_EQ(objects["objects"].size(), summary.instances);
  EXPECT_EQ(objects["rooms"].size(), 1u);
  const auto free = loadJsonFile(dir.path() / "gt" / "free_space.json");
  EXPECT_EQ(free["cells"].size(), free["width"].get<std::size_t>() * free["height"].get<std::size_t>());

  // The ScanNet reader ingests it with its ground truth.
  const auto ds = openDataset(dir.path());
  EXPECT_EQ(ds->format(), "scannet");
  EXPECT_EQ(ds->frameCount(), summary.frames);
  EXPECT_NEAR(ds->intrinsics().fx, K.fx, 1e-4);
  const Frame f = ds->frame(3);
  EXPECT_EQ(f.depth.width(), 320);
  const auto gt = ds->groundTruth();
  ASSERT_TRUE(gt.has_value());
  EXPECT_EQ(gt->instance.size(), summary.vertices);
  std::map<std::string, std::uint32_t> ids;
  for (const auto& c : gt->classes) ids[c.name] = c.id;
  EXPECT_EQ(ids["chair"], 2u);
  EXPECT_EQ(ids["couch"], 6u);
  EXPECT_EQ(ids["wall"], 1u);
}

TEST(SynthScan, CloudHoldsOnlyPointsSomeFrameSees) {
  og::testing::TempDir dir;
  SynthScanConfig config = smallConfig(2, 8);
  config.camera.width = 320;
  config.camera.height = 240;
  const auto seen = writeSynthScan(config, dir / "seen", "s");
  config.observed_only = false;
  const auto all = writeSynthScan(config, dir / "all", "s");
  EXPECT_LT(seen.vertices, all.vertices);  // eight frames cannot see every surface
  EXPECT_GT(seen.vertices, all.vertices / 4);

  const PlyMesh cloud = readPly(dir / "seen" / "s_vh_clean_2.ply");
  ASSERT_EQ(cloud.cloud.size(), seen.vertices);
  const Intrinsics K = config.camera.intrinsics();
  std::vector<char> observed(cloud.cloud.size(), 0);
  for (std::size_t f = 0; f < seen.frames; ++f) {
    const std::string id = std::to_string(f);
    const auto depth = readPng16(dir / "seen" / "depth" / (id + ".png"));
    const Pose pose = readPose(dir / "seen" / "pose" / (id + ".txt"));
    const Eigen::Matrix3d Rt = pose.rotation().transpose();
    const Eigen::Vector3d t = pose.translation();
    for (std::size_t i = 0; i < cloud.cloud.size(); ++i) {
      const Eigen::Vector3d p = Rt * (cloud.cloud.positions[i].cast<double>() - t);
      if (p.z() <= 0) continue;
      const int x = static_cast<int>(std::lround(K.fx * p.x() / p.z() + K.cx));
      const int y = static_cast<int>(std::lround(K.fy * p.y() / p.z() + K.cy));
      if (!depth.contains(x, y) || depth(x, y) == 0) continue;
      // Depth is stored in millimetres: allow the rounding on top of the tolerance.
      if (std::abs(depth(x, y) / 1000.0 - p.z()) < config.observed_tolerance + 0.001) observed[i] = 1;
    }
  }
  std::size_t unseen = 0;
  for (char o : observed) unseen += !o;
  EXPECT_EQ(unseen, 0u);
}

TEST(SynthScan, TrajectoryWalksAtHeadHeightThroughFreeSpace) {
  SceneConfig sc;
  sc.preset = "medium";
  sc.seed = 3;
  const Scene scene = generateScene(sc);
  const FloorGrid grid = sceneFreeSpace(scene);
  std::vector<TrajectoryRegion> regions;
  for (const auto& r : scene.rooms) regions.push_back({r.min.cast<double>(), r.max.cast<double>()});
  TrajectoryConfig tc;
  const auto poses = planTrajectory(grid, regions, tc, 3);
  ASSERT_GT(poses.size(), 100u);
  EXPECT_LT(poses.size(), 900u);
  const auto cl = clearance(grid);
  std::vector<int> visits(scene.rooms.size(), 0);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Vector3d p = poses[i].translation();
    EXPECT_GE(p.z(), 1.3 - 1e-9);
    EXPECT_LE(p.z(), 1.6 + 1e-9);
    const auto [x, y] = grid.cellOf(p.head<2>());
    ASSERT_TRUE(grid.free(x, y)) << i;
    EXPECT_GE(cl[grid.index(x, y)], 0.2) << i;
    const Eigen::Matrix3d R = poses[i].rotation();
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
    EXPECT_NEAR(R.col(0).z(), 0.0, 1e-9);  // no roll: camera x stays horizontal
    if (i > 0) {
      EXPECT_LE((p - poses[i - 1].translation()).norm(), tc.speed * tc.frame_stride / tc.rate_hz + 1e-6);
    }
    for (std::size_t r = 0; r < scene.rooms.size(); ++r)
      if (p.x() > scene.rooms[r].min.x() && p.x() < scene.rooms[r].max.x()) ++visits[r];
  }
  for (int v : visits) EXPECT_GT(v, 30);
}

// Two 3 × 3 m rooms joined by a 0.5 m doorway, narrower than the path's preferred clearance
// (0.35 m): the path still visits the second room, through the doorway at a smaller clearance.
TEST(SynthScan, TrajectoryVisitsARoomBehindANarrowDoorway) {
  FloorGrid grid;
  grid.resolution = 0.05;
  grid.width = 120;
  grid.height = 60;
  grid.cells.assign(static_cast<std::size_t>(grid.width * grid.height), 1);
  for (int y = 0; y < grid.height; ++y) {
    const double cy = grid.center(60, y).y();
    if (cy < 1.3 || cy > 1.8) grid.cells[grid.index(60, y)] = 0;  // the wall between the rooms
  }
  const std::vector<TrajectoryRegion> regions{{{0, 0}, {3, 3}}, {{3.05, 0}, {6, 3}}};
  const auto poses = planTrajectory(grid, regions, TrajectoryConfig{}, 1);
  std::size_t second = 0;
  for (const Pose& p : poses) second += p.translation().x() > 3.05;
  EXPECT_GT(second, 30u) << poses.size() << " frames";
}

TEST(CloudScan, ScanNetRenderCoversInstancesAndDepthLiesOnTheVertices) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_vert_all.npy");
  const LabelledCloud cloud = readLabelledCloud(og::testing::dataDir() / "scannet-scene0000" / "scene0000_00_vert_all.npy");
  ASSERT_EQ(cloud.size(), 81369u);
  std::uint32_t kmax = 0;
  for (auto id : cloud.instance) kmax = std::max(kmax, id);
  EXPECT_EQ(kmax, 67u);
  CloudScanConfig config;
  config.camera.width = 320;
  config.camera.height = 240;
  config.max_frames = 40;
  og::testing::TempDir dir;
  const auto s = writeCloudScan(cloud, config, dir.path(), "scene0000_00");
  EXPECT_EQ(s.frames, 40u);
  EXPECT_EQ(s.instances, 67u);
  const double coverage = static_cast<double>(s.covered) / static_cast<double>(s.instances);
  std::cout << "[ScanNet render] instances with >= " << s.coverage_pixels << " px in some frame (320x240, 40 frames): "
            << s.covered << "/" << s.instances << " = " << coverage << "\n";
  EXPECT_GE(coverage, 0.85);

  // Every valid depth pixel back-projects to within the splat radius of a vertex.
  const Intrinsics K = config.camera.intrinsics();
  const std::vector<float> radii = splatRadii(cloud.cloud, config.splat);
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> voxels;
  auto key = [](int x, int y, int z) { return (static_cast<std::int64_t>(x) * 73856093) ^ (static_cast<std::int64_t>(y) * 19349663) ^ (static_cast<std::int64_t>(z) * 83492791); };
  const double cell = 0.1;
  for (std::uint32_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.cloud.positions[i];
    voxels[key(static_cast<int>(std::floor(p.x() / cell)), static_cast<int>(std::floor(p.y() / cell)), static_cast<int>(std::floor(p.z() / cell)))].push_back(i);
  }
  std::size_t pixels = 0, near = 0, in_front_violations = 0, projected = 0;
  for (std::size_t f = 0; f < s.frames; f += 5) {
    const std::string id = std::to_string(f);
    const auto depth = readPng16(dir.path() / "depth" / (id + ".png"));
    const Pose pose = readPose(dir.path() / "pose" / (id + ".txt"));
    for (int y = 0; y < depth.height(); y += 2)
      for (int x = 0; x < depth.width(); x += 2) {
        if (!depth(x, y)) continue;
        const double z = depth(x, y) / 1000.0;
        const Eigen::Vector3d w = pose.toWorld(Eigen::Vector3d((x - K.cx) / K.fx * z, (y - K.cy) / K.fy * z, z));
        bool covered = false;
        const int cx = static_cast<int>(std::floor(w.x() / cell)), cy = static_cast<int>(std::floor(w.y() / cell)), cz = static_cast<int>(std::floor(w.z() / cell));
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              auto it = voxels.find(key(cx + dx, cy + dy, cz + dz));
              if (it == voxels.end()) continue;
              for (auto i : it->second) covered = covered || (cloud.cloud.positions[i].cast<double>() - w).norm() <= radii[i] + 0.0015;
            }
        ++pixels;
        near += covered;
      }
    // No vertex is hidden behind the depth of its own centre pixel.
    const Eigen::Matrix3d Rt = pose.rotation().transpose();
    for (const auto& pw : cloud.cloud.positions) {
      const Eigen::Vector3d p = Rt * (pw.cast<double>() - pose.translation());
      if (p.z() < config.splat.near) continue;
      const int x = static_cast<int>(std::lround(K.fx * p.x() / p.z() + K.cx)), y = static_cast<int>(std::lround(K.fy * p.y() / p.z() + K.cy));
      if (!depth.contains(x, y)) continue;
      ++projected;
      if (depth(x, y) == 0 || depth(x, y) / 1000.0 > p.z() + 0.0006) ++in_front_violations;
    }
  }
  EXPECT_GT(pixels, 5000u);
  EXPECT_GE(static_cast<double>(near) / static_cast<double>(pixels), 0.999);
  EXPECT_GT(projected, 10000u);
  EXPECT_EQ(in_front_violations, 0u);
  const double share = projectionAgreement(dir.path(), "scene0000_00", K, 10, 0.03);
  EXPECT_GE(share, 0.9);
}

TEST(CloudScan, BadInputsNameTheFile) {
  og::testing::TempDir dir;
  EXPECT_THROW(readLabelledCloud(dir / "missing_vert_all.npy"), InputError);
  og::testing::writeFileBytes(dir / "x.txt", "hello");
  try {
    readLabelledCloud(dir / "x.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("_vert_all.npy"), std::string::npos);
  }
  const std::vector<float> v = {0, 0, 0, 1, 1, 1, 1, 2, 3, 4, 5, 6};
  writeNpy(dir / "a_vert_all.npy", NpyArray::from<float>(v, {2, 6}));
  writeNpy(dir / "a_ins_label_all.npy", NpyArray::from<std::uint32_t>(std::vector<std::uint32_t>{1, 2}, {2}));
  EXPECT_THROW(readLabelledCloud(dir / "a_vert_all.npy"), InputError);  // no _sem_label_all.npy
  writeNpy(dir / "a_sem_label_all.npy", NpyArray::from<std::uint32_t>(std::vector<std::uint32_t>{5, 6, 7}, {3}));
  EXPECT_THROW(readLabelledCloud(dir / "a_vert_all.npy"), InputError);  // length mismatch
  writeNpy(dir / "a_sem_label_all.npy", NpyArray::from<std::uint32_t>(std::vector<std::uint32_t>{5, 6}, {2}));
  const LabelledCloud c = readLabelledCloud(dir / "a_vert_all.npy");
  EXPECT_EQ(c.class_id, (std::vector<std::uint32_t>{2, 6}));  // NYU40 chair → 2, sofa → couch 6
  EXPECT_EQ(c.instance, (std::vector<std::uint32_t>{1, 2}));
  // A labelled PLY: instance ids 7 and 9 become 1 and 2, NYU40 25 (television) → tv (33).
  PlyMesh ply;
  ply.cloud.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  ply.cloud.colors = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  ply.vertex_labels["instance"] = {9, 7, 0};
  ply.vertex_labels["label"] = {25, 5, 0};
  writePly(dir / "c.ply", ply);
  const LabelledCloud p = readLabelledCloud(dir / "c.ply");
  EXPECT_EQ(p.instance, (std::vector<std::uint32_t>{2, 1, 0}));
  EXPECT_EQ(p.class_id, (std::vector<std::uint32_t>{33, 2, 0}));
  EXPECT_EQ(p.cloud.colors[1], (Rgb8{4, 5, 6}));
  ply.vertex_labels.erase("instance");
  writePly(dir / "d.ply", ply);
  EXPECT_THROW(readLabelledCloud(dir / "d.ply"), InputError);
}


// What `synth` runs: the scan, the oracle's perception and the report, committed together.
TEST(MakeScan, WritesTheScanItsPerceptionAndReport) {
  og::testing::TempDir dir;
  const ScanOutput out{.out = dir / "synth_small_s4", .perception = true, .encoder = TextEncoderKind::Hash,
                       .data_dir = {}, .report = dir / "report.json"};
  const std::string text = makeSynthScan(smallConfig(4, 3), out);
  EXPECT_TRUE(text.ends_with("text encoder hash-512 (asked for)\nwrote " + out.out.string() + "\n")) << text;
  EXPECT_TRUE(fs::exists(out.out / "perception/oracle.json"));
  EXPECT_TRUE(fs::exists(out.out / "perception/2.npz"));
  const auto report = nlohmann::json::parse(og::testing::readFileBytes(dir / "report.json"));
  EXPECT_EQ(report["frames"], 3);
  EXPECT_TRUE(report["stage_seconds"].contains("perception"));
  // The scan alone matches writeSynthScan's files.
  og::testing::TempDir alone;
  writeSynthScan(smallConfig(4, 3), alone.path(), "synth_small_s4");
  for (const auto& [name, bytes] : allFiles(alone.path()))
    EXPECT_TRUE(bytes == og::testing::readFileBytes(out.out / name)) << name;
}

TEST(MakeScan, WithoutPerceptionAndABadFolderLeavesNothing) {
  og::testing::TempDir dir;
  const std::string text = makeSynthScan(smallConfig(4, 2), {.out = dir / "s", .perception = false,
                                                             .encoder = TextEncoderKind::Auto, .data_dir = {}, .report = {}});
  EXPECT_NE(text.find("perception: not written (--no-perception)"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "s/perception"));
  EXPECT_FALSE(og::testing::inputErrorOf([&] {
    makeCloudScan(dir / "missing_vert_all.npy", CloudScanConfig{}, {.out = dir / "c", .perception = true,
                  .encoder = TextEncoderKind::Hash, .data_dir = {}, .report = {}});
  }).empty());
  EXPECT_FALSE(fs::exists(dir / "c"));
}

}  // namespace
}  // namespace og
