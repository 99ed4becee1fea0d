#include "og/planning/free_blocks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace og {

namespace {

/// Blocked-cell counts of every box, from a summed-volume table over the grid.
class BlockedCounts {
 public:
  explicit BlockedCounts(const OccupancyGrid& grid)
      : nx_(grid.size.x() + 1), ny_(grid.size.y() + 1), nz_(grid.size.z() + 1),
        sum_(static_cast<std::size_t>(nx_) * ny_ * nz_, 0) {
    for (int z = 1; z < nz_; ++z)
      for (int y = 1; y < ny_; ++y)
        for (int x = 1; x < nx_; ++x) {
          const std::uint32_t v = grid.blocked[grid.index({x - 1, y - 1, z - 1})] ? 1u : 0u;
          at(x, y, z) = v + at(x - 1, y, z) + at(x, y - 1, z) + at(x, y, z - 1) - at(x - 1, y - 1, z) -
                        at(x - 1, y, z - 1) - at(x, y - 1, z - 1) + at(x - 1, y - 1, z - 1);
        }
  }
  /// Blocked cells in [lo, hi) (hi within the grid).
  std::uint32_t count(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) const {
    return get(hi.x(), hi.y(), hi.z()) - get(lo.x(), hi.y(), hi.z()) - get(hi.x(), lo.y(), hi.z()) -
           get(hi.x(), hi.y(), lo.z()) + get(lo.x(), lo.y(), hi.z()) + get(lo.x(), hi.y(), lo.z()) +
           get(hi.x(), lo.y(), lo.z()) - get(lo.x(), lo.y(), lo.z());
  }

 private:
  std::uint32_t& at(int x, int y, int z) { return sum_[(static_cast<std::size_t>(z) * ny_ + y) * nx_ + x]; }
  std::uint32_t get(int x, int y, int z) const { return sum_[(static_cast<std::size_t>(z) * ny_ + y) * nx_ + x]; }
  int nx_, ny_, nz_;
  std::vector<std::uint32_t> sum_;
};

double distance(const Eigen::Vector3i& a, const Eigen::Vector3i& b) { return (a - b).cast<double>().norm(); }

}  // namespace

Eigen::Vector3i FreeBlocks::middle(std::uint32_t b) const {
  const int h = side[b] / 2;
  return lo[b] + Eigen::Vector3i(h, h, planar ? 0 : h);
}

std::uint32_t FreeBlocks::blockAt(const Eigen::Vector3i& c) const {
  if (c.x() < 0 || c.y() < 0 || c.z() < 0 || c.x() >= grid_size.x() || c.y() >= grid_size.y() ||
      c.z() >= grid_size.z())
    return kNone;
  return block_of[(static_cast<std::size_t>(c.z()) * grid_size.y() + c.y()) * grid_size.x() + c.x()];
}

FreeBlocks buildFreeBlocks(const OccupancyGrid& grid) {
  FreeBlocks out;
  out.planar = grid.planar;
  out.grid_size = grid.size;
  out.block_of.assign(grid.cellCount(), FreeBlocks::kNone);
  if (grid.cellCount() == 0) {
    out.first.assign(1, 0);
    return out;
  }
  const BlockedCounts counts(grid);
  int root = 1;
  while (root < grid.size.x() || root < grid.size.y() || (!grid.planar && root < grid.size.z())) root *= 2;

  // Split from the root down: a part wholly inside the grid with no blocked cell is a block.
  struct Part {
    Eigen::Vector3i lo;
    int side;
  };
  std::vector<Part> stack{{Eigen::Vector3i::Zero(), root}};
  while (!stack.empty()) {
    const Part p = stack.back();
    stack.pop_back();
    const Eigen::Vector3i extent(p.side, p.side, grid.planar ? 1 : p.side);
    const Eigen::Vector3i hi = (p.lo + extent).cwiseMin(grid.size);
    if ((hi.array() <= p.lo.array()).any()) continue;  // outside the grid
    const std::uint32_t blocked = counts.count(p.lo, hi);
    const Eigen::Vector3i span = hi - p.lo;
    if (blocked == static_cast<std::uint32_t>(span.prod())) continue;  // all blocked
    if (blocked == 0 && hi == p.lo + extent) {
      const auto b = static_cast<std::uint32_t>(out.side.size());
      out.lo.push_back(p.lo);
      out.side.push_back(p.side);
      for (int z = p.lo.z(); z < hi.z(); ++z)
        for (int y = p.lo.y(); y < hi.y(); ++y)
          for (int x = p.lo.x(); x < hi.x(); ++x) out.block_of[grid.index({x, y, z})] = b;
      continue;
    }
    const int h = p.side / 2;  // a part of one cell is free or blocked, so h >= 1 here
    for (int dz = 0; dz < (grid.planar ? 1 : 2); ++dz)
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) stack.push_back({p.lo + Eigen::Vector3i(dx, dy, dz) * h, h});
  }

  // Links: across each face, the face-adjacent cell pairs per neighbouring block; the pair
  // nearest the middle of the shared face is the link.
  struct Pair {
    std::uint32_t to;
    Eigen::Vector3i exit, entry;
  };
  std::vector<Pair> pairs;
  out.first.reserve(out.size() + 1);
  const int axes = grid.planar ? 2 : 3;
  for (std::uint32_t b = 0; b < out.size(); ++b) {
    out.first.push_back(static_cast<std::uint32_t>(out.links.size()));
    const Eigen::Vector3i lo = out.lo[b];
    const int s = out.side[b];
    for (int axis = 0; axis < axes; ++axis)
      for (int dir : {-1, 1}) {
        // The face's cells span the two other axes (z has one cell on a planar grid).
        const int u = axis == 0 ? 1 : 0, w = axis == 2 ? 1 : 2;
        const int nu = s, nw = grid.planar ? 1 : s;
        pairs.clear();
        for (int j = 0; j < nw; ++j)
          for (int i = 0; i < nu; ++i) {
            Eigen::Vector3i exit = lo;
            exit[axis] = dir < 0 ? lo[axis] : lo[axis] + s - 1;
            exit[u] += i;
            exit[w] += j;
            Eigen::Vector3i entry = exit;
            entry[axis] += dir;
            const std::uint32_t nb = out.blockAt(entry);
            if (nb != FreeBlocks::kNone) pairs.push_back({nb, exit, entry});
          }
        std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.to < y.to; });
        for (std::size_t i = 0; i < pairs.size();) {
          std::size_t j = i;
          Eigen::Vector3d mean = Eigen::Vector3d::Zero();
          for (; j < pairs.size() && pairs[j].to == pairs[i].to; ++j) mean += pairs[j].exit.cast<double>();
          mean /= static_cast<double>(j - i);
          std::size_t best = i;
          for (std::size_t k = i + 1; k < j; ++k)
            if ((pairs[k].exit.cast<double>() - mean).squaredNorm() <
                (pairs[best].exit.cast<double>() - mean).squaredNorm())
              best = k;
          out.links.push_back({pairs[best].to, pairs[best].exit, pairs[best].entry});
          i = j;
        }
      }
  }
  out.first.push_back(static_cast<std::uint32_t>(out.links.size()));
  return out;
}

std::optional<GridPath> searchFreeBlocks(const FreeBlocks& blocks, const Eigen::Vector3i& start,
                                         const Eigen::Vector3i& goal, FreeBlockWorkspace& ws) {
  const std::uint32_t sb = blocks.blockAt(start), gb = blocks.blockAt(goal);
  if (sb == FreeBlocks::kNone || gb == FreeBlocks::kNone) return std::nullopt;
  GridPath out;
  if (sb == gb) {  // one convex free block: the straight segment
    out.cells = {start, goal};
    out.cost = distance(start, goal);
    return out;
  }
  const std::size_t n = blocks.size();
  if (ws.stamp.size() < n) {  // grown only: one workspace serves blocks of several grids
    ws.g.assign(n, 0.0);
    ws.parent.assign(n, FreeBlocks::kNone);
    ws.stamp.assign(n, 0);
    ws.closed.assign(n, 0);
    ws.generation = 0;
  }
  if (++ws.generation == 0) {
    std::fill(ws.stamp.begin(), ws.stamp.end(), 0);
    ws.generation = 1;
  }
  const std::uint32_t gen = ws.generation;
  // The point a block is left from (the start's block: the start) and reached at (the goal's).
  const auto anchor = [&](std::uint32_t b) { return b == sb ? start : blocks.middle(b); };
  const auto arrival = [&](std::uint32_t b) { return b == gb ? goal : blocks.middle(b); };
  struct Open {
    double f, g;
    std::uint32_t block;
    std::uint32_t link;  ///< the link it came by
  };
  const auto worse = [](const Open& a, const Open& b) { return a.f != b.f ? a.f > b.f : a.g < b.g; };
  std::vector<Open> open;
  const auto touch = [&](std::uint32_t b) {
    if (ws.stamp[b] != gen) {
      ws.stamp[b] = gen;
      ws.g[b] = std::numeric_limits<double>::infinity();
      ws.parent[b] = FreeBlocks::kNone;
      ws.closed[b] = 0;
    }
  };
  touch(sb);
  ws.g[sb] = 0.0;
  open.push_back({distance(start, goal), 0.0, sb, FreeBlocks::kNone});
  std::size_t expanded = 0;
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), worse);
    const Open cur = open.back();
    open.pop_back();
    if (ws.closed[cur.block] || cur.g > ws.g[cur.block]) continue;
    ws.closed[cur.block] = 1;
    ws.parent[cur.block] = cur.link;  // the link index into the block (kNone for the start)
    ++expanded;
    if (cur.block == gb) break;
    const Eigen::Vector3i from = anchor(cur.block);
    for (std::uint32_t l = blocks.first[cur.block]; l < blocks.first[cur.block + 1]; ++l) {
      const FreeBlocks::Link& link = blocks.links[l];
      touch(link.to);
      if (ws.closed[link.to]) continue;
      const Eigen::Vector3i to = arrival(link.to);
      const double g = cur.g + distance(from, link.exit) + 1.0 + distance(link.entry, to);
      if (g < ws.g[link.to]) {
        ws.g[link.to] = g;
        open.push_back({g + distance(to, goal), g, link.to, l});
        std::push_heap(open.begin(), open.end(), worse);
      }
    }
  }
  if (ws.stamp[gb] != gen || !ws.closed[gb]) return std::nullopt;

  // Back from the goal's block: per link, the next block's entry and exit cells.
  std::vector<Eigen::Vector3i> rev{goal};
  for (std::uint32_t b = gb; ws.parent[b] != FreeBlocks::kNone;) {
    const std::uint32_t l = ws.parent[b];
    const FreeBlocks::Link& link = blocks.links[l];
    rev.push_back(link.entry);
    rev.push_back(link.exit);
    // the block the link leaves: the one whose link range holds l
    const auto it = std::upper_bound(blocks.first.begin(), blocks.first.end(), l);
    b = static_cast<std::uint32_t>(it - blocks.first.begin() - 1);
    rev.push_back(anchor(b));
  }
  for (auto it = rev.rbegin(); it != rev.rend(); ++it)
    if (out.cells.empty() || out.cells.back() != *it) out.cells.push_back(*it);
  for (std::size_t i = 1; i < out.cells.size(); ++i) out.cost += distance(out.cells[i - 1], out.cells[i]);
  out.expanded = expanded;
  return out;
}

}  // namespace og
