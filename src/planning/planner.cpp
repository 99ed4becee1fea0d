#include "og/planning/planner.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace og {

namespace {

std::string pointText(const Eigen::Vector3d& p) { return fmt::format("({:.3f}, {:.3f}, {:.3f})", p.x(), p.y(), p.z()); }

/// The free cell of `grid` nearest to p (its own when free) within `limit` metres; ties:
/// lowest index.
std::optional<Eigen::Vector3i> snapOn(const OccupancyGrid& grid, const Eigen::Vector3d& p, double limit) {
  if (!p.allFinite()) return std::nullopt;
  const Eigen::Vector3i c = grid.cellOf(p);
  if (grid.free(c)) return c;
  const int r = static_cast<int>(std::ceil(limit / grid.resolution)) + 1;
  Eigen::Vector3i lo = c - Eigen::Vector3i::Constant(r), hi = c + Eigen::Vector3i::Constant(r);
  if (grid.planar) lo.z() = hi.z() = 0;
  lo = lo.cwiseMax(Eigen::Vector3i::Zero());
  hi = hi.cwiseMin(grid.size - Eigen::Vector3i::Ones());
  std::optional<Eigen::Vector3i> best;
  double best_d = limit + 1e-9;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Eigen::Vector3i q(x, y, z);
        if (grid.blocked[grid.index(q)]) continue;
        Eigen::Vector3d d = grid.centre(q) - p;
        if (grid.planar) d.z() = 0;
        const double dist = d.norm();
        if (dist < best_d) best_d = dist, best = q;  // scan order = index order: ties keep the lowest
      }
  return best;
}

}  // namespace

GridPlanner::GridPlanner(OccupancyGrid grid, PlannerConfig config, std::optional<OccupancyGrid> known,
                         std::optional<OccupancyGrid> open)
    : grid_(std::move(grid)), config_(std::move(config)), known_(std::move(known)), open_(std::move(open)) {
  config_.validate();
  if (grid_.blocked.size() != static_cast<std::size_t>(grid_.size.prod()) ||
      (grid_.planar && grid_.size.z() != 1) || !(grid_.resolution > 0))
    throw std::invalid_argument("GridPlanner: inconsistent occupancy grid");
  const auto sameShape = [&](const OccupancyGrid& o) {
    return o.size == grid_.size && o.blocked.size() == grid_.blocked.size() &&
           o.resolution == grid_.resolution && o.origin == grid_.origin;
  };
  if (known_ && !sameShape(*known_)) throw std::invalid_argument("GridPlanner: the known-floor grid differs in shape");
  if (open_ && !sameShape(*open_)) throw std::invalid_argument("GridPlanner: the open grid differs in shape");
  components_ = freeComponents(grid_);
  if (known_) known_components_ = freeComponents(*known_);
}

GridPlanner::GridPlanner(MapGrid map, PlannerConfig config)
    : GridPlanner(std::move(map.grid), std::move(config), std::move(map.known), std::move(map.open)) {
  build_seconds_ = map.build_seconds;
}

GridPlanner GridPlanner::fromGraph(const OctreeGraph& graph, const PlannerConfig& config) {
  return GridPlanner(graphGrid(graph, config), config);
}

GridPlanner GridPlanner::fromCloud(std::span<const Eigen::Vector3f> points, const PlannerConfig& config,
                                   double voxel) {
  return GridPlanner(cloudGrid(points, config, voxel), config);
}

std::int32_t GridPlanner::component(const Eigen::Vector3i& cell) const {
  return grid_.inside(cell) ? components_.label[grid_.index(cell)] : -1;
}

std::optional<Eigen::Vector3i> GridPlanner::nearestCell(Layer over_layer, Layer target_layer,
                                                        const Eigen::Vector3i& from, std::int32_t part) {
  const OccupancyGrid &over = layer(over_layer), &target = layer(target_layer);
  const GridComponents& target_parts = target_layer == kKnown ? known_components_ : components_;
  // Breadth-first over the free cells of `over`, 8-connected (26 in 3D), from `from`, level by
  // level; in the first level that reaches such a cell, the one nearest to `from` (ties: lowest
  // index).
  if (seen_.size() != grid_.blocked.size()) seen_.assign(grid_.blocked.size(), 0), stamp_ = 0;
  if (++stamp_ == 0) std::fill(seen_.begin(), seen_.end(), 0), stamp_ = 1;
  queue_.clear();
  queue_.push_back(grid_.index(from));
  seen_[queue_.front()] = stamp_;
  const int dz = grid_.planar ? 0 : 1;
  std::optional<Eigen::Vector3i> best;
  std::int64_t best_d2 = 0;
  std::size_t level_end = 1;
  for (std::size_t head = 0; head < queue_.size(); ++head) {
    if (head == level_end) {
      if (best) return best;
      level_end = queue_.size();
    }
    const Eigen::Vector3i c = grid_.cell(queue_[head]);
    if (target.free(c) && (part < 0 || target_parts.label[queue_[head]] == part)) {
      const std::int64_t d2 = (c - from).cast<std::int64_t>().squaredNorm();
      if (!best || d2 < best_d2 || (d2 == best_d2 && grid_.index(c) < grid_.index(*best))) {
        best = c;
        best_d2 = d2;
      }
      continue;
    }
    for (int z = -dz; z <= dz; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
          const Eigen::Vector3i n = c + Eigen::Vector3i(x, y, z);
          if (!over.free(n)) continue;
          const std::size_t i = grid_.index(n);
          if (seen_[i] == stamp_) continue;
          seen_[i] = stamp_;
          queue_.push_back(i);
        }
  }
  return best;
}

std::optional<Eigen::Vector3i> GridPlanner::snap(const Eigen::Vector3d& p, double limit) const {
  return snapOn(grid_, p, limit);
}

void GridPlanner::floorLegs(const Eigen::Vector3i& s, const Eigen::Vector3i& g, std::vector<Leg>& legs) {
  if (known_) {
    const auto knownPart = [&](const Eigen::Vector3i& c) {
      return known_->free(c) ? known_components_.label[known_->index(c)] : -1;
    };
    const std::int32_t ks = knownPart(s), kg = knownPart(g);
    if (ks >= 0 && ks == kg) {
      legs.push_back({kKnown, s, g});
      return;
    }
    if (ks < 0 || kg < 0) {
      const auto entry_s = ks >= 0 ? std::optional(s) : nearestCell(kGrid, kKnown, s, kg);
      const std::int32_t part = entry_s ? knownPart(*entry_s) : -1;
      const auto entry_g = kg >= 0 ? std::optional(g) : entry_s ? nearestCell(kGrid, kKnown, g, part) : std::nullopt;
      if (entry_s && entry_g) {
        if (*entry_s != s) legs.push_back({kGrid, s, *entry_s});
        if (*entry_s != *entry_g) legs.push_back({kKnown, *entry_s, *entry_g});
        if (*entry_g != g) legs.push_back({kGrid, *entry_g, g});
        return;
      }
    }
  }
  legs.push_back({kGrid, s, g});
}

PlanResult GridPlanner::plan(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                             std::optional<SearchAlgorithm> algorithm) {
  const auto t0 = std::chrono::steady_clock::now();
  const SearchAlgorithm algo = algorithm.value_or(config_.searchAlgorithm());
  PlanResult r;
  r.algorithm = algorithmName(algo);
  r.start = from;
  r.goal = to;
  const auto done = [&](std::string reason) {
    r.success = reason.empty();
    r.reason = std::move(reason);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (!from.allFinite()) return done("the start is not a finite point");
  if (!to.allFinite()) return done("the goal is not a finite point");
  Eigen::Vector3d a = from, b = to;
  if (grid_.planar) a.z() = b.z() = grid_.plane_z;

  // An endpoint free on the open grid only (unseen floor), or in an obstacle with no free cell
  // of the grid but one of the open grid near it, is planned from there: it reaches the grid by
  // the shortest stretch over open cells.
  const auto endpoint = [&](const Eigen::Vector3d& p, bool& off) {
    const Eigen::Vector3i own = grid_.cellOf(p);
    off = open_ && !grid_.free(own) && open_->free(own);
    if (off) return std::optional(own);
    auto c = snap(p, config_.snap_limit);
    off = !c && open_;
    if (off) c = snapOn(*open_, p, config_.snap_limit);
    return c;
  };
  bool s_off = false, g_off = false;
  const auto s0 = endpoint(a, s_off);
  if (!s0)
    return done(fmt::format("the start {} is in an obstacle or outside the map and no free cell lies "
                            "within snap_limit = {} m",
                            pointText(from), config_.snap_limit));
  const auto g0 = endpoint(b, g_off);
  if (!g0)
    return done(fmt::format("the goal {} is in an obstacle or outside the map and no free cell lies "
                            "within snap_limit = {} m",
                            pointText(to), config_.snap_limit));
  r.start_snapped = *s0 != grid_.cellOf(a);
  r.goal_snapped = *g0 != grid_.cellOf(b);
  std::optional<Eigen::Vector3i> s = s0, g = g0;
  if (s_off) s = nearestCell(kOpen, kGrid, *s0, g_off ? -1 : component(*g0));
  if (s && g_off) g = nearestCell(kOpen, kGrid, *g0, component(*s));
  std::vector<Leg> legs;
  // Both on unseen floor that reaches no mapped floor: a path over it alone, if one exists.
  const bool direct = s_off && g_off && (!s || !g);
  if (direct) {
    legs.push_back({kOpen, *s0, *g0});
  } else {
    if (!s || !g)
      return done(fmt::format("the {} lies off the mapped floor and no free path leads from it to "
                              "floor that reaches the {}",
                              s ? "goal" : "start", s ? "start" : "goal"));
    if (component(*s) != component(*g))
      return done("the goal is not reachable from the start: they lie in different free regions of the map");
    if (*s != *s0) legs.push_back({kOpen, *s0, *s});
    floorLegs(*s, *g, legs);
    if (*g != *g0) legs.push_back({kOpen, *g, *g0});
  }

  std::vector<Eigen::Vector3d> pts;
  for (std::size_t l = 0; l < legs.size(); ++l) {
    const Leg& leg = legs[l];
    const OccupancyGrid& grid = layer(leg.on);
    // 3D JPS finds its tables by the grid's key: each grid is hashed once, by its first JPS plan;
    // the multi-resolution search's blocks are built by its first plan.
    std::uint64_t& key = keys_[leg.on];
    std::optional<FreeBlocks>& blocks = blocks_[leg.on];
    if (algo == SearchAlgorithm::Jps && !grid.planar && key == 0) key = gridFingerprint(grid);
    if (algo == SearchAlgorithm::MultiRes && !blocks) blocks = buildFreeBlocks(grid);
    const auto path = algo == SearchAlgorithm::MultiRes ? searchFreeBlocks(*blocks, leg.from, leg.to, block_workspace_)
                                                        : searchGrid(algo, grid, leg.from, leg.to, workspace_, key);
    if (!path)
      return done(direct ? "the start and the goal lie off the mapped floor and no free path joins them"
                         : "the search found no path");
    r.nodes_expanded += path->expanded;
    r.grid_cost += path->cost * grid.resolution;

    const bool first = l == 0, last = l + 1 == legs.size();
    std::vector<Eigen::Vector3d> leg_pts;
    leg_pts.reserve(path->cells.size() + 2);
    leg_pts.push_back(first && !r.start_snapped ? a : grid.centre(path->cells.front()));
    for (std::size_t i = 1; i + 1 < path->cells.size(); ++i) leg_pts.push_back(grid.centre(path->cells[i]));
    leg_pts.push_back(last && !r.goal_snapped ? b : grid.centre(path->cells.back()));
    if (!pathFree(grid, leg_pts)) {  // an endpoint exactly on a cell face: use the cell centres
      leg_pts.front() = grid.centre(path->cells.front());
      leg_pts.back() = grid.centre(path->cells.back());
    }
    if (config_.shorten) leg_pts = shortenPath(grid, leg_pts);
    pts.insert(pts.end(), leg_pts.begin() + (first ? 0 : 1), leg_pts.end());
  }
  r.waypoints = std::move(pts);
  r.length = polylineLength(r.waypoints);
  return done("");
}

std::vector<Eigen::Vector3d> shortenPath(const OccupancyGrid& grid, const std::vector<Eigen::Vector3d>& path) {
  if (path.size() <= 2) return path;
  std::vector<Eigen::Vector3d> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = i + 1;
    while (j + 1 < path.size() && segmentFree(grid, path[i], path[j + 1])) ++j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

double polylineLength(const std::vector<Eigen::Vector3d>& path) {
  double length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

std::optional<Eigen::Vector3d> goalNearNode(const GridPlanner& planner, const OctreeGraph& graph,
                                            std::uint32_t node_index,
                                            const std::optional<Eigen::Vector3d>& from) {
  const GraphNode& node = graph.nodes.at(node_index);
  const OccupancyGrid& grid = planner.grid();
  std::int32_t want = -1;
  if (from) {
    Eigen::Vector3d a = *from;
    if (grid.planar) a.z() = grid.plane_z;
    if (const auto s = planner.snap(a, planner.config().snap_limit)) want = planner.component(*s);
  }
  Box3f box = node.bbox;
  if (box.isEmpty()) box = Box3f(node.centre, node.centre);
  Eigen::Vector3d lo = box.min().cast<double>(), hi = box.max().cast<double>();
  Eigen::Vector3d centre = node.centre.cast<double>();
  if (grid.planar) {
    lo.z() = hi.z() = centre.z() = grid.plane_z;
  }
  std::optional<std::size_t> best;
  double best_d = std::numeric_limits<double>::infinity(), best_c = best_d;
  for (std::size_t i = 0; i < grid.cellCount(); ++i) {
    if (grid.blocked[i]) continue;
    const Eigen::Vector3i c = grid.cell(i);
    if (want >= 0 && planner.component(c) != want) continue;
    const Eigen::Vector3d p = grid.centre(c);
    const double d = (p - p.cwiseMax(lo).cwiseMin(hi)).norm();
    const double dc = (p - centre).norm();
    if (d < best_d - 1e-12 || (d <= best_d + 1e-12 && dc < best_c - 1e-12)) {
      best = i;
      best_d = d;
      best_c = dc;
    }
  }
  if (!best) return std::nullopt;
  return grid.centre(grid.cell(*best));
}

PlanResult planToNode(GridPlanner& planner, const OctreeGraph& graph, const Eigen::Vector3d& from,
                      std::uint32_t node_index, std::optional<SearchAlgorithm> algorithm) {
  if (node_index >= graph.nodes.size())
    throw std::out_of_range(fmt::format("planToNode: node index {} of {}", node_index, graph.nodes.size()));
  const auto goal = goalNearNode(planner, graph, node_index, from);
  if (!goal) {
    PlanResult r;
    r.algorithm = algorithmName(algorithm.value_or(planner.config().searchAlgorithm()));
    r.start = from;
    const GraphNode& node = graph.nodes[node_index];
    r.goal = node.centre.cast<double>();
    r.reason = fmt::format("no free cell reachable from the start lies near node {} ({})", node.id, node.label);
    return r;
  }
  return planner.plan(from, *goal, algorithm);
}

}  // namespace og
