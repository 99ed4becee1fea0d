// RoomWalls: distances to walls and corners seen from above, from wall boxes and octree leaves.
#include "og/query/room_walls.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace og {
namespace {

using Box = Eigen::AlignedBox3f;
using V = Eigen::Vector3f;

// A 4 × 3 m room, walls 0.1 m thick and 2.5 m tall, as four boxes.
std::vector<Box> roomBoxes() {
  return {Box(V(-0.1f, -0.1f, 0), V(4.1f, 0, 2.5f)), Box(V(-0.1f, 3, 0), V(4.1f, 3.1f, 2.5f)),
          Box(V(-0.1f, 0, 0), V(0, 3, 2.5f)), Box(V(4, 0, 0), V(4.1f, 3, 2.5f))};
}

// The same walls as 0.1 m leaf cubes, 25 high.
std::vector<Box> roomLeaves() {
  std::vector<Box> leaves;
  auto column = [&](float x, float y) {
    for (int k = 0; k < 25; ++k)
      leaves.emplace_back(V(x, y, 0.1f * k), V(x + 0.1f, y + 0.1f, 0.1f * (k + 1)));
  };
  for (int i = -1; i <= 40; ++i) {
    column(0.1f * i, -0.1f);
    column(0.1f * i, 3.0f);
  }
  for (int j = 0; j < 30; ++j) {
    column(-0.1f, 0.1f * j);
    column(4.0f, 0.1f * j);
  }
  return leaves;
}

TEST(RoomWalls, EmptyWallsAreFarFromEverything) {
  const RoomWalls none;
  EXPECT_TRUE(none.empty());
  EXPECT_TRUE(std::isinf(none.wallDistance(Box(V(0, 0, 0), V(1, 1, 1)))));
  EXPECT_TRUE(std::isinf(none.cornerDistance(Box(V(0, 0, 0), V(1, 1, 1)))));
}

TEST(RoomWalls, BoxesGiveExactDistances) {
  const RoomWalls walls = RoomWalls::fromBoxes(roomBoxes());
  ASSERT_EQ(walls.size(), 4u);
  // a box touching the corner at (0, 0)
  const Box corner(V(0, 0, 0), V(0.5f, 0.5f, 0.8f));
  EXPECT_FLOAT_EQ(walls.cornerDistance(corner), 0.0f);
  EXPECT_FLOAT_EQ(walls.wallDistance(corner), 0.0f);
  // 0.2 m from the left wall, 0.6 m from the back wall: the corner is 0.6 m away
  const Box near_corner(V(0.2f, 0.6f, 0), V(0.7f, 1.1f, 0.8f));
  EXPECT_NEAR(walls.cornerDistance(near_corner), 0.6f, 1e-6f);
  EXPECT_NEAR(walls.wallDistance(near_corner), 0.2f, 1e-6f);
  // the middle: 1.25 m from the front and back walls, 1.75 m from the sides
  const Box middle(V(1.75f, 1.25f, 0), V(2.25f, 1.75f, 0.8f));
  EXPECT_NEAR(walls.wallDistance(middle), 1.25f, 1e-6f);
  EXPECT_NEAR(walls.cornerDistance(middle), 1.75f, 1e-6f);
  // beyond reach, no two walls meet
  EXPECT_TRUE(std::isinf(walls.cornerDistance(middle, 1.5f)));
}

TEST(RoomWalls, AnLShapedBoxIsNoWall) {
  // one box spanning two walls has the room's footprint: it is left out
  const std::vector<Box> walls{Box(V(0, 0, 0), V(4, 3, 2.5f)), Box(V(0, -0.1f, 0), V(4, 0, 2.5f))};
  const RoomWalls w = RoomWalls::fromBoxes(walls);
  EXPECT_EQ(w.size(), 1u);
  EXPECT_NEAR(w.wallDistance(Box(V(1, 1, 0), V(2, 2, 1))), 1.0f, 1e-6f);
}

TEST(RoomWalls, ParallelWallsMakeNoCorner) {
  const std::vector<Box> corridor{Box(V(0, 0, 0), V(10, 0.1f, 2.5f)),
                                  Box(V(0, 2, 0), V(10, 2.1f, 2.5f))};
  const RoomWalls w = RoomWalls::fromBoxes(corridor);
  EXPECT_TRUE(std::isinf(w.cornerDistance(Box(V(4, 0.2f, 0), V(5, 0.8f, 1)))));
  EXPECT_NEAR(w.wallDistance(Box(V(4, 0.2f, 0), V(5, 0.8f, 1))), 0.1f, 1e-6f);
}

TEST(RoomWalls, LeavesGiveTheWallsDirectionsAndTheSameDistances) {
  const RoomWalls walls = RoomWalls::fromLeaves(roomLeaves());
  // the 25 leaves of a column are one piece
  EXPECT_EQ(walls.size(), 2u * 42u + 2u * 30u);
  const Box corner(V(0, 0, 0), V(0.5f, 0.5f, 0.8f));
  EXPECT_NEAR(walls.cornerDistance(corner), 0.0f, 1e-5f);
  const Box near_corner(V(0.2f, 0.6f, 0), V(0.7f, 1.1f, 0.8f));
  EXPECT_NEAR(walls.cornerDistance(near_corner), 0.6f, 1e-5f);
  EXPECT_NEAR(walls.wallDistance(near_corner), 0.2f, 1e-5f);
  const Box middle(V(1.75f, 1.25f, 0), V(2.25f, 1.75f, 0.8f));
  EXPECT_NEAR(walls.wallDistance(middle), 1.25f, 1e-5f);
  EXPECT_NEAR(walls.cornerDistance(middle), 1.75f, 1e-5f);
  // by the middle of the back wall, far from both side walls: no corner near
  const Box by_wall(V(1.8f, 0, 0), V(2.2f, 0.4f, 0.8f));
  EXPECT_NEAR(walls.wallDistance(by_wall), 0.0f, 1e-5f);
  EXPECT_NEAR(walls.cornerDistance(by_wall), 1.8f, 1e-5f);
}

TEST(RoomWalls, AFlatStripInAWallsNodeIsNoWall) {
  // a wall node that also holds a strip of ceiling across the room
  std::vector<Box> leaves = roomLeaves();
  for (int i = 0; i < 40; ++i)
    leaves.emplace_back(V(0.1f * i, 1.5f, 2.4f), V(0.1f * (i + 1), 1.6f, 2.5f));
  const RoomWalls walls = RoomWalls::fromLeaves(leaves);
  EXPECT_EQ(walls.size(), RoomWalls::fromLeaves(roomLeaves()).size());
  EXPECT_NEAR(walls.wallDistance(Box(V(1.75f, 1.25f, 0), V(2.25f, 1.75f, 0.8f))), 1.25f, 1e-5f);
}

TEST(RoomWalls, ANeighbouringRoomsWallBehindThisOneMakesNoCorner) {
  // room B's back wall starts behind room A's right wall (x = 4) at y = 1.5: a T seen from A
  std::vector<Box> walls = roomBoxes();
  walls.emplace_back(V(4.1f, 1.5f, 0), V(7, 1.6f, 2.5f));
  const RoomWalls w = RoomWalls::fromBoxes(walls);
  // against A's right wall below the T, which it faces through the wall (the gap (0.15, 0.3)
  // is within 60° of B's wall's normal): the corner is A's, at y = 0
  const Box box(V(3.6f, 1.0f, 0), V(3.95f, 1.2f, 0.8f));
  EXPECT_NEAR(w.cornerDistance(box), 1.0f, 1e-5f);
  // seen from room B the same T is a corner
  EXPECT_NEAR(w.cornerDistance(Box(V(4.15f, 1.65f, 0), V(4.5f, 2, 0.8f))), 0.05f, 1e-5f);
}

TEST(RoomWalls, SlabsStackedAcrossAThickWallKeepItsDirection) {
  // a coarse octree's leaves: slabs 0.4 × 0.03 m along a 0.3 m thick wall at y ∈ [-0.3, 0]
  std::vector<Box> leaves;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 5; ++k)
        leaves.emplace_back(V(0.4f * i, -0.3f + 0.03f * j, 0.5f * k),
                            V(0.4f * (i + 1), -0.3f + 0.03f * (j + 1), 0.5f * (k + 1)));
  for (int j = 0; j < 30; ++j)  // and a wall along y at x = 0
    for (int k = 0; k < 5; ++k)
      leaves.emplace_back(V(-0.1f, 0.1f * j, 0.5f * k), V(0, 0.1f * (j + 1), 0.5f * (k + 1)));
  const RoomWalls w = RoomWalls::fromLeaves(leaves);
  // by the middle of the thick wall, 2 m from the corner: no corner there
  EXPECT_NEAR(w.cornerDistance(Box(V(1.9f, 0.05f, 0), V(2.3f, 0.4f, 0.8f))), 1.9f, 1e-5f);
  EXPECT_NEAR(w.cornerDistance(Box(V(0.1f, 0.1f, 0), V(0.4f, 0.4f, 0.8f))), 0.1f, 1e-5f);
}

TEST(RoomWalls, TooFewLeavesHaveNoDirection) {
  // two wall columns far apart: distances, but no direction, so no corner
  std::vector<Box> leaves;
  for (int k = 0; k < 25; ++k) {
    leaves.emplace_back(V(0, 0, 0.1f * k), V(0.1f, 0.1f, 0.1f * (k + 1)));
    leaves.emplace_back(V(3, 0, 0.1f * k), V(3.1f, 0.1f, 0.1f * (k + 1)));
  }
  const RoomWalls walls = RoomWalls::fromLeaves(leaves);
  EXPECT_EQ(walls.size(), 2u);
  EXPECT_NEAR(walls.wallDistance(Box(V(1, 0, 0), V(2, 1, 1))), 0.9f, 1e-5f);
  EXPECT_TRUE(std::isinf(walls.cornerDistance(Box(V(1, 0, 0), V(2, 1, 1)))));
}

}  // namespace
}  // namespace og
