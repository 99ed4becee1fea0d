#pragma once
// The Octree-Graph (docs/algorithm.md §5): object nodes with semantics and an adaptive octree,
// edges with distances and relation words.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "og/core/config.hpp"
#include "og/graph/floor_layer.hpp"
#include "og/graph/volume_layer.hpp"
#include "og/graph/relations.hpp"
#include "og/octree/octree.hpp"

namespace og {

/// One object node.
struct GraphNode {
  std::uint32_t id = 0;  ///< the instance id (unique in the graph)
  std::string label;
  float confidence = 0;
  std::string caption;
  std::vector<float> visual_feature;   ///< graph-wide dimension (may be 0)
  std::vector<float> caption_feature;  ///< graph-wide dimension (may be 0)
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();  ///< centre of bbox
  Box3f bbox;                                        ///< tight box of the points
  Octree octree;
  std::uint32_t vertex_count = 0;  ///< points the node was built from
};

/// One edge between nodes i < j (indices into OctreeGraph::nodes).
struct GraphEdge {
  std::uint32_t i = 0, j = 0;
  float distance = 0;                                ///< |c_j − c_i|
  Eigen::Vector3f vector = Eigen::Vector3f::Zero();  ///< c_j − c_i
  float surface_distance = 0;                        ///< closest octree-leaf distance
  RelationSet relation;                              ///< "node i <words> node j"
  /// The relations seen from `from` (i or j) towards the other node.
  RelationSet relationFrom(std::uint32_t from) const {
    return from == i ? relation : relation.inverse();
  }
  std::uint32_t other(std::uint32_t from) const { return from == i ? j : i; }
};

/// Nodes, edges (sorted by (i, j), unique) and free-form metadata (JSON text).
struct OctreeGraph {
  std::vector<GraphNode> nodes;
  std::vector<GraphEdge> edges;
  std::string metadata;  ///< e.g. {"graph_config": ...}; stored in the .ogx file
  /// What the scan saw of its floor (ground planning); absent for graphs not built from a scan
  /// and for .ogx files of format version 1.
  std::optional<FloorLayer> floor_layer;
  /// Voxels where the scan saw surfaces (flying agents); absent for graphs not built from a
  /// scan and for .ogx files of format version 1 and 2.
  std::optional<VolumeLayer> volume_layer;

  /// Union of the node boxes (empty box when there are no nodes).
  Box3f bounds() const;
  std::size_t visualDim() const { return nodes.empty() ? 0 : nodes[0].visual_feature.size(); }
  std::size_t captionDim() const { return nodes.empty() ? 0 : nodes[0].caption_feature.size(); }
  /// Index of the node with this id.
  std::optional<std::uint32_t> findNode(std::uint32_t id) const;
  /// The edge between two node indices (either order); nullptr when absent.
  const GraphEdge* findEdge(std::uint32_t a, std::uint32_t b) const;
  /// Indices of the edges touching a node.
  std::vector<std::uint32_t> edgesOf(std::uint32_t node) const;

  /// Writes the .ogx file (ogx.hpp), float16 features.
  void save(const std::filesystem::path& file) const;
  /// Reads an .ogx file; InputError naming the file when it is not a valid one.
  static OctreeGraph load(const std::filesystem::path& file);
};

/// How the graph is built.
struct GraphConfig {
  OctreeConfig octree;
  RelationConfig relations;
  int complete_max_nodes = 64;  ///< complete graph up to this many nodes
  int k_nearest = 8;            ///< beyond it: k nearest centres + support/containment pairs

  template <class V>
  void fields(V& v) {
    v("octree", octree);
    v("relations", relations);
    v("complete_max_nodes", complete_max_nodes);
    v("k_nearest", k_nearest);
  }
  void validate() const {
    octree.validate();
    relations.validate();
    configCheck(complete_max_nodes >= 0, "complete_max_nodes must be >= 0");
    configCheck(k_nearest >= 1, "k_nearest must be >= 1");
  }
};

/// What one node is built from (the instance map's adapter fills these).
struct NodeInput {
  std::optional<std::uint32_t> id;  ///< default: position in the input
  std::string label;
  float confidence = 0;
  std::string caption;
  std::vector<float> visual_feature;
  std::vector<float> caption_feature;
  std::vector<Eigen::Vector3f> points;  ///< the object's points (world frame, metres)
};

/// Builds octrees, centres, boxes and edges. Nodes keep the input order. Throws
/// std::invalid_argument for empty or non-finite points, non-finite features, feature
/// dimensions that differ between nodes, duplicate ids or an invalid config.
OctreeGraph buildOctreeGraph(std::vector<NodeInput> inputs, const GraphConfig& config = {});

/// The edge between nodes a < b of a graph whose nodes are final (distance, vector, surface
/// distance, relations).
GraphEdge makeEdge(const OctreeGraph& graph, std::uint32_t a, std::uint32_t b,
                   const RelationConfig& config);

}  // namespace og
