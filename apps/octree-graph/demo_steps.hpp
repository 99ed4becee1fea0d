#pragma once
// The demo's query and planning steps on a built Octree-Graph.
#include <filesystem>

#include "og/graph/octree_graph.hpp"

namespace og::cli {

/// 4. Text queries with their answers; 5. a path from `start` to a queried object (written as a
/// PLY polyline beside the .ogx).
void demoQueriesAndPath(const OctreeGraph& graph, const std::filesystem::path& ogx,
                        const std::filesystem::path& data_dir, const Eigen::Vector3d& start);

}  // namespace og::cli
