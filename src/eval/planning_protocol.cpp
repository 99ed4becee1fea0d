#include "og/eval/planning_protocol.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>

#include "og/core/error.hpp"
#include "og/io/dataset.hpp"
#include "og/io/ground_truth.hpp"
#include "og/planning/map_grids.hpp"
#include "og/planning/planner.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {

const nlohmann::json& key(const nlohmann::json& j, const char* name, const std::string& where) {
  const auto it = j.find(name);
  if (it == j.end()) throw InputError(where, fmt::format("free-space grid has no '{}'", name));
  return *it;
}

double number(const nlohmann::json& j, const char* name, const std::string& where) {
  const auto& v = key(j, name, where);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw InputError(where, fmt::format("free-space '{}' must be a finite number", name));
  return v.get<double>();
}

int positive(const nlohmann::json& j, const char* name, const std::string& where) {
  const auto& v = key(j, name, where);
  if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 1'000'000)
    throw InputError(where, fmt::format("free-space '{}' must be an integer in [1, 1000000]", name));
  return static_cast<int>(v.get<long long>());
}

/// splitmix64: the same stream on every platform.
struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) {
    return static_cast<std::size_t>(static_cast<double>(next() >> 11) * 0x1.0p-53 * static_cast<double>(n));
  }
};

double horizontal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).head<2>().norm(); }

}  // namespace

GroundTruthSpace groundTruthSpaceFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "free-space grid must be a JSON object");
  const auto& origin = key(j, "origin", where);
  if (!origin.is_array() || origin.size() != 2 || !origin[0].is_number() || !origin[1].is_number())
    throw InputError(where, "free-space 'origin' must be [x, y]");
  const double res = number(j, "resolution", where);
  if (!(res > 0.001 && res <= 10.0)) throw InputError(where, "free-space 'resolution' must be in (0.001, 10]");
  const int w = positive(j, "width", where), h = positive(j, "height", where);
  const double floor_z = j.contains("floor_z") ? number(j, "floor_z", where) : 0.0;
  const auto& cells = key(j, "cells", where);
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  if (!cells.is_array() || cells.size() != n)
    throw InputError(where, fmt::format("free-space 'cells' must hold width x height = {} values (has {})", n,
                                        cells.is_array() ? cells.size() : 0));
  GroundTruthSpace gt;
  gt.source = where;
  gt.floor = OccupancyGrid::make({origin[0].get<double>(), origin[1].get<double>(), floor_z}, res, {w, h, 1},
                                 true, floor_z);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& c = cells[i];
    if (!c.is_number_integer() || (c.get<long long>() != 0 && c.get<long long>() != 1))
      throw InputError(where, fmt::format("free-space cell {} must be 0 or 1", i));
    gt.floor.blocked[i] = c.get<long long>() == 1 ? 0 : 1;
  }
  return gt;
}

OccupancyGrid freeVolumeFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "free volume must be a JSON object");
  const auto& origin = key(j, "origin", where);
  if (!origin.is_array() || origin.size() != 3 || !origin[0].is_number() || !origin[1].is_number() ||
      !origin[2].is_number())
    throw InputError(where, "free-volume 'origin' must be [x, y, z]");
  const double res = number(j, "resolution", where);
  if (!(res > 0.001 && res <= 10.0)) throw InputError(where, "free-volume 'resolution' must be in (0.001, 10]");
  const auto& size = key(j, "size", where);
  if (!size.is_array() || size.size() != 3)
    throw InputError(where, "free-volume 'size' must be [nx, ny, nz]");
  Eigen::Vector3i n;
  for (int k = 0; k < 3; ++k) {
    const auto& v = size[static_cast<std::size_t>(k)];
    if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 100'000)
      throw InputError(where, "free-volume 'size' entries must be integers in [1, 100000]");
    n[k] = static_cast<int>(v.get<long long>());
  }
  const std::size_t total = static_cast<std::size_t>(n.x()) * static_cast<std::size_t>(n.y()) *
                            static_cast<std::size_t>(n.z());
  if (total > 200'000'000) throw InputError(where, fmt::format("free volume of {} voxels is too large", total));
  const auto& runs = key(j, "runs", where);
  if (!runs.is_array()) throw InputError(where, "free-volume 'runs' must be an array");
  OccupancyGrid grid = OccupancyGrid::make({origin[0].get<double>(), origin[1].get<double>(), origin[2].get<double>()},
                                           res, n, false);
  std::size_t at = 0;
  std::uint8_t blocked = 1;
  for (const auto& r : runs) {
    if (!r.is_number_integer() || r.get<long long>() < 0 || static_cast<std::uint64_t>(r.get<long long>()) > total - at)
      throw InputError(where, fmt::format("free-volume runs must be counts adding up to {} voxels", total));
    const auto length = static_cast<std::size_t>(r.get<long long>());
    std::fill_n(grid.blocked.begin() + static_cast<std::ptrdiff_t>(at), length, blocked);
    at += length;
    blocked = blocked ? 0 : 1;
  }
  if (at != total)
    throw InputError(where, fmt::format("free-volume runs cover {} of {} voxels", at, total));
  return grid;
}

GroundTruthSpace loadGroundTruthSpace(const fs::path& scan_dir) {
  const fs::path file = scan_dir / "gt" / "free_space.json";
  if (!fs::exists(file))
    throw InputError(file, "no ground-truth free space (the scan folder must come from `octree-graph synth` "
                           "or `render-cloud`)");
  GroundTruthSpace gt = groundTruthSpaceFromJson(loadJsonFile(file), file.string());
  const fs::path volume = scan_dir / "gt" / "free_volume.json";
  if (fs::exists(volume)) {
    gt.volume = freeVolumeFromJson(loadJsonFile(volume), volume.string());
    gt.volume_source = volume;
  }
  return gt;
}

OctreeGraph groundTruthGraph(const fs::path& scan_dir, const GraphConfig& config) {
  const auto dataset = openDataset(scan_dir);
  const auto gt = dataset->groundTruth();
  if (!gt || gt->instance.empty()) throw InputError(scan_dir, "the scan has no ground-truth instances");
  const PointCloud& cloud = dataset->sceneCloud();
  if (gt->instance.size() != cloud.size())
    throw InputError(scan_dir, fmt::format("ground truth has {} vertices but the scene cloud {}",
                                           gt->instance.size(), cloud.size()));
  std::map<std::uint32_t, std::string> names;
  for (const ClassInfo& c : gt->classes) names.emplace(c.id, c.name);
  std::map<std::uint32_t, NodeInput> nodes;
  std::vector<std::uint8_t> finite(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint32_t id = gt->instance[i];
    finite[i] = cloud.positions[i].allFinite() ? 1 : 0;
    if (id == 0 || !finite[i]) continue;
    nodes[id].points.push_back(cloud.positions[i]);
  }
  // Only vertices with a finite position and a semantic id vote.
  const std::size_t labelled = std::min(gt->semantic.size(), cloud.size());
  const auto classes = majorityClassPerInstance(std::span(gt->instance).first(labelled),
                                                std::span(gt->semantic).first(labelled),
                                                std::span(finite).first(labelled));
  std::vector<NodeInput> inputs;
  for (auto& [id, in] : nodes) {
    const auto c = classes.find(id);
    const auto it = names.find(c != classes.end() ? c->second : 0);
    in.id = id;
    in.label = it != names.end() ? it->second : "object";
    in.confidence = 1.0f;
    inputs.push_back(std::move(in));
  }
  try {
    return buildOctreeGraph(std::move(inputs), config);
  } catch (const std::invalid_argument& e) {
    throw InputError(scan_dir, e.what());
  }
}

void PlanningProtocolConfig::validate() const {
  configCheck(pairs >= 1 && pairs <= 1'000'000, "pairs must be in [1, 1000000]");
  configCheck(!thresholds.empty(), "thresholds must not be empty");
  for (double t : thresholds) configCheck(std::isfinite(t) && t > 0, "thresholds must be > 0");
  configCheck(std::isfinite(min_pair_distance) && min_pair_distance >= 0, "min_pair_distance must be >= 0");
  configCheck(std::isfinite(sample_clearance), "sample_clearance must be finite");
  configCheck(std::isfinite(dense_voxel) && dense_voxel >= 0.005 && dense_voxel <= 2.0,
              "dense_voxel must be in [0.005, 2] m");
  planner.validate();
}

std::vector<PlanningPair> samplePlanningPairs(const GroundTruthSpace& gt, const PlanningProtocolConfig& config) {
  const bool drone = config.planner.agentKind() == AgentKind::Drone;
  if (drone && !gt.hasVolume())
    throw InputError(gt.source, "the scan has no ground-truth free volume (gt/free_volume.json) for a drone; "
                                "make it again with this version of `octree-graph synth` or `render-cloud`");
  const OccupancyGrid& grid = drone ? gt.volume : gt.floor;
  const std::string& where = drone ? gt.volume_source.string() : gt.source.string();
  // Clearance with the outside of the grid counted as blocked (a ring of blocked cells).
  const Eigen::Vector3i pad = grid.planar ? Eigen::Vector3i(1, 1, 0) : Eigen::Vector3i(1, 1, 1);
  OccupancyGrid padded = OccupancyGrid::make(grid.origin - grid.resolution * pad.cast<double>(), grid.resolution,
                                             grid.size + 2 * pad, grid.planar, grid.plane_z);
  std::fill(padded.blocked.begin(), padded.blocked.end(), std::uint8_t{1});
  for (std::size_t i = 0; i < grid.cellCount(); ++i) padded.blocked[padded.index(grid.cell(i) + pad)] = grid.blocked[i];
  const std::vector<float> clear = clearanceMap(padded);
  const double need = config.sampleClearance() - 1e-6;
  OccupancyGrid eligible = grid;
  for (std::size_t i = 0; i < grid.cellCount(); ++i)
    eligible.blocked[i] = (grid.blocked[i] || clear[padded.index(grid.cell(i) + pad)] < need) ? 1 : 0;
  const GridComponents parts = freeComponents(eligible);
  std::vector<std::size_t> sizes(static_cast<std::size_t>(parts.count), 0);
  for (auto l : parts.label)
    if (l >= 0) ++sizes[static_cast<std::size_t>(l)];
  const auto largest = static_cast<std::int32_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  std::vector<std::size_t> cells;
  for (std::size_t i = 0; i < parts.label.size(); ++i)
    if (parts.label[i] == largest && parts.count > 0) cells.push_back(i);
  if (cells.size() < 2)
    throw InputError(where, fmt::format("fewer than two free cells have a clearance of {} m", config.sampleClearance()));
  auto apart = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return drone ? (a - b).norm() : horizontal(a, b);
  };
  Rng rng{config.seed};
  std::vector<PlanningPair> pairs;
  for (int k = 0; k < config.pairs; ++k) {
    bool found = false;
    for (int attempt = 0; attempt < 10000 && !found; ++attempt) {
      const Eigen::Vector3d a = grid.centre(grid.cell(cells[rng.below(cells.size())]));
      const Eigen::Vector3d b = grid.centre(grid.cell(cells[rng.below(cells.size())]));
      if (apart(a, b) >= config.min_pair_distance && apart(a, b) > 0) {
        pairs.push_back({a, b});
        found = true;
      }
    }
    if (!found)
      throw InputError(where, fmt::format("no two free cells are min_pair_distance = {} m apart",
                                          config.min_pair_distance));
  }
  return pairs;
}

bool collisionFreeOnGroundTruth(const GroundTruthSpace& gt, const std::vector<Eigen::Vector3d>& path) {
  return !path.empty() && pathFree(gt.floor, path);
}

bool collisionFreeInGroundTruthVolume(const GroundTruthSpace& gt, const std::vector<Eigen::Vector3d>& path) {
  return gt.hasVolume() && !path.empty() && pathFree(gt.volume, path);
}

PlanningEvaluation evaluatePlanning(const OctreeGraph& graph, const GroundTruthSpace& gt,
                                    std::span<const Eigen::Vector3f> cloud,
                                    const PlanningProtocolConfig& config) {
  try {
    config.validate();
  } catch (const ConfigError& e) {
    throw InputError(e.what());
  }
  const bool drone = config.planner.agentKind() == AgentKind::Drone;
  PlanningEvaluation out;
  out.config = config;
  const std::vector<PlanningPair> pairs = samplePlanningPairs(gt, config);
  out.pairs = pairs.size();

  struct Rep {
    RepresentationInfo info;
    GridPlanner planner;
  };
  std::vector<Rep> reps;
  {
    GridPlanner p = GridPlanner::fromGraph(graph, config.planner);
    RepresentationInfo info{"octree-graph", graphOccupancyBytes(graph), p.grid().cellCount(),
                            p.grid().bytes(), p.grid().resolution, p.buildSeconds()};
    reps.push_back({info, std::move(p)});
  }
  if (!cloud.empty()) {
    GridPlanner p = GridPlanner::fromCloud(cloud, config.planner, config.dense_voxel);
    RepresentationInfo info{"point-cloud", cloud.size() * (3 * sizeof(float) + 3), p.grid().cellCount(),
                            p.grid().bytes(), p.grid().resolution, p.buildSeconds()};
    reps.push_back({info, std::move(p)});
  }
  for (Rep& rep : reps) {
    out.representations.push_back(rep.info);
    for (SearchAlgorithm algo : {SearchAlgorithm::AStar, SearchAlgorithm::Jps, SearchAlgorithm::MultiRes}) {
      PlanningScore score;
      score.representation = rep.info.name;
      score.algorithm = algorithmName(algo);
      score.success_rate.assign(config.thresholds.size(), 0.0);
      std::set<std::string> reasons;
      double seconds = 0, expanded = 0, length = 0;
      for (const PlanningPair& pair : pairs) {
        const PlanResult r = rep.planner.plan(pair.start, pair.goal, algo);
        ++score.plans;
        seconds += r.seconds;
        score.max_seconds = std::max(score.max_seconds, r.seconds);
        expanded += static_cast<double>(r.nodes_expanded);
        if (!r.success) {
          if (reasons.size() < 8) reasons.insert(r.reason);
          continue;
        }
        ++score.planned;
        length += r.length;
        const bool free = drone ? collisionFreeInGroundTruthVolume(gt, r.waypoints)
                                : collisionFreeOnGroundTruth(gt, r.waypoints);
        if (!free) {
          const auto at = firstBlockedPoint(drone ? gt.volume : gt.floor, r.waypoints);
          if (reasons.size() < 8)
            reasons.insert(at ? fmt::format("the path crosses a ground-truth obstacle at ({:.2f}, {:.2f}, {:.2f})",
                                            at->x(), at->y(), at->z())
                              : std::string("the path has no points"));
          continue;
        }
        ++score.collision_free;
        const double miss = drone ? (r.waypoints.back() - pair.goal).norm() : horizontal(r.waypoints.back(), pair.goal);
        for (std::size_t t = 0; t < config.thresholds.size(); ++t)
          if (miss <= config.thresholds[t] + 1e-9) score.success_rate[t] += 1.0;
      }
      const double n = static_cast<double>(std::max<std::size_t>(score.plans, 1));
      for (double& s : score.success_rate) s /= n;
      score.mean_seconds = seconds / n;
      score.mean_expanded = expanded / n;
      score.mean_length = score.planned ? length / static_cast<double>(score.planned) : 0.0;
      score.failures.assign(reasons.begin(), reasons.end());
      out.scores.push_back(std::move(score));
    }
  }
  return out;
}

nlohmann::json PlanningEvaluation::toJson() const {
  nlohmann::json j;
  j["kind"] = "planning";
  j["pairs"] = pairs;
  j["thresholds"] = config.thresholds;
  j["config"] = og::toJson(config);
  j["representations"] = nlohmann::json::array();
  for (const auto& r : representations)
    j["representations"].push_back({{"name", r.name},
                                     {"storage_bytes", r.storage_bytes},
                                     {"grid_cells", r.grid_cells},
                                     {"grid_bytes", r.grid_bytes},
                                     {"resolution", r.resolution},
                                     {"build_seconds", r.build_seconds}});
  j["scores"] = nlohmann::json::array();
  for (const auto& s : scores)
    j["scores"].push_back({{"representation", s.representation},
                           {"algorithm", s.algorithm},
                           {"plans", s.plans},
                           {"planned", s.planned},
                           {"collision_free", s.collision_free},
                           {"success_rate", s.success_rate},
                           {"mean_seconds", s.mean_seconds},
                           {"max_seconds", s.max_seconds},
                           {"mean_expanded", s.mean_expanded},
                           {"mean_length", s.mean_length},
                           {"failures", s.failures}});
  return j;
}

const PlanningScore* PlanningEvaluation::score(const std::string& representation, const std::string& algorithm) const {
  for (const auto& s : scores)
    if (s.representation == representation && s.algorithm == algorithm) return &s;
  return nullptr;
}

std::string PlanningEvaluation::text() const {
  std::string out = fmt::format("planning protocol: {} start/goal pairs in ground-truth free {}, {} agent radius {} m\n",
                                pairs, config.planner.agentKind() == AgentKind::Drone ? "volume" : "floor",
                                config.planner.agent, config.planner.agent_radius);
  for (const auto& r : representations)
    out += fmt::format("  {:<13} storage {:>12} B   grid {} cells at {} m ({} B), built in {:.3f} s\n", r.name,
                       r.storage_bytes, r.grid_cells, r.resolution, r.grid_bytes, r.build_seconds);
  std::string head = fmt::format("  {:<13} {:<8}", "map", "algo");
  for (double t : config.thresholds) head += fmt::format(" {:>8}", fmt::format("SR@{:g}", t));
  head += fmt::format(" {:>12} {:>10} {:>9}\n", "mean time s", "expanded", "length m");
  out += head;
  for (const auto& s : scores) {
    std::string line = fmt::format("  {:<13} {:<8}", s.representation, s.algorithm);
    for (double v : s.success_rate) line += fmt::format(" {:>7.2f}%", 100.0 * v);
    line += fmt::format(" {:>12.6f} {:>10.0f} {:>9.2f}\n", s.mean_seconds, s.mean_expanded, s.mean_length);
    out += line;
  }
  for (const auto& s : scores) {
    if (s.failures.empty() || s.algorithm != "astar") continue;
    out += fmt::format("  {} failures ({} of {} pairs without a path, {} paths hitting ground-truth obstacles), e.g.:\n",
                       s.representation, s.plans - s.planned, s.plans, s.planned - s.collision_free);
    for (std::size_t i = 0; i < std::min<std::size_t>(3, s.failures.size()); ++i) out += "    " + s.failures[i] + "\n";
  }
  return out;
}

}  // namespace og
