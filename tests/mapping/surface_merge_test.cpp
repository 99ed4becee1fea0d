#include "og/mapping/surface_merge.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

namespace og {
namespace {

using V3 = Eigen::Vector3f;

// A scene assembled from patches; each patch's vertices are consecutive ids.
struct Scene {
  std::vector<V3> points;
  // Grid of nu × nv points from `origin` along u and v, 4 cm apart (the decimated-mesh spacing).
  VertexSet patch(const V3& origin, const V3& u, const V3& v, int nu, int nv) {
    std::vector<VertexId> ids;
    for (int a = 0; a < nu; ++a)
      for (int b = 0; b < nv; ++b) {
        ids.push_back(static_cast<VertexId>(points.size()));
        points.push_back(origin + 0.04f * (static_cast<float>(a) * u + static_cast<float>(b) * v));
      }
    return VertexSet::fromSorted(std::move(ids));
  }
};

// Unit feature at `angle` (radians) from the x axis in the x–y plane: cos between two is the cos
// of their angle difference.
std::vector<float> feature(double angle) {
  return {static_cast<float>(std::cos(angle)), static_cast<float>(std::sin(angle)), 0.0f};
}

Instance instance(const VertexSet& vertices, double angle = 0.0) {
  return makeSegment(vertices, feature(angle), 0, false, 0);
}

const V3 X = V3::UnitX(), Y = V3::UnitY(), Z = V3::UnitZ();

SurfaceMergeConfig on() {
  SurfaceMergeConfig c;
  c.enabled = true;
  return c;
}

TEST(SurfaceMerge, PlaneFitIgnoresWhatStandsOnTheSurface) {
  Scene s;
  const VertexSet floor = s.patch({0, 0, 0.02f}, X, Y, 30, 30);  // 900 points at z = 0.02
  const VertexSet box = s.patch({0.4f, 0.4f, 0.1f}, X, Z, 15, 15);  // 225 points standing on it
  std::vector<VertexId> both(floor.begin(), floor.end());
  both.insert(both.end(), box.begin(), box.end());
  const auto plane = fitSurfacePlane(s.points, VertexSet::fromSorted(both), 0.03);
  ASSERT_TRUE(plane);
  EXPECT_NEAR(plane->normal.z(), 1.0, 1e-6);
  EXPECT_NEAR(plane->centroid.z(), 0.02, 1e-6);
  EXPECT_EQ(plane->inliers, 900u);
  EXPECT_DOUBLE_EQ(plane->inlier_share, 900.0 / 1125.0);
  // A vertical patch: normal along y, and collinear points have no plane.
  const VertexSet wall = s.patch({0, 2, 0}, X, Z, 10, 10);
  const auto w = fitSurfacePlane(s.points, wall, 0.03);
  ASSERT_TRUE(w);
  EXPECT_NEAR(std::abs(w->normal.y()), 1.0, 1e-6);
  EXPECT_FALSE(fitSurfacePlane(s.points, s.patch({5, 5, 5}, X, Z, 10, 1), 0.03));
}

TEST(SurfaceMerge, ContactCountsVerticesWithinTheDistance) {
  Scene s;
  const VertexSet a = s.patch({0, 0, 0}, X, Y, 10, 10);       // x 0 … 0.36
  const VertexSet b = s.patch({0.44f, 0, 0}, X, Y, 10, 10);   // x 0.44 … 0.80
  EXPECT_EQ(contactCount(s.points, a, b, 0.10), 10u);  // a's column x = 0.36 (0.32 is 0.12 away)
  EXPECT_EQ(contactCount(s.points, a, b, 0.05), 0u);
  EXPECT_EQ(contactCount(s.points, a, a, 0.01), 100u);
}

// The floor seen in two pieces with a sofa's footprint (0.6 m) between them: the overlap merge
// cannot join them, the floor rule does; a table top and a distinct-looking rug do not join.
TEST(SurfaceMerge, FloorPiecesJoinAcrossWhatHidesTheFloor) {
  Scene s;
  const VertexSet left = s.patch({0, 0, 0}, X, Y, 25, 25);       // 1 m²
  const VertexSet right = s.patch({1.6f, 0, 0.01f}, X, Y, 25, 25);
  const VertexSet top = s.patch({0, 2, 0.75f}, X, Y, 25, 25);      // a table top
  const VertexSet rug = s.patch({0, 4, 0.005f}, X, Y, 25, 25);
  std::vector<Instance> list{instance(left), instance(top), instance(right, 0.3),
                             instance(rug, 1.2)};  // cos 0.955 and 0.36 to the first
  const SurfaceMergeReport rep = mergeSurfaces(list, s.points, 0.0, on());
  EXPECT_EQ(rep.surfaces, 4u);
  EXPECT_EQ(rep.floor_pieces, 3u);  // not the table top
  EXPECT_EQ(rep.floor_merges, 1u);
  EXPECT_EQ(rep.merged, 1u);
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].size(), 1250u);  // left ∪ right, first in order
  EXPECT_EQ(list[1].vertices, top);
  EXPECT_EQ(list[2].vertices, rug);
  EXPECT_EQ(list[0].merge_count, 2u);
  // Without a floor height (or with the rule off) nothing joins: the pieces do not touch.
  std::vector<Instance> again{instance(left), instance(right, 0.3)};
  EXPECT_EQ(mergeSurfaces(again, s.points, std::nullopt, on()).merged, 0u);
  SurfaceMergeConfig no_floor = on();
  no_floor.floor = false;
  EXPECT_EQ(mergeSurfaces(again, s.points, 0.0, no_floor).merged, 0u);
  EXPECT_EQ(again.size(), 2u);
}

// Two pieces of one wall that touch join; a piece 0.5 m away, a perpendicular wall at the corner
// and a door in the wall's plane whose feature differs (cos 0.88) do not.
TEST(SurfaceMerge, CoPlanarPiecesThatTouchJoin) {
  Scene s;
  const VertexSet a = s.patch({0, 0, 0.5f}, X, Z, 25, 25);      // x 0 … 0.96, plane y = 0
  const VertexSet b = s.patch({1.0f, 0, 0.5f}, X, Z, 25, 25);   // x 1.00 … 1.96: touches a
  const VertexSet far = s.patch({2.5f, 0, 0.5f}, X, Z, 25, 25); // 0.54 m from b
  const VertexSet side = s.patch({-0.04f, 0.04f, 0.5f}, Y, Z, 25, 25);  // plane x = −0.04
  const VertexSet door = s.patch({0, 0, 1.5f}, X, Z, 25, 10);   // above a, touching it
  std::vector<Instance> list{instance(a), instance(b, -0.2), instance(far, -0.1), instance(side),
                             instance(door, std::acos(0.88))};
  SurfaceMergeConfig contact = on();
  EXPECT_FALSE(contact.contact);  // off unless asked for
  std::vector<Instance> unchanged = list;
  EXPECT_EQ(mergeSurfaces(unchanged, s.points, 0.0, contact).merged, 0u);
  contact.contact = true;
  const SurfaceMergeReport rep = mergeSurfaces(list, s.points, 0.0, contact);
  EXPECT_EQ(rep.floor_pieces, 0u);
  EXPECT_EQ(rep.contact_merges, 1u);
  ASSERT_EQ(list.size(), 4u);
  EXPECT_EQ(list[0].size(), 1250u);
  EXPECT_EQ(list[1].vertices, far);
  EXPECT_EQ(list[2].vertices, side);
  EXPECT_EQ(list[3].vertices, door);
}

// Two rooms: their floors are one plane at one height, but the wall between them (with a door
// opening up to 2.1 m, so only its lintel is in the 1.9–2.3 m band) keeps them apart. Without the
// wall they join.
TEST(SurfaceMerge, FloorsOfTwoRoomsStayApart) {
  Scene s;
  const VertexSet left = s.patch({0, 0, 0}, X, Y, 25, 25);        // x 0 … 0.96
  const VertexSet right = s.patch({1.2f, 0, 0}, X, Y, 25, 25);    // x 1.2 … 2.16
  const std::size_t before_wall = s.points.size();
  s.patch({1.08f, -0.5f, 2.12f}, Y, Z, 50, 5);  // the lintel: x = 1.08, z 2.12 … 2.28
  std::vector<Instance> rooms{instance(left), instance(right)};
  const SurfaceMergeReport walled = mergeSurfaces(rooms, s.points, 0.0, on());
  EXPECT_EQ(walled.floor_pieces, 2u);
  EXPECT_EQ(walled.walled_off, 1u);
  EXPECT_EQ(rooms.size(), 2u);
  s.points.resize(before_wall);
  const SurfaceMergeReport open = mergeSurfaces(rooms, s.points, 0.0, on());
  EXPECT_EQ(open.walled_off, 0u);
  EXPECT_EQ(rooms.size(), 1u);
  // wall_to ≤ wall_from turns the test off.
  s.patch({1.08f, -0.5f, 2.12f}, Y, Z, 50, 5);
  std::vector<Instance> again{instance(left), instance(right)};
  SurfaceMergeConfig no_test = on();
  no_test.wall_to = no_test.wall_from;
  EXPECT_EQ(mergeSurfaces(again, s.points, 0.0, no_test).merged, 1u);
}

TEST(SurfaceMerge, SmallOrCurvedInstancesAreNotSurfaces) {
  Scene s;
  const VertexSet small = s.patch({0, 0, 0}, X, Y, 10, 10);  // 100 < 200 vertices
  std::vector<VertexId> bent;  // two perpendicular halves: half the points off any plane
  for (VertexId v : s.patch({0, 2, 0}, X, Y, 20, 10)) bent.push_back(v);
  for (VertexId v : s.patch({0, 2, 0.04f}, X, Z, 20, 10)) bent.push_back(v);
  std::vector<Instance> list{instance(small), instance(s.patch({1, 0, 0}, X, Y, 10, 10)),
                             instance(VertexSet::fromSorted(bent))};
  const SurfaceMergeReport rep = mergeSurfaces(list, s.points, 0.0, on());
  EXPECT_EQ(rep.surfaces, 0u);
  EXPECT_EQ(list.size(), 3u);
  // Off by default: nothing is fitted.
  std::vector<Instance> two{instance(s.patch({0, 5, 0}, X, Y, 25, 25)),
                            instance(s.patch({0, 6.5f, 0}, X, Y, 25, 25))};
  EXPECT_EQ(mergeSurfaces(two, s.points, 0.0, SurfaceMergeConfig{}).surfaces, 0u);
  EXPECT_EQ(two.size(), 2u);
  EXPECT_EQ(mergeSurfaces(two, s.points, 0.0, on()).merged, 1u);
}

// A couch that a mask over couch and wall gave the left half of the wall behind it (x = 0); the
// wall instance holds the right half. The couch (its seat and front off the plane: 1650 of its
// 2450 points on it, under min_inlier_share 0.7) is no surface.
struct CouchAndWall {
  Scene s;
  VertexSet wall_left, wall_right, couch_body;
  CouchAndWall(float wall_bottom, float wall_height) {
    const int rows = static_cast<int>(std::lround((wall_height - wall_bottom) / 0.04f)) + 1;
    wall_right = s.patch({0, 1.0f, wall_bottom}, Y, Z, 25, rows);  // y 1.00 … 1.96
    wall_left = s.patch({0, 0, 0}, Y, Z, 25, 66);                  // y 0 … 0.96, z 0 … 2.60
    std::vector<VertexId> body;
    for (VertexId v : s.patch({0.1f, 0, 0.45f}, X, Y, 20, 25)) body.push_back(v);  // seat
    for (VertexId v : s.patch({0.9f, 0, 0}, Y, Z, 25, 12)) body.push_back(v);      // front
    couch_body = VertexSet::fromSorted(std::move(body));
  }
  std::vector<Instance> instances() const {
    return {instance(wall_right), instance(setUnion(wall_left, couch_body), 0.5)};
  }
};

SurfaceMergeConfig peeling() {
  SurfaceMergeConfig c = on();
  c.peel = true;
  return c;
}

TEST(SurfaceMerge, AWallTakesBackItsPlaneFromTheInstanceTouchingIt) {
  const CouchAndWall scene(0.0f, 2.6f);
  auto list = scene.instances();
  const SurfaceMergeReport rep = mergeSurfaces(list, scene.s.points, 0.0, peeling());
  EXPECT_EQ(rep.surfaces, 1u);
  EXPECT_EQ(rep.peeled, scene.wall_left.size());
  EXPECT_EQ(rep.peeled_from, 1u);
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].vertices, setUnion(scene.wall_right, scene.wall_left));
  EXPECT_EQ(list[0].merge_count, 1u);  // the vertices came without a detection
  EXPECT_EQ(list[1].vertices, scene.couch_body);
  // Off (the default), or without a floor height, nothing moves.
  for (const bool peel : {false, true}) {
    auto same = scene.instances();
    SurfaceMergeConfig c = on();
    c.peel = peel;
    const auto r = mergeSurfaces(same, scene.s.points, peel ? std::nullopt : std::optional{0.0}, c);
    EXPECT_EQ(r.peeled, 0u);
    EXPECT_EQ(same[1].vertices, setUnion(scene.wall_left, scene.couch_body));
  }
}

// Only walls take vertices back: a surface from under wall_bottom (0.5 m) to over wall_to
// (2.3 m) above the floor. A window (from its sill at 0.9 m) and a door (up to 2.0 m) do not.
TEST(SurfaceMerge, OnlyWallsTakeTheirPlaneBack) {
  for (const auto& [bottom, top] : {std::pair{0.92f, 2.6f}, std::pair{0.0f, 2.0f}}) {
    const CouchAndWall scene(bottom, top);
    auto list = scene.instances();
    const SurfaceMergeReport rep = mergeSurfaces(list, scene.s.points, 0.0, peeling());
    EXPECT_EQ(rep.surfaces, 1u);
    EXPECT_EQ(rep.peeled, 0u);
    EXPECT_EQ(list[1].vertices, setUnion(scene.wall_left, scene.couch_body));
  }
  // A wall whose lowest 0.4 m the furniture hides is still a wall.
  const CouchAndWall hidden(0.4f, 2.6f);
  auto list = hidden.instances();
  EXPECT_EQ(mergeSurfaces(list, hidden.s.points, 0.0, peeling()).peeled, hidden.wall_left.size());
}

// The floor takes back a strip of floor that an object holds beside it.
TEST(SurfaceMerge, TheFloorTakesBackItsPlane) {
  Scene s;
  const VertexSet floor = s.patch({0, 0, 0}, X, Y, 25, 25);            // x, y 0 … 0.96
  const VertexSet strip = s.patch({1.0f, 0, 0.01f}, X, Y, 5, 25);       // x 1.00 … 1.16
  const VertexSet side = s.patch({1.2f, 0, 0.05f}, Z, Y, 15, 25);       // 0.6 m tall
  const VertexSet top = s.patch({1.24f, 0, 0.61f}, X, Y, 10, 25);        // and its top
  const VertexSet body = setUnion(side, top);
  std::vector<Instance> list{instance(floor), instance(setUnion(strip, body), 0.5)};
  const SurfaceMergeReport rep = mergeSurfaces(list, s.points, 0.0, peeling());
  EXPECT_EQ(rep.floor_pieces, 1u);
  EXPECT_EQ(rep.peeled, strip.size());
  EXPECT_EQ(list[0].vertices, setUnion(floor, strip));
  EXPECT_EQ(list[1].vertices, body);
  SurfaceMergeReport r;
  EXPECT_THROW(peelSurfaces(list, {}, s.points, 0.0, peeling(), r), std::invalid_argument);
}

// The piece on the wall's plane must touch the wall (≥ min_contact vertices within
// contact_distance): the same plane across the room is another wall.
TEST(SurfaceMerge, APieceOnTheWallsPlaneMustTouchIt) {
  CouchAndWall scene(0.0f, 2.6f);
  const VertexSet far_wall = scene.s.patch({0, 3.0f, 0}, Y, Z, 25, 66);  // y 3.0 … 3.96
  std::vector<Instance> list{instance(far_wall),
                             instance(setUnion(scene.wall_left, scene.couch_body), 0.5)};
  EXPECT_EQ(mergeSurfaces(list, scene.s.points, 0.0, peeling()).peeled, 0u);
  EXPECT_EQ(list[1].vertices, setUnion(scene.wall_left, scene.couch_body));
}

}  // namespace
}  // namespace og
