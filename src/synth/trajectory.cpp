#include "og/synth/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <tuple>

#include "og/synth/rng.hpp"

namespace og {

namespace {
constexpr double kPi = 3.14159265358979323846;
double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}
double rad(double deg) { return deg * kPi / 180.0; }

enum class Look { Transfer, Outward, Inward };

struct Tag {
  Look look = Look::Transfer;
  int region = 0;
  double height = 1.45;
};

/// A* on 8-connected walkable cells (no corner cutting); the cells from a (excluded) to b.
std::vector<int> astar(const FloorGrid& g, const std::vector<std::uint8_t>& walk, int a, int b) {
  if (a == b) return {};
  const int n = static_cast<int>(walk.size());
  std::vector<double> cost(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<int> from(static_cast<std::size_t>(n), -1);
  using Entry = std::tuple<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const int bx = b % g.width, by = b / g.width;
  auto h = [&](int i) {
    const double dx = std::abs(i % g.width - bx), dy = std::abs(i / g.width - by);
    return (dx + dy) + (std::sqrt(2.0) - 2.0) * std::min(dx, dy);
  };
  cost[static_cast<std::size_t>(a)] = 0;
  open.push({h(a), a});
  while (!open.empty()) {
    const auto [f, i] = open.top();
    open.pop();
    if (i == b) break;
    if (f > cost[static_cast<std::size_t>(i)] + h(i) + 1e-9) continue;
    const int x = i % g.width, y = i / g.width;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy) continue;
        const int nx = x + dx, ny = y + dy;
        if (!g.inside(nx, ny) || !walk[g.index(nx, ny)]) continue;
        if (dx && dy && (!walk[g.index(x + dx, y)] || !walk[g.index(x, y + dy)])) continue;
        const int j = static_cast<int>(g.index(nx, ny));
        const double c = cost[static_cast<std::size_t>(i)] + ((dx && dy) ? std::sqrt(2.0) : 1.0);
        if (c < cost[static_cast<std::size_t>(j)] - 1e-12) {
          cost[static_cast<std::size_t>(j)] = c;
          from[static_cast<std::size_t>(j)] = i;
          open.push({c + h(j), j});
        }
      }
  }
  if (from[static_cast<std::size_t>(b)] < 0) return {};
  std::vector<int> path;
  for (int i = b; i != a; i = from[static_cast<std::size_t>(i)]) path.push_back(i);
  std::reverse(path.begin(), path.end());
  return path;
}

/// Cells reachable from `start` over walkable cells (4-neighbours; the same set as 8-neighbours
/// without corner cutting).
std::vector<std::uint8_t> reachable(const FloorGrid& g, const std::vector<std::uint8_t>& walk,
                                    int start) {
  std::vector<std::uint8_t> seen(walk.size(), 0);
  std::vector<int> stack{start};
  seen[static_cast<std::size_t>(start)] = 1;
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    const int x = i % g.width, y = i / g.width;
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int nx = x + dx[k], ny = y + dy[k];
      if (!g.inside(nx, ny)) continue;
      const std::size_t j = g.index(nx, ny);
      if (walk[j] && !seen[j]) {
        seen[j] = 1;
        stack.push_back(static_cast<int>(j));
      }
    }
  }
  return seen;
}

}  // namespace

void TrajectoryConfig::validate() const {
  configCheck(speed > 0 && speed < 5, "trajectory.speed must be in (0, 5) m/s");
  configCheck(rate_hz > 0, "trajectory.rate_hz must be > 0");
  configCheck(frame_stride >= 1, "trajectory.frame_stride must be >= 1");
  configCheck(loops >= 1 && loops <= 10, "trajectory.loops must be in [1, 10]");
  configCheck(height_min > 0 && height_max >= height_min, "trajectory heights must satisfy 0 < min <= max");
  configCheck(clearance >= 0, "trajectory.clearance must be >= 0");
  configCheck(ring_fraction > 0 && ring_fraction < 1, "trajectory.ring_fraction must be in (0, 1)");
  configCheck(waypoints >= 3, "trajectory.waypoints must be >= 3");
  configCheck(yaw_period_s > 0 && pitch_period_s > 0, "trajectory periods must be > 0");
  configCheck(max_turn_rate_deg > 0, "trajectory.max_turn_rate_deg must be > 0");
}

Pose lookPose(const Eigen::Vector3d& position, double yaw, double pitch) {
  const Eigen::Vector3d f(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
  const Eigen::Vector3d right = f.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d down = f.cross(right);
  Pose p;
  p.matrix.block<3, 1>(0, 0) = right;
  p.matrix.block<3, 1>(0, 1) = down;
  p.matrix.block<3, 1>(0, 2) = f;
  p.matrix.block<3, 1>(0, 3) = position;
  return p;
}

std::vector<std::size_t> evenSubset(std::size_t count, std::size_t n) {
  std::vector<std::size_t> out;
  if (n == 0 || n >= count) {
    for (std::size_t i = 0; i < count; ++i) out.push_back(i);
    return out;
  }
  if (n == 1) return {0};
  for (std::size_t i = 0; i < n; ++i)
    out.push_back(static_cast<std::size_t>(std::llround(static_cast<double>(i) * static_cast<double>(count - 1) / static_cast<double>(n - 1))));
  return out;
}

namespace {

// The path through the rooms as grid cells, one tag per cell.
struct CellPath {
  std::vector<int> cells;
  std::vector<Tag> tags;
  int current = -1;  // the cell walked to last; -1 before the first
  void add(int cell, const Tag& tag) {
    cells.push_back(cell);
    tags.push_back(tag);
  }
};

// A room's cells to visit and the walkable cells to reach them.
struct RoomCells {
  std::vector<std::uint8_t> walk;
  std::vector<int> cells;
};

// The walkable cells at the largest clearance radius for which `current` (-1: none yet) can
// reach some of the room, and those reachable cells of the room (none: the room is skipped).
RoomCells reachableRoomCells(const FloorGrid& g, const std::vector<float>& cl,
                             const TrajectoryRegion& reg, double clearance, int current) {
  RoomCells room;
  for (double radius : {clearance, 0.25, 0.15, 0.0}) {
    room.walk.assign(g.cells.size(), 0);
    room.cells.clear();
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const std::size_t i = g.index(x, y);
        if (!g.cells[i] || cl[i] < radius) continue;
        room.walk[i] = 1;
        const Eigen::Vector2d p = g.center(x, y);
        if (p.x() >= reg.min.x() && p.y() >= reg.min.y() && p.x() <= reg.max.x() && p.y() <= reg.max.y())
          room.cells.push_back(static_cast<int>(i));
      }
    // Keep this radius when the previous position can reach the region (through a doorway
    // the larger clearance may close); only the reachable cells of the region are visited.
    if (current >= 0 && room.walk[static_cast<std::size_t>(current)]) {
      const std::vector<std::uint8_t> seen = reachable(g, room.walk, current);
      std::erase_if(room.cells, [&](int i) { return !seen[static_cast<std::size_t>(i)]; });
    } else if (current >= 0) {
      room.cells.clear();
    }
    if (!room.cells.empty()) break;
  }
  return room;
}

// The centre of a room's cells and half the extent of their bounding box.
struct RoomExtent {
  Eigen::Vector2d centre, half;
};

RoomExtent roomExtent(const FloorGrid& g, const std::vector<int>& cells) {
  Eigen::Vector2d centre(0, 0), lo(1e9, 1e9), hi(-1e9, -1e9);
  for (int i : cells) {
    const Eigen::Vector2d p = g.center(i % g.width, i / g.width);
    centre += p;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  centre /= static_cast<double>(cells.size());
  const Eigen::Vector2d half = 0.5 * (hi - lo);
  return {centre, half};
}

// A loop's waypoints: the room cells nearest to `count` points on an ellipse around the
// centre (frac of the way to the extent), consecutive repeats dropped, closed.
std::vector<int> loopWaypoints(const FloorGrid& g, const std::vector<int>& cells,
                               const RoomExtent& extent, double frac, double phase, double dir,
                               int count) {
  const Eigen::Vector2d& centre = extent.centre;
  const Eigen::Vector2d& half = extent.half;
  std::vector<int> wps;
  for (int k = 0; k < count; ++k) {
    const double th = phase + dir * 2 * kPi * k / count;
    const Eigen::Vector2d want = centre + frac * Eigen::Vector2d(half.x() * std::cos(th), half.y() * std::sin(th));
    int best = cells.front();
    double best_d = 1e18;
    for (int i : cells) {
      const double d = (g.center(i % g.width, i / g.width) - want).squaredNorm();
      if (d < best_d) best_d = d, best = i;
    }
    if (wps.empty() || wps.back() != best) wps.push_back(best);
  }
  if (wps.size() > 1 && wps.back() == wps.front()) wps.pop_back();
  wps.push_back(wps.front());  // close the loop
  return wps;
}

// Walks from waypoint to waypoint (A* between them; an unreachable one is skipped). The path's
// first cell and the way into a room's first loop are transfers.
void walkLoop(const FloorGrid& g, const std::vector<std::uint8_t>& walk,
              const std::vector<int>& wps, int loop, int region, double height, CellPath& path) {
  for (std::size_t k = 0; k < wps.size(); ++k) {
    const Look look = (path.current < 0 || (k == 0 && loop == 0)) ? Look::Transfer
                      : (loop % 2 == 0 ? Look::Outward : Look::Inward);
    if (path.current < 0) {
      path.current = wps[k];
      path.add(path.current, {look, region, height});
      continue;
    }
    const auto seg = astar(g, walk, path.current, wps[k]);
    if (seg.empty() && path.current != wps[k]) continue;
    for (int i : seg) path.add(i, {look, region, height});
    path.current = wps[k];
  }
}

// Walks c.loops loops through a room (outwards, inwards, ...: one random phase each, heights
// from height_min to height_max). False when no cell of the room can be reached.
bool visitRoom(const FloorGrid& g, const std::vector<float>& cl, const TrajectoryRegion& reg,
               int region, const TrajectoryConfig& c, Rng& rng, CellPath& path,
               Eigen::Vector2d& centre) {
  RoomCells room = reachableRoomCells(g, cl, reg, c.clearance, path.current);
  if (room.cells.empty()) return false;
  const int current = path.current;
  if (current >= 0 && !room.walk[static_cast<std::size_t>(current)]) room.walk[static_cast<std::size_t>(current)] = 1;
  const RoomExtent extent = roomExtent(g, room.cells);
  centre = extent.centre;
  for (int loop = 0; loop < c.loops; ++loop) {
    const double frac = c.ring_fraction * (loop % 2 == 0 ? 1.0 : 0.6);
    const double phase = rng.uniform(0.0, 2 * kPi), dir = loop % 2 == 0 ? 1.0 : -1.0;
    const double height = c.loops > 1 ? c.height_min + (c.height_max - c.height_min) * loop / (c.loops - 1)
                                      : 0.5 * (c.height_min + c.height_max);
    const std::vector<int> wps = loopWaypoints(g, room.cells, extent, frac, phase, dir, c.waypoints);
    walkLoop(g, room.walk, wps, loop, region, height, path);
  }
  return true;
}

// The cell path through every reachable room, in the given order; centres[r] is room r's
// centre (unset for a room not visited).
CellPath planCellPath(const FloorGrid& g, const std::vector<TrajectoryRegion>& regions,
                      const TrajectoryConfig& c, Rng& rng, std::vector<Eigen::Vector2d>& centres) {
  const auto cl = clearance(g);
  CellPath path;
  for (std::size_t r = 0; r < regions.size(); ++r)
    visitRoom(g, cl, regions[r], static_cast<int>(r), c, rng, path, centres[r]);
  return path;
}

// Points along the path, each with the tag of the cell it was taken towards.
struct Samples {
  std::vector<Eigen::Vector2d> pos;
  std::vector<Tag> tags;
};

// Resamples the cell path at one sample per ds metres of walking.
Samples resamplePath(const FloorGrid& g, const CellPath& path, double ds) {
  std::vector<Eigen::Vector2d> pts;
  std::vector<Tag> ptag;
  for (std::size_t i = 0; i < path.cells.size(); ++i) {
    pts.push_back(g.center(path.cells[i] % g.width, path.cells[i] / g.width));
    ptag.push_back(path.tags[i]);
  }
  Samples s;
  s.pos.push_back(pts.front());
  s.tags.push_back(ptag.front());
  double carry = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Eigen::Vector2d a = pts[i - 1], b = pts[i];
    const double len = (b - a).norm();
    double s_at = ds - carry;
    while (s_at <= len) {
      s.pos.push_back(a + (b - a) * (s_at / len));
      s.tags.push_back(ptag[i]);
      s_at += ds;
    }
    carry = len - (s_at - ds);
  }
  return s;
}

// Moving average of positions and heights over ±m samples, twice.
void smoothPath(std::vector<Eigen::Vector2d>& samples, std::vector<double>& height, int m) {
  const std::size_t n = samples.size();
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Eigen::Vector2d> sp(n);
    std::vector<double> sh(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t lo = i >= static_cast<std::size_t>(m) ? i - static_cast<std::size_t>(m) : 0;
      const std::size_t hi = std::min(n - 1, i + static_cast<std::size_t>(m));
      Eigen::Vector2d acc(0, 0);
      double hacc = 0;
      for (std::size_t j = lo; j <= hi; ++j) acc += samples[j], hacc += height[j];
      sp[i] = acc / static_cast<double>(hi - lo + 1);
      sh[i] = hacc / static_cast<double>(hi - lo + 1);
    }
    samples.swap(sp);
    height.swap(sh);
  }
}

// Head orientation along the smoothed path: targets by look mode plus look-around, yaw rate
// limited; every frame_stride-th sample becomes a pose. A single sample spins on the spot.
std::vector<Pose> headPoses(const FloorGrid& g, const TrajectoryConfig& c,
                            const std::vector<Eigen::Vector2d>& samples,
                            const std::vector<Tag>& stag, const std::vector<double>& height,
                            const std::vector<Eigen::Vector2d>& centres, int m) {
  const std::size_t n = samples.size();
  std::vector<Pose> poses;
  double yaw = 0;
  const double max_step = rad(c.max_turn_rate_deg) / c.rate_hz;
  auto heading = [&](std::size_t i) {
    const std::size_t a = i >= static_cast<std::size_t>(m) ? i - static_cast<std::size_t>(m) : 0;
    const std::size_t b = std::min(n - 1, i + static_cast<std::size_t>(m));
    const Eigen::Vector2d d = samples[b] - samples[a];
    return d.norm() > 1e-6 ? std::atan2(d.y(), d.x()) : yaw;
  };
  const bool spin = n < 2;
  const std::size_t total = spin ? static_cast<std::size_t>(2 * kPi / max_step) + 1 : n;
  for (std::size_t i = 0; i < total; ++i) {
    const std::size_t k = std::min(i, n - 1);
    const double t = static_cast<double>(i) / c.rate_hz;
    const Tag& tag = stag[k];
    const Eigen::Vector2d to_centre = centres[static_cast<std::size_t>(tag.region)] - samples[k];
    double target;
    if (spin) {
      target = yaw + max_step;
    } else if (tag.look == Look::Transfer || to_centre.norm() < 0.3) {
      target = heading(k);
    } else {
      const double base = tag.look == Look::Inward ? std::atan2(to_centre.y(), to_centre.x())
                                                   : std::atan2(-to_centre.y(), -to_centre.x());
      target = base + rad(c.yaw_sweep_deg) * std::sin(2 * kPi * t / c.yaw_period_s);
    }
    if (i == 0) yaw = target;
    else yaw = wrap(yaw + std::clamp(wrap(target - yaw), -max_step, max_step));
    const double pitch = rad(c.pitch_deg) + rad(c.pitch_sweep_deg) * std::sin(2 * kPi * t / c.pitch_period_s + 1.0);
    if (i % static_cast<std::size_t>(c.frame_stride) == 0)
      poses.push_back(lookPose(Eigen::Vector3d(samples[k].x(), samples[k].y(), g.floor_z + height[k]), yaw, pitch));
  }
  return poses;
}

}  // namespace

std::vector<Pose> planTrajectory(const FloorGrid& g, const std::vector<TrajectoryRegion>& regions,
                                 const TrajectoryConfig& c, std::uint64_t seed) {
  validateConfig(c);
  Rng rng(seed);
  std::vector<Eigen::Vector2d> centres(regions.size());
  const CellPath path = planCellPath(g, regions, c, rng, centres);
  if (path.cells.empty()) return {};
  const double ds = c.speed / c.rate_hz;
  Samples s = resamplePath(g, path, ds);
  std::vector<double> height(s.pos.size());
  for (std::size_t i = 0; i < height.size(); ++i) height[i] = s.tags[i].height;
  const int m = std::max(1, static_cast<int>(std::lround(0.3 / ds)));
  smoothPath(s.pos, height, m);
  return headPoses(g, c, s.pos, s.tags, height, centres, m);
}

}  // namespace og
