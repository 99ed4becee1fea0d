#pragma once
// The walls of a scene seen from above, for the room relations: "the chair in the corner" (near
// two walls that meet) and "the table in the middle of the room" (the farthest from every wall).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

namespace og {

/// Wall pieces as horizontal rectangles, each with the direction of its wall where known.
/// Distances are between footprints (xy), in metres.
class RoomWalls {
 public:
  /// How far cornerDistance() looks for walls by default (m).
  static constexpr float kCornerReach = 3.0f;

  RoomWalls() = default;

  /// From walls' octree leaves; `walls` gives each leaf's wall (a node index; empty: one wall).
  /// A wall's leaves whose centres share a 5 cm cell seen from above are one piece, kept when
  /// the leaves over its centre span 1 m of height (a strip of ceiling or floor in a wall's
  /// node is no wall). A piece's direction is the principal axis of its wall's piece centres
  /// within `neighbourhood` metres (at least 2.5 piece sizes) of it, unknown where they spread
  /// both ways (the corner of an L-shaped wall) or are fewer than 3. Throws
  /// std::invalid_argument when `walls` is neither empty nor one per leaf.
  static RoomWalls fromLeaves(std::span<const Eigen::AlignedBox3f> leaves,
                              std::span<const std::uint32_t> walls = {},
                              float neighbourhood = 0.3f);
  /// From wall boxes (one flat wall each, as the ground truth of a synthetic room has): the
  /// direction is the box's long horizontal axis; a box under 3 : 1 (several walls, an L) is
  /// left out.
  static RoomWalls fromBoxes(std::span<const Eigen::AlignedBox3f> walls);

  bool empty() const noexcept { return pieces_.empty(); }
  std::size_t size() const noexcept { return pieces_.size(); }

  /// The distance from the box's footprint to the nearest wall; +inf without walls.
  float wallDistance(const Eigen::AlignedBox3f& box) const;
  /// The distance from the box's footprint to the farther of two walls that meet at 60° or
  /// more, taking the nearest such pair: 0 for a box that touches both walls of a corner; +inf
  /// when no two wall directions within `reach` metres of it meet. A wall counts where the box
  /// faces it (the gap to it within 60° of its normal), not past its end: the end of a neighbouring room's
  /// wall, met through the wall between, makes no corner.
  float cornerDistance(const Eigen::AlignedBox3f& box, float reach = kCornerReach) const;

 private:
  struct Piece {
    Eigen::Vector2f min, max;      // footprint
    Eigen::Vector2f along{0, 0};   // unit direction of the wall, (0, 0) when unknown
  };
  std::vector<Piece> pieces_;
};

}  // namespace og
