#pragma once
// The planning success-rate protocol (docs/algorithm.md §7, HOV-SG): random start/goal pairs in
// ground-truth free space, success when the path ends near the goal without crossing
// ground-truth obstacles; plus time, expansions and storage of each representation.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "og/core/config.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/planning/occupancy_grid.hpp"
#include "og/planning/planner_config.hpp"

namespace og {

/// Ground truth of a scan folder (docs/synth.md): `gt/free_space.json` as a planar grid whose
/// blocked cells are those not marked free floor, and `gt/free_volume.json` (when the scan has
/// one) as a 3D grid whose blocked voxels are those not free: the drone's ground truth.
struct GroundTruthSpace {
  std::filesystem::path source;
  OccupancyGrid floor;
  std::filesystem::path volume_source;
  OccupancyGrid volume;  ///< empty (no cells) when the scan has no free volume

  bool hasVolume() const noexcept { return volume.cellCount() > 0; }
};

/// Reads SCAN/gt/free_space.json and, when present, SCAN/gt/free_volume.json. Throws InputError
/// naming the file when one is missing or malformed (missing keys, cell count ≠ width·height,
/// values other than 0/1, runs not adding up to the voxel count, bad resolution).
GroundTruthSpace loadGroundTruthSpace(const std::filesystem::path& scan_dir);
/// The same from a free-space JSON object; `where` names it in errors.
GroundTruthSpace groundTruthSpaceFromJson(const nlohmann::json& j, const std::string& where);
/// A free volume (`{"origin": [x,y,z], "resolution", "size": [nx,ny,nz], "runs": […]}`, runs of
/// blocked and free voxels alternating, blocked first) as a 3D grid; `where` names it in errors.
OccupancyGrid freeVolumeFromJson(const nlohmann::json& j, const std::string& where);

/// The Octree-Graph of a scan's ground-truth instances (an oracle map): one node per annotated
/// instance with its scene-cloud vertices, labelled with its most frequent class. Opens the scan
/// with openDataset; InputError when it has no ground truth.
OctreeGraph groundTruthGraph(const std::filesystem::path& scan_dir, const GraphConfig& config = {});

/// Protocol settings.
struct PlanningProtocolConfig {
  int pairs = 100;
  std::uint64_t seed = 1;
  std::vector<double> thresholds = {1.0, 0.5, 0.25};  ///< s: end within s of the goal, metres
  double min_pair_distance = 1.0;  ///< start and goal at least this far apart, metres
  /// Pairs are drawn from free cells with at least this ground-truth clearance (metres) in the
  /// largest connected free part; negative = planner.agent_radius.
  double sample_clearance = -1.0;
  double dense_voxel = 0.02;  ///< cell size of the point-cloud baseline, metres
  PlannerConfig planner;

  double sampleClearance() const { return sample_clearance < 0 ? planner.agent_radius : sample_clearance; }
  template <class V>
  void fields(V& v) {
    v("pairs", pairs);
    v("seed", seed);
    v("thresholds", thresholds);
    v("min_pair_distance", min_pair_distance);
    v("sample_clearance", sample_clearance);
    v("dense_voxel", dense_voxel);
    v("planner", planner);
  }
  void validate() const;
};

/// One start/goal pair (world, z = ground-truth floor).
struct PlanningPair {
  Eigen::Vector3d start, goal;
};

/// Pairs uniformly over the eligible ground-truth cells (cell centres) of the agent's ground
/// truth (the floor grid, or the free volume for a drone), seeded (same pairs on every
/// platform). Distances are horizontal for the ground agent, 3D for the drone. Throws
/// InputError when fewer than two cells are eligible or a drone's scan has no free volume.
std::vector<PlanningPair> samplePlanningPairs(const GroundTruthSpace& gt,
                                              const PlanningProtocolConfig& config);

/// True when the polyline (projected on the floor) passes only through ground-truth free cells.
bool collisionFreeOnGroundTruth(const GroundTruthSpace& gt, const std::vector<Eigen::Vector3d>& path);
/// True when the polyline passes only through free voxels of the ground-truth volume.
bool collisionFreeInGroundTruthVolume(const GroundTruthSpace& gt, const std::vector<Eigen::Vector3d>& path);

/// Results of one algorithm on one representation.
struct PlanningScore {
  std::string representation;  ///< "octree-graph" or "point-cloud"
  std::string algorithm;       ///< "astar", "jps" or "multires"
  std::size_t plans = 0, planned = 0;  ///< attempted / returned a path
  std::size_t collision_free = 0;      ///< returned paths free on the ground truth
  std::vector<double> success_rate;    ///< per threshold, fraction of all pairs
  double mean_seconds = 0.0, max_seconds = 0.0;
  double mean_expanded = 0.0;
  double mean_length = 0.0;  ///< over returned paths, metres
  std::vector<std::string> failures;  ///< distinct failure reasons (first few)
};

/// Size and build time of one representation.
struct RepresentationInfo {
  std::string name;
  std::size_t storage_bytes = 0;  ///< the map itself: octrees, or points (xyz float + rgb)
  std::size_t grid_cells = 0, grid_bytes = 0;
  double resolution = 0.0;
  double build_seconds = 0.0;  ///< building the planning grid from the map
};

struct PlanningEvaluation {
  PlanningProtocolConfig config;
  std::size_t pairs = 0;
  std::vector<RepresentationInfo> representations;
  std::vector<PlanningScore> scores;  ///< per representation, per algorithm

  /// The score of one representation ("octree-graph", "point-cloud") and algorithm; null if none.
  const PlanningScore* score(const std::string& representation, const std::string& algorithm) const;
  nlohmann::json toJson() const;
  /// A readable table.
  std::string text() const;
};

/// Runs the protocol with A*, JPS and multi-resolution A* on the Octree-Graph grid and, when `cloud` is non-empty, on
/// the dense point-cloud grid: a ground agent on the floor grid, a drone in the free volume.
/// Throws InputError for a drone when the scan has no free volume, or too few free cells.
PlanningEvaluation evaluatePlanning(const OctreeGraph& graph, const GroundTruthSpace& gt,
                                    std::span<const Eigen::Vector3f> cloud,
                                    const PlanningProtocolConfig& config);

}  // namespace og
