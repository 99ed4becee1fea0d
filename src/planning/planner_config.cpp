#include "og/planning/planner_config.hpp"

#include <cmath>

namespace og {

void PlannerConfig::validate() const {
  configCheck(agent == "ground" || agent == "drone", "planner.agent must be \"ground\" or \"drone\"");
  configCheck(searchAlgorithmNamed(algorithm).has_value(), std::string("planner.algorithm must be ") + kAlgorithmNames);
  configCheck(std::isfinite(resolution) && resolution >= 0.005 && resolution <= 2.0,
              "planner.resolution must be in [0.005, 2] m");
  configCheck(std::isfinite(agent_radius) && agent_radius >= 0 && agent_radius <= 5.0,
              "planner.agent_radius must be in [0, 5] m");
  configCheck(std::isfinite(min_height) && std::isfinite(max_height) && min_height >= 0 &&
                  max_height > min_height,
              "planner heights must satisfy 0 <= min_height < max_height");
  configCheck(std::isfinite(margin) && margin >= 0 && margin <= 10.0,
              "planner.margin must be in [0, 10] m");
  configCheck(std::isfinite(snap_limit) && snap_limit >= 0 && snap_limit <= 10.0,
              "planner.snap_limit must be in [0, 10] m");
  configCheck(!floor_z || std::isfinite(*floor_z), "planner.floor_z must be finite");
  configCheck(std::isfinite(cloud_floor_tolerance) && cloud_floor_tolerance >= 0,
              "planner.cloud_floor_tolerance must be >= 0");
  configCheck(max_cells >= 1, "planner.max_cells must be >= 1");
  configCheck(unknown_floor == "enclosed" || unknown_floor == "blocked" || unknown_floor == "free",
              "planner.unknown_floor must be \"enclosed\", \"blocked\" or \"free\"");
  configCheck(unknown_volume == "blocked" || unknown_volume == "free",
              "planner.unknown_volume must be \"blocked\" or \"free\"");
}

const char* const kAlgorithmNames = "\"astar\", \"jps\" or \"multires\"";

SearchAlgorithm PlannerConfig::searchAlgorithm() const {
  return searchAlgorithmNamed(algorithm).value_or(SearchAlgorithm::AStar);
}

std::optional<SearchAlgorithm> searchAlgorithmNamed(const std::string& name) {
  if (name == "astar") return SearchAlgorithm::AStar;
  if (name == "jps") return SearchAlgorithm::Jps;
  if (name == "multires") return SearchAlgorithm::MultiRes;
  return std::nullopt;
}

std::string algorithmName(SearchAlgorithm algorithm) {
  switch (algorithm) {
    case SearchAlgorithm::Jps: return "jps";
    case SearchAlgorithm::MultiRes: return "multires";
    case SearchAlgorithm::AStar: break;
  }
  return "astar";
}

}  // namespace og
