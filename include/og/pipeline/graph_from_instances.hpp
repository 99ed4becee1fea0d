#pragma once
// The Octree-Graph of an instance map: one node per instance, built from its scene vertices.
// In the pipeline stage, where mapping meets the graph, so that the graph (and planning, the
// query engine and the server above it) does not depend on mapping.
#include "og/core/point_cloud.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/mapping/instance_map.hpp"

namespace og {

/// Node inputs for every instance of `map`: points = the instance's scene vertices, label and
/// confidence from labelling, features from IFA (unit length), id = 1 + instance index.
/// Throws InputError when the map does not fit the scene (vertex count or indices).
std::vector<NodeInput> nodeInputsFromInstances(const InstanceMap& map, const PointCloud& scene);

/// buildOctreeGraph over nodeInputsFromInstances.
OctreeGraph buildOctreeGraph(const InstanceMap& map, const PointCloud& scene,
                             const GraphConfig& config = {});

}  // namespace og
