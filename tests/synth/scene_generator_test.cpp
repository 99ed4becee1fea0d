#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "og/synth/classes.hpp"
#include "og/synth/free_space.hpp"
#include "og/synth/labelled_cloud.hpp"
#include "og/synth/scene_generator.hpp"

namespace og {
namespace {

Scene make(const std::string& preset, std::uint64_t seed) {
  SceneConfig c;
  c.preset = preset;
  c.seed = seed;
  return generateScene(c);
}

bool overlap(const Box3f& a, const Box3f& b, float tol) {
  for (int i = 0; i < 3; ++i)
    if (std::min(a.max()[i], b.max()[i]) - std::max(a.min()[i], b.min()[i]) <= tol) return false;
  return true;
}

/// The object rests on an upward face of its supporter (or hangs under the ceiling / on a wall).
bool supported(const Scene& s, const SceneObject& o) {
  const SceneObject& sup = s.object(o.supported_by);
  const Box3f b = o.bounds();
  const Eigen::Vector2f c = 0.5f * (b.min().head<2>() + b.max().head<2>());
  if (sup.label == "ceiling") return std::abs(b.max().z() - sup.bounds().min().z()) < 1e-4f;
  if (sup.label == "wall") {
    for (const auto& p : sup.parts)  // touches the wall's room-side face and lies within it
      for (int axis = 0; axis < 2; ++axis) {
        const bool touch = std::abs(b.min()[axis] - p.box.max()[axis]) < 1e-4f || std::abs(b.max()[axis] - p.box.min()[axis]) < 1e-4f;
        const int other = 1 - axis;
        if (touch && b.min()[other] >= p.box.min()[other] - 1e-4f && b.max()[other] <= p.box.max()[other] + 1e-4f &&
            b.min().z() >= p.box.min().z() && b.max().z() <= p.box.max().z())
          return true;
      }
    return false;
  }
  for (const auto& p : sup.parts) {
    if (std::abs(p.box.max().z() - b.min().z()) > 1e-4f) continue;
    if (c.x() >= p.box.min().x() && c.x() <= p.box.max().x() && c.y() >= p.box.min().y() && c.y() <= p.box.max().y())
      return true;
  }
  return false;
}

TEST(SceneGenerator, SameSeedSameSceneOtherSeedOther) {
  const Scene a = make("medium", 7), b = make("medium", 7), c = make("medium", 8);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].label, b.objects[i].label);
    ASSERT_EQ(a.objects[i].parts.size(), b.objects[i].parts.size());
    for (std::size_t k = 0; k < a.objects[i].parts.size(); ++k) {
      EXPECT_EQ(a.objects[i].parts[k].box.min(), b.objects[i].parts[k].box.min());
      EXPECT_EQ(a.objects[i].parts[k].box.max(), b.objects[i].parts[k].box.max());
    }
  }
  EXPECT_NE(a.bounds().max(), c.bounds().max());
  EXPECT_EQ(a.name, "synth_medium_s7");
}

TEST(SceneGenerator, PresetsHaveTheirRoomsAndObjectCounts) {
  const std::map<std::string, std::pair<std::size_t, std::pair<std::size_t, std::size_t>>> want = {
      {"small", {1, {12, 30}}}, {"medium", {2, {32, 60}}}, {"large", {3, {95, 160}}}};
  for (const auto& [preset, w] : want) {
    const Scene s = make(preset, 3);
    EXPECT_EQ(s.rooms.size(), w.first) << preset;
    EXPECT_GE(s.furnitureCount(), w.second.first) << preset;
    EXPECT_LE(s.furnitureCount(), w.second.second) << preset;
    std::size_t walls = 0, floors = 0, ceilings = 0;
    for (const auto& o : s.objects) {
      EXPECT_EQ(o.id, static_cast<std::uint32_t>(&o - s.objects.data()) + 1);
      walls += o.label == "wall";
      floors += o.label == "floor";
      ceilings += o.label == "ceiling";
    }
    EXPECT_EQ(walls, 4 * s.rooms.size());
    EXPECT_EQ(floors, s.rooms.size());
    EXPECT_EQ(ceilings, s.rooms.size());
  }
}

TEST(SceneGenerator, ClassesAreScanNet200AndVaried) {
  std::set<std::string> classes;
  std::map<std::string, int> medium_counts;
  for (const auto& preset : {"small", "medium", "large"})
    for (std::uint64_t seed : {1, 2}) {
      const Scene s = make(preset, seed);
      for (const auto& o : s.objects) {
        const auto c = findSynthClass(o.label);
        ASSERT_TRUE(c.has_value()) << o.label;
        EXPECT_EQ(c->scannet200_id, o.class_id) << o.label;
        if (!o.structure) classes.insert(o.label);
        if (std::string(preset) == "medium" && seed == 1) ++medium_counts[o.label];
      }
    }
  EXPECT_GE(classes.size(), 20u);
  for (const char* need : {"chair", "couch", "table", "bed", "pillow", "tv", "nightstand", "picture", "door", "window",
                           "lamp", "toilet", "sink", "bathtub", "monitor", "desk", "book"})
    EXPECT_TRUE(classes.count(need)) << need;
  // Several instances of common classes, so queries need relations to be unambiguous.
  EXPECT_GE(medium_counts["chair"], 4);
  EXPECT_GE(medium_counts["pillow"], 3);
  EXPECT_GE(medium_counts["nightstand"] + medium_counts["end table"], 2);
}

class SceneInvariants : public ::testing::TestWithParam<std::pair<const char*, int>> {};

TEST_P(SceneInvariants, NoInterpenetrationSupportAndConnectedFloor) {
  const auto [preset, seed] = GetParam();
  const Scene s = make(preset, static_cast<std::uint64_t>(seed));
  // Parts of different objects never overlap by more than 1 mm.
  std::vector<std::pair<Box3f, std::uint32_t>> parts;
  for (const auto& o : s.objects)
    for (const auto& p : o.parts) parts.push_back({p.box, o.id});
  for (std::size_t i = 0; i < parts.size(); ++i)
    for (std::size_t j = i + 1; j < parts.size(); ++j)
      if (parts[i].second != parts[j].second) {
        EXPECT_FALSE(overlap(parts[i].first, parts[j].first, 1e-3f))
            << s.object(parts[i].second).label << " " << parts[i].second << " vs " << s.object(parts[j].second).label << " "
            << parts[j].second;
      }
  // Every object stands on something, hangs on a wall or the ceiling, or is a door/window.
  for (const auto& o : s.objects) {
    if (o.structure) continue;
    const Box3f b = o.bounds();
    const auto& room = s.rooms[static_cast<std::size_t>(o.room)];
    EXPECT_GE(b.min().z(), -1e-4f) << o.label;
    EXPECT_LE(b.max().z(), room.height + 1e-4f) << o.label;
    if (o.supported_by == 0) {
      EXPECT_TRUE(o.label == "door" || o.label == "window") << o.label << " " << o.id;
      continue;
    }
    EXPECT_TRUE(supported(s, o)) << o.label << " " << o.id << " on " << s.object(o.supported_by).label;
  }
  // The free floor is one region for a 0.25 m agent, in every room.
  const FloorGrid g = sceneFreeSpace(s);
  const auto cl = clearance(g);
  const auto [labels, count] = freeComponents(g, cl, 0.25);
  EXPECT_EQ(count, 1);
  for (const auto& room : s.rooms) {
    std::size_t n = 0;
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const auto c = g.center(x, y);
        if (labels[g.index(x, y)] == 0 && c.x() > room.min.x() && c.x() < room.max.x() && c.y() > room.min.y() && c.y() < room.max.y())
          ++n;
      }
    EXPECT_GT(n * 0.0025, 0.25 * (room.max - room.min).prod()) << room.type;  // ≥ 25 % of the floor reachable
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, SceneInvariants,
                         ::testing::Values(std::make_pair("small", 1), std::make_pair("small", 2), std::make_pair("small", 3),
                                           std::make_pair("medium", 4), std::make_pair("medium", 5), std::make_pair("large", 6)));

TEST(FreeSpace, ObstaclesAreNotFreeAndClearanceIsEuclidean) {
  const Scene s = make("small", 1);
  const FloorGrid g = sceneFreeSpace(s);
  for (const auto& o : s.objects) {
    if (o.structure || o.label == "mat" || o.bounds().min().z() > 1.9f) continue;
    for (const auto& p : o.parts) {
      if (p.box.min().z() >= 1.9f || p.box.max().z() <= 0.05f) continue;
      const Eigen::Vector2d c = p.box.center().head<2>().cast<double>();
      const auto [x, y] = g.cellOf(c);
      EXPECT_FALSE(g.free(x, y)) << o.label;
    }
  }
  FloorGrid one;
  one.width = 11;
  one.height = 7;
  one.resolution = 0.1;
  one.cells.assign(77, 1);
  one.cells[one.index(2, 3)] = 0;
  const auto cl = clearance(one);
  EXPECT_FLOAT_EQ(cl[one.index(2, 3)], 0.0f);
  EXPECT_NEAR(cl[one.index(5, 7 - 1)], std::sqrt(9.0 + 9.0) * 0.1, 1e-5);
  EXPECT_NEAR(cl[one.index(10, 3)], 0.8, 1e-5);
}

// The drone's ground truth: inside the rooms, nothing any part overlaps, walls and ceilings
// included, and the openings between rooms pass under their lintels.
TEST(FreeVolume, RoomsMinusEveryPart) {
  const Scene s = make("medium", 4);
  const FreeVolume v = sceneFreeVolume(s);
  ASSERT_GT(v.freeCount(), 0u);
  EXPECT_DOUBLE_EQ(v.resolution, 0.1);
  auto voxelOf = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor((p.x() - v.origin.x()) / v.resolution)),
                           static_cast<int>(std::floor((p.y() - v.origin.y()) / v.resolution)),
                           static_cast<int>(std::floor((p.z() - v.origin.z()) / v.resolution)));
  };
  auto freeAt = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3i c = voxelOf(p);
    return v.inside(c.x(), c.y(), c.z()) && v.cells[v.index(c.x(), c.y(), c.z())] != 0;
  };
  for (const auto& o : s.objects)
    for (const auto& part : o.parts) {
      const Eigen::Vector3d c = part.box.center().cast<double>();
      EXPECT_FALSE(freeAt(c)) << o.label << " " << o.id;
    }
  // Every free voxel lies inside a room or an opening between two, below the highest ceiling.
  double top = 0;
  for (const auto& r : s.rooms) top = std::max(top, static_cast<double>(r.height));
  std::size_t checked = 0;
  for (int z = 0; z < v.size.z(); ++z)
    for (int y = 0; y < v.size.y(); ++y)
      for (int x = 0; x < v.size.x(); ++x) {
        if (!v.cells[v.index(x, y, z)]) continue;
        const Eigen::Vector3d c = v.origin + v.resolution * Eigen::Vector3d(x + 0.5, y + 0.5, z + 0.5);
        bool inside = false;
        for (const auto& r : s.rooms)
          inside = inside || (c.x() >= r.min.x() && c.x() <= r.max.x() && c.y() >= r.min.y() && c.y() <= r.max.y() &&
                              c.z() <= r.height);
        for (const auto& d : s.doorways)
          inside = inside || (d.room_b >= 0 && c.x() >= d.min.x() && c.x() <= d.max.x() && c.y() >= d.min.y() &&
                              c.y() <= d.max.y());
        EXPECT_TRUE(inside && c.z() > 0 && c.z() < top) << c.transpose();
        ++checked;
      }
  EXPECT_EQ(checked, v.freeCount());
  // A doorway between rooms is free at 1 m and closed at 2.3 m (the lintel).
  bool opening = false;
  for (const auto& d : s.doorways) {
    if (d.room_b < 0) continue;
    const Eigen::Vector2d c = 0.5 * (d.min + d.max).cast<double>();
    EXPECT_TRUE(freeAt({c.x(), c.y(), 1.0}));
    EXPECT_FALSE(freeAt({c.x(), c.y(), 2.3}));
    opening = true;
  }
  EXPECT_TRUE(opening);
  // Run-length JSON: runs add up to the voxel count and start with blocked voxels.
  const nlohmann::json j = toJson(v);
  std::size_t total = 0, free_voxels = 0;
  for (std::size_t k = 0; k < j["runs"].size(); ++k) {
    total += j["runs"][k].get<std::size_t>();
    if (k % 2 == 1) free_voxels += j["runs"][k].get<std::size_t>();
  }
  EXPECT_EQ(total, v.cells.size());
  EXPECT_EQ(free_voxels, v.freeCount());
  EXPECT_EQ(j["size"][2], v.size.z());
}

// From a labelled cloud: over the floor points, between the floor and the ceiling, minus every
// voxel that holds another point.
TEST(FreeVolume, FromALabelledCloud) {
  LabelledCloud cloud;
  auto add = [&](float x, float y, float z, std::uint32_t cls) {
    cloud.cloud.positions.emplace_back(x, y, z);
    cloud.instance.push_back(1);
    cloud.class_id.push_back(cls);
  };
  for (float x = 0.01f; x < 2.0f; x += 0.02f)
    for (float y = 0.01f; y < 2.0f; y += 0.02f) {
      const bool bed = x < 0.6f && y < 0.6f;  // a bed in the corner: its top seen, no floor under it
      add(x, y, bed ? 0.5f : 0.0f, bed ? 39u : 3u);
      add(x, y, 2.5f, 41);  // ceiling
    }
  add(1.05f, 1.05f, 1.1f, 5);  // one chair point in the middle
  FreeSpaceConfig config;
  const FreeVolume v = cloudFreeVolume(cloud, 0.0, config);
  EXPECT_NEAR(v.origin.z(), config.min_height, 1e-12);
  EXPECT_EQ(v.size.z(), 24);  // (2.5 - 0.05) / 0.1 whole layers
  auto at = [&](double x, double y, double z) {
    const int ix = static_cast<int>(std::floor((x - v.origin.x()) / v.resolution));
    const int iy = static_cast<int>(std::floor((y - v.origin.y()) / v.resolution));
    const int iz = static_cast<int>(std::floor((z - v.origin.z()) / v.resolution));
    return v.inside(ix, iy, iz) && v.cells[v.index(ix, iy, iz)] != 0;
  };
  EXPECT_TRUE(at(0.5, 0.5, 1.0));
  EXPECT_TRUE(at(1.5, 1.5, 2.3));
  EXPECT_FALSE(at(1.05, 1.05, 1.1));  // the chair point's voxel
  EXPECT_TRUE(at(1.25, 1.05, 1.1));
  EXPECT_FALSE(at(3.0, 1.0, 1.0));  // beyond the floor (and the grid)
  EXPECT_FALSE(at(0.3, 0.3, 0.5));  // the bed's top
  EXPECT_TRUE(at(0.3, 0.3, 1.5));   // over the bed: inside the room though no floor is seen there
  const std::size_t columns = static_cast<std::size_t>(v.size.x()) * static_cast<std::size_t>(v.size.y());
  EXPECT_LE(v.freeCount(), columns * static_cast<std::size_t>(v.size.z()) - 1);
  EXPECT_EQ(cloudFreeVolume(LabelledCloud{}, 0.0, config).freeCount(), 0u);
}

TEST(SceneGenerator, RejectsUnknownPreset) {
  SceneConfig c;
  c.preset = "huge";
  EXPECT_THROW(generateScene(c), ConfigError);
  EXPECT_THROW(loadConfig<SceneConfig>(nlohmann::json{{"preset", "huge"}}, "x.json"), InputError);
  EXPECT_THROW(loadConfig<SceneConfig>(nlohmann::json{{"sed", 3}}, "x.json"), InputError);
}

}  // namespace
}  // namespace og
