#include "og/planning/grid_search.hpp"

#include "og/planning/free_blocks.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <queue>

#include "og/core/hash.hpp"

namespace og {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
/// The longest run a straight-scan table entry holds (SearchWorkspace::straight_).
constexpr int kLongRun = 32767;

/// One of the 8 (planar) or 26 moves with its index offsets.
struct Move {
  Eigen::Vector3i step = Eigen::Vector3i::Zero();
  std::ptrdiff_t delta = 0;  // index offset of the target
  double cost = 1.0;         // 1, √2 or √3
  int parts = 0;             // non-zero components
  int cells = 0;             // cells moveAllowed checks (2^parts − 1)
  std::array<std::ptrdiff_t, 7> cell_delta{};
  std::array<int, 6> sub{};  // moves along a proper subset of the components
  int subs = 0;
};

int code(const Eigen::Vector3i& s) { return (s.x() + 1) + 3 * (s.y() + 1) + 9 * (s.z() + 1); }

/// The move set of a grid and fast legality checks (index offsets away from the border).
class Moves {
 public:
  explicit Moves(const OccupancyGrid& grid) : grid_(grid), blocked_(grid.blocked.data()) {
    by_code_.fill(-1);
    const std::ptrdiff_t sx = 1, sy = grid.size.x(),
                         sz = static_cast<std::ptrdiff_t>(grid.size.x()) * grid.size.y();
    const auto delta = [&](const Eigen::Vector3i& s) { return s.x() * sx + s.y() * sy + s.z() * sz; };
    const int zr = grid.planar ? 0 : 1;
    for (int dz = -zr; dz <= zr; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          Move m;
          m.step = {dx, dy, dz};
          m.delta = delta(m.step);
          m.parts = (dx != 0) + (dy != 0) + (dz != 0);
          m.cost = std::sqrt(double(m.parts));
          int axes[3], k = 0;
          for (int a = 0; a < 3; ++a)
            if (m.step[a]) axes[k++] = a;
          for (int mask = 1; mask < (1 << k); ++mask) {
            Eigen::Vector3i c = Eigen::Vector3i::Zero();
            for (int b = 0; b < k; ++b)
              if (mask & (1 << b)) c[axes[b]] = m.step[axes[b]];
            m.cell_delta[m.cells++] = delta(c);
          }
          by_code_[code(m.step)] = static_cast<int>(moves_.size());
          moves_.push_back(m);
        }
    // Sub-moves (straight first), now that every move has an index.
    for (Move& m : moves_) {
      int axes[3], k = 0;
      for (int a = 0; a < 3; ++a)
        if (m.step[a]) axes[k++] = a;
      for (int want = 1; want < k; ++want)
        for (int mask = 1; mask + 1 < (1 << k); ++mask) {
          if (__builtin_popcount(static_cast<unsigned>(mask)) != want) continue;
          Eigen::Vector3i s = Eigen::Vector3i::Zero();
          for (int b = 0; b < k; ++b)
            if (mask & (1 << b)) s[axes[b]] = m.step[axes[b]];
          m.sub[m.subs++] = by_code_[code(s)];
        }
    }
    lo_ = Eigen::Vector3i(1, 1, grid.planar ? 0 : 1);
    hi_ = Eigen::Vector3i(grid.size.x() - 2, grid.size.y() - 2, grid.planar ? 0 : grid.size.z() - 2);
  }

  const std::vector<Move>& all() const noexcept { return moves_; }
  const Move& operator[](int i) const { return moves_[static_cast<std::size_t>(i)]; }
  int find(const Eigen::Vector3i& step) const { return by_code_[code(step)]; }

  bool interior(const Eigen::Vector3i& c) const noexcept {
    return c.x() >= lo_.x() && c.y() >= lo_.y() && c.z() >= lo_.z() && c.x() <= hi_.x() &&
           c.y() <= hi_.y() && c.z() <= hi_.z();
  }
  /// moveAllowed from free cell c (index i).
  bool legal(const Eigen::Vector3i& c, std::size_t i, const Move& m) const {
    if (interior(c)) {
      for (int k = 0; k < m.cells; ++k)
        if (blocked_[static_cast<std::ptrdiff_t>(i) + m.cell_delta[k]]) return false;
      return true;
    }
    return moveAllowed(grid_, c, m.step);
  }
  /// True when some neighbour of c is blocked or outside.
  bool nearObstacle(const Eigen::Vector3i& c, std::size_t i) const {
    if (interior(c)) {
      for (const Move& m : moves_)
        if (blocked_[static_cast<std::ptrdiff_t>(i) + m.delta]) return true;
      return false;
    }
    for (const Move& m : moves_)
      if (!grid_.free(c + m.step)) return true;
    return false;
  }

 private:
  const OccupancyGrid& grid_;
  const std::uint8_t* blocked_;
  std::vector<Move> moves_;
  std::array<int, 27> by_code_{};
  Eigen::Vector3i lo_, hi_;
};

struct OpenEntry {
  double f, g;
  std::uint32_t index;
};
struct OpenOrder {
  bool operator()(const OpenEntry& a, const OpenEntry& b) const {
    if (a.f != b.f) return a.f > b.f;
    return a.g < b.g;  // larger g first
  }
};
using OpenList = std::priority_queue<OpenEntry, std::vector<OpenEntry>, OpenOrder>;

}  // namespace

struct SearchAccess {
  SearchWorkspace& w;
  bool seen(std::uint32_t i) const { return w.stamp_[i] == w.generation_; }
  double g(std::uint32_t i) const { return seen(i) ? w.g_[i] : std::numeric_limits<double>::infinity(); }
  bool closed(std::uint32_t i) const { return seen(i) && w.closed_[i]; }
  void set(std::uint32_t i, double g, std::uint32_t parent) {
    if (!seen(i)) {
      w.stamp_[i] = w.generation_;
      w.closed_[i] = 0;
    }
    w.g_[i] = g;
    w.parent_[i] = parent;
  }
  void close(std::uint32_t i) { w.closed_[i] = 1; }
  std::uint32_t parent(std::uint32_t i) const { return w.parent_[i]; }
  std::array<std::vector<std::int16_t>, 6>& straight() { return w.straight_; }
  std::uint64_t& straightKey() { return w.straight_key_; }
};

void SearchWorkspace::prepare(std::size_t cells) {
  if (g_.size() != cells) {
    g_.assign(cells, 0.0);
    parent_.assign(cells, kNone);
    stamp_.assign(cells, 0);
    closed_.assign(cells, 0);
    generation_ = 0;
  }
  if (++generation_ == 0) {  // wrapped: clear the stamps once
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    generation_ = 1;
  }
}

double octileDistance(const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  int d[3] = {std::abs(a.x() - b.x()), std::abs(a.y() - b.y()), std::abs(a.z() - b.z())};
  std::sort(d, d + 3, [](int x, int y) { return x > y; });
  static const double kA = std::sqrt(2.0) - 1.0, kB = std::sqrt(3.0) - std::sqrt(2.0);
  return d[0] + kA * d[1] + kB * d[2];
}

double gridPathCost(const std::vector<Eigen::Vector3i>& cells) {
  double cost = 0;
  for (std::size_t i = 1; i < cells.size(); ++i) {
    const Eigen::Vector3i d = (cells[i] - cells[i - 1]).cwiseAbs();
    cost += std::sqrt(double(d.x() * d.x() + d.y() * d.y() + d.z() * d.z()));
  }
  return cost;
}

namespace {

bool endpointsUsable(const OccupancyGrid& grid, const Eigen::Vector3i& start, const Eigen::Vector3i& goal) {
  return grid.free(start) && grid.free(goal) && grid.cellCount() < kNone;
}

// The cells from start to goal through the parent links (consecutive entries on one line).
std::vector<Eigen::Vector3i> unwind(const OccupancyGrid& grid, SearchAccess& s, std::uint32_t goal) {
  std::vector<Eigen::Vector3i> points;
  for (std::uint32_t i = goal; i != kNone; i = s.parent(i)) points.push_back(grid.cell(i));
  std::reverse(points.begin(), points.end());
  std::vector<Eigen::Vector3i> cells;
  if (points.empty()) return cells;
  cells.push_back(points[0]);
  for (std::size_t k = 1; k < points.size(); ++k) {
    const Eigen::Vector3i d = points[k] - points[k - 1];
    const int n = d.cwiseAbs().maxCoeff();
    const Eigen::Vector3i step(d.x() ? d.x() / std::abs(d.x()) : 0, d.y() ? d.y() / std::abs(d.y()) : 0,
                               d.z() ? d.z() / std::abs(d.z()) : 0);
    for (int j = 1; j <= n; ++j) cells.push_back(points[k - 1] + j * step);
  }
  return cells;
}

/// The best-first loop A* and JPS share: `successors(c, index, g, relax)` offers each
/// successor j of the expanded cell with its cost g(j) through relax(j, cell(j), g(j)).
template <class Successors>
std::optional<GridPath> bestFirst(const OccupancyGrid& grid, const Eigen::Vector3i& start,
                                  const Eigen::Vector3i& goal, SearchAccess& s,
                                  Successors&& successors) {
  const auto si = static_cast<std::uint32_t>(grid.index(start));
  const auto gi = static_cast<std::uint32_t>(grid.index(goal));
  OpenList open;
  s.set(si, 0.0, kNone);
  open.push({octileDistance(start, goal), 0.0, si});
  std::size_t expanded = 0;
  while (!open.empty()) {
    const OpenEntry e = open.top();
    open.pop();
    if (s.closed(e.index) || e.g > s.g(e.index)) continue;
    s.close(e.index);
    ++expanded;
    if (e.index == gi) {
      GridPath path;
      path.cells = unwind(grid, s, gi);
      path.cost = e.g;
      path.expanded = expanded;
      return path;
    }
    const auto relax = [&](std::uint32_t j, const Eigen::Vector3i& jc, double ng) {
      if (s.closed(j) || ng >= s.g(j)) return;
      s.set(j, ng, e.index);
      open.push({ng + octileDistance(jc, goal), ng, j});
    };
    successors(grid.cell(e.index), e.index, e.g, relax);
  }
  return std::nullopt;
}

}  // namespace

std::optional<GridPath> searchAStar(const OccupancyGrid& grid, const Eigen::Vector3i& start,
                                    const Eigen::Vector3i& goal, SearchWorkspace& workspace) {
  if (!endpointsUsable(grid, start, goal)) return std::nullopt;
  workspace.prepare(grid.cellCount());
  SearchAccess s{workspace};
  const Moves moves(grid);
  return bestFirst(grid, start, goal, s,
                   [&](const Eigen::Vector3i& c, std::uint32_t index, double g, auto&& relax) {
                     for (const Move& m : moves.all()) {
                       if (!moves.legal(c, index, m)) continue;
                       const auto ni = static_cast<std::uint32_t>(
                           static_cast<std::ptrdiff_t>(index) + m.delta);
                       relax(ni, c + m.step, g + m.cost);
                     }
                   });
}

namespace {

/// Jump Point Search state for one query.
class Jumper {
 public:
  Jumper(const OccupancyGrid& grid, const Moves& moves, std::uint32_t goal)
      : grid_(grid), moves_(moves), goal_(goal), goal_cell_(grid.cell(goal)) {}

  /// Table slot of a straight move: 2·axis + (positive).
  static int slot(const Move& m) {
    for (int a = 0; a < 3; ++a)
      if (m.step[a]) return 2 * a + (m.step[a] > 0);
    return -1;
  }

  /// Where straight scans end on this grid (SearchWorkspace::straight_): each line is swept
  /// from its far end, so every cell takes its successor's entry. Built when the grid's
  /// fingerprint `key` differs from the workspace's.
  void useStraightTables(SearchAccess& s, std::uint64_t key) {
    auto& tables = s.straight();
    if (s.straightKey() != key || tables[0].size() != grid_.cellCount()) {
      const auto n = static_cast<std::ptrdiff_t>(grid_.cellCount());
      for (const Move& m : moves_.all()) {
        if (m.parts != 1) continue;
        std::vector<std::int16_t>& t = tables[static_cast<std::size_t>(slot(m))];
        t.assign(grid_.cellCount(), 0);
        const bool up = m.delta > 0;  // the successor has the larger index
        for (std::ptrdiff_t k = 0; k < n; ++k) {
          const std::ptrdiff_t i = up ? n - 1 - k : k;
          if (grid_.blocked[static_cast<std::size_t>(i)]) continue;
          const Eigen::Vector3i c = grid_.cell(static_cast<std::size_t>(i));
          const Eigen::Vector3i next = c + m.step;
          if (!grid_.free(next)) continue;  // 0: blocked at once
          const auto ni = static_cast<std::size_t>(i + m.delta);
          if (moves_.nearObstacle(c, static_cast<std::size_t>(i)) &&
              hasForced(next, ni, c, static_cast<std::size_t>(i), m)) {
            t[static_cast<std::size_t>(i)] = 1;
          } else {
            // Runs longer than the type holds become "look again kLongRun steps on".
            const int after = t[ni];
            const int v = after == -kLongRun ? -kLongRun : (after > 0 ? after + 1 : after - 1);
            t[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(v > kLongRun || v <= -kLongRun ? -kLongRun : v);
          }
        }
      }
      s.straightKey() = key;
    }
    straight_ = &tables;
  }

  /// Scans from x along move m; the first jump point's index, or kNone.
  std::uint32_t jump(Eigen::Vector3i x, std::size_t xi, int mi) const {
    const Move& m = moves_[mi];
    if (straight_ && m.parts == 1) return straightJump(x, xi, m);
    while (true) {
      if (!moves_.legal(x, xi, m)) return kNone;
      const Eigen::Vector3i p = x;
      const std::size_t pi = xi;
      x += m.step;
      xi = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(xi) + m.delta);
      if (xi == goal_) return static_cast<std::uint32_t>(xi);
      if (moves_.nearObstacle(p, pi) && hasForced(x, xi, p, pi, m)) return static_cast<std::uint32_t>(xi);
      for (int k = 0; k < m.subs; ++k)
        if (jump(x, xi, m.sub[k]) != kNone) return static_cast<std::uint32_t>(xi);
    }
  }

  /// The straight scan from the tables: the goal when it lies on the ray before the scan
  /// ends, else the forced cell, else kNone.
  std::uint32_t straightJump(Eigen::Vector3i x, std::size_t xi, const Move& m) const {
    const std::vector<std::int16_t>& table = (*straight_)[static_cast<std::size_t>(slot(m))];
    while (true) {
      const int v = table[xi];
      const int reach = v > 0 ? v : -v;
      const Eigen::Vector3i d = goal_cell_ - x;
      int along = 0;
      bool on_ray = true;
      for (int a = 0; a < 3; ++a) {
        if (m.step[a]) along = d[a] * m.step[a];
        else on_ray = on_ray && d[a] == 0;
      }
      if (on_ray && along >= 1 && along <= reach) return static_cast<std::uint32_t>(goal_);
      if (v == -kLongRun) {  // free all the way: look again from there
        x += kLongRun * m.step;
        xi = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(xi) + kLongRun * m.delta);
        continue;
      }
      if (v <= 0) return kNone;
      return static_cast<std::uint32_t>(static_cast<std::ptrdiff_t>(xi) + v * m.delta);
    }
  }

  /// A neighbour y of x that x reaches in one allowed move while x's predecessor p (a neighbour
  /// of y too) does not.
  bool hasForced(const Eigen::Vector3i& x, std::size_t xi, const Eigen::Vector3i& p, std::size_t pi,
                 const Move& m) const {
    for (const Move& o : moves_.all()) {
      const Eigen::Vector3i fromp = o.step + m.step;
      if (fromp.cwiseAbs().maxCoeff() > 1 || fromp.isZero()) continue;
      if (!moves_.legal(x, xi, o)) continue;
      if (!moves_.legal(p, pi, moves_[moves_.find(fromp)])) return true;
    }
    return false;
  }

  /// Moves to scan from jump point x reached along m (all moves at the start): every allowed
  /// move except those to cells its predecessor reaches in one allowed move.
  template <class F>
  void successors(const Eigen::Vector3i& x, std::size_t xi, int mi, F&& visit) const {
    if (mi < 0) {
      for (int k = 0; k < static_cast<int>(moves_.all().size()); ++k)
        if (moves_.legal(x, xi, moves_[k])) visit(k);
      return;
    }
    const Move& m = moves_[mi];
    const Eigen::Vector3i p = x - m.step;
    const auto pi = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(xi) - m.delta);
    const bool near = moves_.nearObstacle(p, pi);
    for (int k = 0; k < static_cast<int>(moves_.all().size()); ++k) {
      const Move& o = moves_[k];
      const Eigen::Vector3i fromp = o.step + m.step;
      if (fromp.isZero()) continue;  // back to p
      const bool neighbour_of_p = fromp.cwiseAbs().maxCoeff() <= 1;
      if (neighbour_of_p && !near) continue;  // p reaches it directly
      if (!moves_.legal(x, xi, o)) continue;
      if (neighbour_of_p && moves_.legal(p, pi, moves_[moves_.find(fromp)])) continue;
      visit(k);
    }
  }

 private:
  const OccupancyGrid& grid_;
  const Moves& moves_;
  std::size_t goal_;
  Eigen::Vector3i goal_cell_;
  const std::array<std::vector<std::int16_t>, 6>* straight_ = nullptr;  // 3D grids only
};

}  // namespace

std::uint64_t gridFingerprint(const OccupancyGrid& grid) {
  const std::uint64_t key =
      hashBytes(grid.blocked.data(), grid.blocked.size(), hashBytes(grid.size.data(), sizeof(int) * 3));
  return key == 0 ? 1 : key;  // 0 means "not computed"
}

std::optional<GridPath> searchJps(const OccupancyGrid& grid, const Eigen::Vector3i& start,
                                  const Eigen::Vector3i& goal, SearchWorkspace& workspace,
                                  std::uint64_t grid_key) {
  if (!endpointsUsable(grid, start, goal)) return std::nullopt;
  workspace.prepare(grid.cellCount());
  SearchAccess s{workspace};
  const Moves moves(grid);
  Jumper jumper(grid, moves, static_cast<std::uint32_t>(grid.index(goal)));
  // In 3D a diagonal scan runs a straight scan from every cell it passes: from the tables,
  // each is one lookup (planar grids scan; their scans are short).
  if (!grid.planar) jumper.useStraightTables(s, grid_key != 0 ? grid_key : gridFingerprint(grid));
  return bestFirst(grid, start, goal, s,
                   [&](const Eigen::Vector3i& c, std::uint32_t index, double g, auto&& relax) {
                     int incoming = -1;
                     if (const std::uint32_t pj = s.parent(index); pj != kNone) {
                       const Eigen::Vector3i d = c - grid.cell(pj);
                       incoming = moves.find(Eigen::Vector3i(d.x() > 0 ? 1 : d.x() < 0 ? -1 : 0,
                                                             d.y() > 0 ? 1 : d.y() < 0 ? -1 : 0,
                                                             d.z() > 0 ? 1 : d.z() < 0 ? -1 : 0));
                     }
                     jumper.successors(c, index, incoming, [&](int k) {
                       const std::uint32_t j = jumper.jump(c, index, k);
                       if (j == kNone) return;
                       const Eigen::Vector3i jc = grid.cell(j);
                       relax(j, jc, g + octileDistance(c, jc));
                     });
                   });
}

std::optional<GridPath> searchGrid(SearchAlgorithm algorithm, const OccupancyGrid& grid,
                                   const Eigen::Vector3i& start, const Eigen::Vector3i& goal,
                                   SearchWorkspace& workspace, std::uint64_t grid_key) {
  if (algorithm == SearchAlgorithm::MultiRes) {  // blocks built here; GridPlanner keeps them
    FreeBlockWorkspace w;
    return searchFreeBlocks(buildFreeBlocks(grid), start, goal, w);
  }
  return algorithm == SearchAlgorithm::Jps ? searchJps(grid, start, goal, workspace, grid_key)
                                           : searchAStar(grid, start, goal, workspace);
}

}  // namespace og
