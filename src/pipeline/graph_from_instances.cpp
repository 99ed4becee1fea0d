#include "og/pipeline/graph_from_instances.hpp"

#include "og/core/error.hpp"
#include "og/core/feature_matrix.hpp"

namespace og {

std::vector<NodeInput> nodeInputsFromInstances(const InstanceMap& map, const PointCloud& scene) {
  if (map.vertex_count != scene.size())
    throw InputError("instance map has " + std::to_string(map.vertex_count) +
                     " vertices but the scene cloud has " + std::to_string(scene.size()));
  std::vector<NodeInput> inputs;
  inputs.reserve(map.instances.size());
  for (std::size_t k = 0; k < map.instances.size(); ++k) {
    const MapInstance& inst = map.instances[k];
    NodeInput in;
    in.id = static_cast<std::uint32_t>(k + 1);
    in.label = inst.label_name;
    in.confidence = inst.confidence;
    in.caption = inst.caption;
    in.visual_feature = inst.feature;
    normalize(in.visual_feature);
    in.caption_feature = inst.caption_feature;
    normalize(in.caption_feature);
    in.points.reserve(inst.vertices.size());
    for (VertexId v : inst.vertices) {
      if (v >= scene.size())
        throw InputError("instance " + std::to_string(k) + " refers to vertex " +
                         std::to_string(v) + " beyond the scene cloud");
      in.points.push_back(scene.positions[v]);
    }
    inputs.push_back(std::move(in));
  }
  return inputs;
}

OctreeGraph buildOctreeGraph(const InstanceMap& map, const PointCloud& scene,
                             const GraphConfig& config) {
  return buildOctreeGraph(nodeInputsFromInstances(map, scene), config);
}

}  // namespace og
