#include "og/query/room_walls.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

namespace og {
namespace {

constexpr float kUnbounded = std::numeric_limits<float>::infinity();
constexpr float kMinElongation = 3.0f;  // a direction needs this ratio of spreads (or sides)
constexpr float kMeetCos = 0.5f;        // two walls meet when their directions are ≥ 60° apart
constexpr float kMinWallHeight = 1.0f;  // a wall piece's leaves span this much height (m)
constexpr float kMinSupport = 0.4f;     // a direction needs this share of a piece's neighbours
constexpr float kFacingCos = 0.5f;      // a box faces a wall within 60° of its normal

Eigen::Vector2f planar(const Eigen::Vector3f& v) { return {v.x(), v.y()}; }

// The shortest vector from rectangle a to rectangle b (zero where they overlap on an axis).
Eigen::Vector2f rectGap(const Eigen::Vector2f& amin, const Eigen::Vector2f& amax,
                        const Eigen::Vector2f& bmin, const Eigen::Vector2f& bmax) {
  Eigen::Vector2f v;
  for (int k = 0; k < 2; ++k)
    v[k] = bmin[k] > amax[k] ? bmin[k] - amax[k] : (amin[k] > bmax[k] ? bmax[k] - amin[k] : 0.0f);
  return v;
}

float rectDistance(const Eigen::Vector2f& amin, const Eigen::Vector2f& amax,
                   const Eigen::Vector2f& bmin, const Eigen::Vector2f& bmax) {
  return rectGap(amin, amax, bmin, bmax).norm();
}

// The long horizontal axis of a footprint of 3 : 1 or more, else (0, 0).
Eigen::Vector2f longSide(const Eigen::Vector2f& size) {
  if (size.x() >= kMinElongation * size.y()) return {1, 0};
  if (size.y() >= kMinElongation * size.x()) return {0, 1};
  return {0, 0};
}

// The bin of a direction (a direction and its opposite are one) among `bins` over 180°.
int directionBin(const Eigen::Vector2f& v, int bins) {
  float angle = std::atan2(v.y(), v.x());
  if (angle < 0) angle += std::numbers::pi_v<float>;
  return std::min(bins - 1, static_cast<int>(angle / std::numbers::pi_v<float> * bins));
}

}  // namespace

RoomWalls RoomWalls::fromLeaves(std::span<const Eigen::AlignedBox3f> leaves,
                                std::span<const std::uint32_t> walls, float neighbourhood) {
  if (!walls.empty() && walls.size() != leaves.size())
    throw std::invalid_argument("RoomWalls::fromLeaves: one wall index per leaf");
  if (!(neighbourhood > 0)) neighbourhood = 0.3f;
  const auto cellOf = [](const Eigen::Vector2f& p, float size) {
    return std::array<std::int64_t, 2>{static_cast<std::int64_t>(std::floor(p.x() / size)),
                                       static_cast<std::int64_t>(std::floor(p.y() / size))};
  };
  // A cell and a wall packed without collisions: 24 bits per axis (5 cm cells within 419 km
  // of the origin; farther ones share the edge cell) and 16 bits of wall index.
  const auto key = [](std::int64_t x, std::int64_t y, std::uint64_t wall = 0) {
    constexpr std::int64_t kHalf = std::int64_t{1} << 23;
    const auto field = [&](std::int64_t v) {
      return static_cast<std::uint64_t>(std::clamp(v, -kHalf, kHalf - 1) + kHalf);
    };
    return field(x) << 40 | field(y) << 16 | (wall & 0xFFFFu);
  };
  // A wall's leaves at every height fall on the same spot seen from above: one piece per
  // kMergeCell cell of leaf centres, the union of their footprints.
  constexpr float kMergeCell = 0.05f;
  struct Draft {
    Eigen::Vector2f min, max, sum{0, 0};
    std::uint32_t wall = 0;
    float low = kUnbounded, high = -kUnbounded;  // the heights of the leaves over its centre
    std::uint32_t count = 0;
  };
  std::unordered_map<std::uint64_t, std::uint32_t> merged;
  std::vector<Draft> drafts;
  for (std::size_t l = 0; l < leaves.size(); ++l) {
    const auto& leaf = leaves[l];
    if (leaf.isEmpty()) continue;
    const std::uint32_t wall = walls.empty() ? 0 : walls[l];
    const auto c = cellOf(planar(leaf.center()), kMergeCell);
    const auto [it, added] =
        merged.emplace(key(c[0], c[1], wall), static_cast<std::uint32_t>(drafts.size()));
    if (added) drafts.push_back({planar(leaf.min()), planar(leaf.max()), {0, 0}, wall});
    Draft& d = drafts[it->second];
    d.min = d.min.cwiseMin(planar(leaf.min()));
    d.max = d.max.cwiseMax(planar(leaf.max()));
    d.sum += planar(leaf.center());
    d.low = std::min(d.low, leaf.min().z());
    d.high = std::max(d.high, leaf.max().z());
    ++d.count;
  }
  std::vector<Eigen::Vector2f> centres(drafts.size());
  for (std::size_t i = 0; i < drafts.size(); ++i)
    centres[i] = drafts[i].sum / static_cast<float>(drafts[i].count);
  // A wall stands: the leaves over a piece's centre (of any size) must span kMinWallHeight.
  // A strip of ceiling or floor that a wall's node holds lies flat and is dropped.
  constexpr float kHeightCell = 0.25f;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> by_cell;
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const auto c = cellOf(centres[i], kHeightCell);
    by_cell[key(c[0], c[1])].push_back(static_cast<std::uint32_t>(i));
  }
  for (const Eigen::AlignedBox3f& leaf : leaves) {
    if (leaf.isEmpty()) continue;
    const auto lo = cellOf(planar(leaf.min()), kHeightCell), hi = cellOf(planar(leaf.max()), kHeightCell);
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
        const auto it = by_cell.find(key(x, y));
        if (it == by_cell.end()) continue;
        for (const std::uint32_t i : it->second) {
          const Eigen::Vector2f& q = centres[i];
          constexpr float kSlack = 1e-3f;  // a thin leaf's centre lies on its box's edge
          if (q.x() < leaf.min().x() - kSlack || q.x() > leaf.max().x() + kSlack ||
              q.y() < leaf.min().y() - kSlack || q.y() > leaf.max().y() + kSlack)
            continue;
          drafts[i].low = std::min(drafts[i].low, leaf.min().z());
          drafts[i].high = std::max(drafts[i].high, leaf.max().z());
        }
      }
  }
  RoomWalls out;
  std::vector<Eigen::Vector2f> kept;
  std::vector<std::uint32_t> kept_wall;
  for (std::size_t i = 0; i < drafts.size(); ++i) {
    if (drafts[i].high - drafts[i].low < kMinWallHeight) continue;
    out.pieces_.push_back({drafts[i].min, drafts[i].max, {0, 0}});
    kept.push_back(centres[i]);
    kept_wall.push_back(drafts[i].wall);
  }
  // A piece's neighbourhood spans at least 2.5 pieces: a coarse octree has leaves of 0.4 m.
  std::vector<float> radius(kept.size());
  float largest = neighbourhood;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    radius[i] = std::max(neighbourhood, 2.5f * (out.pieces_[i].max - out.pieces_[i].min).maxCoeff());
    largest = std::max(largest, radius[i]);
  }
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> grid;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const auto c = cellOf(kept[i], largest);
    grid[key(c[0], c[1])].push_back(static_cast<std::uint32_t>(i));
  }
  // A piece's direction: its own long side when it is elongated (a coarse octree's leaves of
  // a straight wall are slabs along it), else the most common direction (10° bins over 180°,
  // each neighbour weighing its distance) from it to its wall's other pieces nearby. Unlike a
  // principal axis, that stays the wall's own next to a corner of an L-shaped wall, where the
  // other arm's pieces spread over many bins; the weights keep the pieces stacked across a
  // thick wall from outvoting those along it.
  constexpr int kBins = 18;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    out.pieces_[i].along = longSide(out.pieces_[i].max - out.pieces_[i].min);
    if (!out.pieces_[i].along.isZero()) continue;
    const float r2 = radius[i] * radius[i];
    const auto c = cellOf(kept[i], largest);
    std::array<float, kBins> count{};
    std::array<Eigen::Vector2f, kBins> sum;
    sum.fill(Eigen::Vector2f::Zero());
    float n = 0;
    int neighbours = 0;
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = grid.find(key(c[0] + dx, c[1] + dy));
        if (it == grid.end()) continue;
        for (const std::uint32_t j : it->second) {
          if (j == i || kept_wall[j] != kept_wall[i]) continue;
          Eigen::Vector2f v = kept[j] - kept[i];
          if (v.squaredNorm() > r2 || v.isZero()) continue;
          if (v.y() < 0 || (v.y() == 0 && v.x() < 0)) v = -v;  // a direction and its opposite
          const int bin = directionBin(v, kBins);
          const float weight = v.norm();
          count[bin] += weight;
          sum[bin] += v;  // its length is its weight
          n += weight;
          ++neighbours;
        }
      }
    int best = -1;
    float support = 0;
    for (int b = 0; b < kBins; ++b) {
      const float around = count[b] + count[(b + 1) % kBins] + count[(b + kBins - 1) % kBins];
      if (around > support) {
        support = around;
        best = b;
      }
    }
    if (best < 0 || neighbours < 2 || support < kMinSupport * n) continue;
    // the mean direction of the best bin and its two neighbours (the wrap at 180° flips one)
    Eigen::Vector2f dir = Eigen::Vector2f::Zero();
    for (const int b : {(best + kBins - 1) % kBins, best, (best + 1) % kBins}) {
      const Eigen::Vector2f v = sum[b];
      dir += v.dot(sum[best]) >= 0 ? v : Eigen::Vector2f(-v);
    }
    if (dir.squaredNorm() > 0) out.pieces_[i].along = dir.normalized();
  }
  return out;
}

RoomWalls RoomWalls::fromBoxes(std::span<const Eigen::AlignedBox3f> walls) {
  RoomWalls out;
  for (const auto& box : walls) {
    if (box.isEmpty()) continue;
    Piece p{planar(box.min()), planar(box.max()), {0, 0}};
    p.along = longSide(p.max - p.min);
    if (p.along.isZero()) continue;  // several walls in one box (an L): the room's footprint
    out.pieces_.push_back(p);
  }
  return out;
}

float RoomWalls::wallDistance(const Eigen::AlignedBox3f& box) const {
  const Eigen::Vector2f bmin = planar(box.min()), bmax = planar(box.max());
  float best = kUnbounded;
  for (const Piece& p : pieces_) best = std::min(best, rectDistance(bmin, bmax, p.min, p.max));
  return best;
}

float RoomWalls::cornerDistance(const Eigen::AlignedBox3f& box, float reach) const {
  // The nearest pieces per direction bin (15° each over 180°) that the box faces, then the best
  // pair of pieces of two bins that meet, each on the box's side of the other's wall.
  constexpr int kBins = 12;
  constexpr std::size_t kPerBin = 8;
  const Eigen::Vector2f bmin = planar(box.min()), bmax = planar(box.max());
  const Eigen::Vector2f centre = 0.5f * (bmin + bmax);
  struct Faced {
    float d;
    std::uint32_t piece;
  };
  std::array<std::vector<Faced>, kBins> bins;
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const Piece& p = pieces_[i];
    if (p.along.isZero()) continue;
    const Eigen::Vector2f gap = rectGap(bmin, bmax, p.min, p.max);
    const float d = gap.norm();
    if (d > reach) continue;
    // A wall counts where the box faces it, not beyond its end.
    if (d > 0 && std::abs(gap.dot(p.along)) > kFacingCos * d) continue;
    bins[static_cast<std::size_t>(directionBin(p.along, kBins))].push_back({d, static_cast<std::uint32_t>(i)});
  }
  for (auto& list : bins) {
    std::sort(list.begin(), list.end(), [](const Faced& a, const Faced& b) {
      return a.d != b.d ? a.d < b.d : a.piece < b.piece;
    });
    if (list.size() > kPerBin) list.resize(kPerBin);
  }
  // Piece b lies on the box's side of piece a's wall (or on its line): the two walls bound the
  // box's room. A neighbouring room's wall whose end meets this room's wall from behind does not.
  const auto sameSide = [&](const Piece& a, const Piece& b) {
    const Eigen::Vector2f normal(-a.along.y(), a.along.x());
    const Eigen::Vector2f at = 0.5f * (a.min + a.max);
    const float half = 0.5f * std::abs((a.max - a.min).dot(normal)) + 0.01f;  // the wall's thickness
    const float box_side = normal.dot(centre - at), b_side = normal.dot(0.5f * (b.min + b.max) - at);
    return std::abs(b_side) <= half || (box_side > 0) == (b_side > 0);
  };
  float best = kUnbounded;
  for (int a = 0; a < kBins; ++a)
    for (int b = a + 1; b < kBins; ++b) {
      for (const Faced& fa : bins[static_cast<std::size_t>(a)])
        for (const Faced& fb : bins[static_cast<std::size_t>(b)]) {
          const Piece &pa = pieces_[fa.piece], &pb = pieces_[fb.piece];
          if (std::abs(pa.along.dot(pb.along)) > kMeetCos) continue;
          if (!sameSide(pa, pb) || !sameSide(pb, pa)) continue;
          best = std::min(best, std::max(fa.d, fb.d));
        }
    }
  return best;
}

}  // namespace og
