// octree_graph.OctreeGraph (nodes as NumPy arrays, occupancy over point arrays) and
// octree_graph.InstanceMap.
#include <limits>

#include "bindings.hpp"
#include "og/core/error.hpp"
#include "og/graph/ogx.hpp"
#include "og/mapping/instance_map.hpp"
#include "og/mapping/instance_map_file.hpp"

namespace og::python {
namespace {

using Graph = std::shared_ptr<GraphHandle>;

py::array_t<float> nodeFeatures(const OctreeGraph& g, bool caption) {
  const std::size_t n = g.nodes.size(), d = caption ? g.captionDim() : g.visualDim();
  py::array_t<float> a({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(d)});
  float* out = a.mutable_data();
  for (const GraphNode& node : g.nodes) {
    const std::vector<float>& f = caption ? node.caption_feature : node.visual_feature;
    out = std::copy(f.begin(), f.end(), out);
  }
  return a;
}

/// f(point) for every row of `points`, without the GIL.
template <class T, class F>
py::array_t<T> perPoint(const py::handle& points, const char* what, F&& f) {
  const auto p = pointsArray(points, what);
  const auto n = p.shape(0);
  py::array_t<T> out(n);
  const float* in = p.data();
  T* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) o[i] = f(Eigen::Vector3f(in[3 * i], in[3 * i + 1], in[3 * i + 2]));
  }
  return out;
}

/// Squared distance from p to a box (0 inside).
float boxDistance2(const Box3f& b, const Eigen::Vector3f& p) {
  return (b.min() - p).cwiseMax(p - b.max()).cwiseMax(0.0f).squaredNorm();
}

}  // namespace

void bindGraph(py::module_& m) {
  py::class_<GraphHandle, Graph>(m, "OctreeGraph",
                                 "An Octree-Graph: one node per object (label, features, box, "
                                 "adaptive octree) and spatial-relation edges (docs/octree-graph.md).")
      .def_static(
          "load",
          [](const std::filesystem::path& file) {
            auto h = std::make_shared<GraphHandle>(std::make_shared<const OctreeGraph>(loadOgx(file)));
            return h;
          },
          py::arg("path"), "Reads an .ogx file; InputError naming the file when it is not one.")
      .def("save", [](const GraphHandle& h, const std::filesystem::path& file) { saveOgx(h.graph, file); },
           py::arg("path"), "Writes the .ogx file (float16 features).")
      .def("__len__", [](const GraphHandle& h) { return h.graph.nodes.size(); })
      .def("__repr__", [](const GraphHandle& h) {
        return "<OctreeGraph " + std::to_string(h.graph.nodes.size()) + " nodes, " +
               std::to_string(h.graph.edges.size()) + " edges>";
      })
      .def_property_readonly("ids", [](const GraphHandle& h) {
        py::array_t<std::uint32_t> a(static_cast<py::ssize_t>(h.graph.nodes.size()));
        for (std::size_t i = 0; i < h.graph.nodes.size(); ++i) a.mutable_data()[i] = h.graph.nodes[i].id;
        return a;
      }, "(n,) uint32: node ids (the instance ids, 1-based)")
      .def_property_readonly("labels", [](const GraphHandle& h) {
        std::vector<std::string> l;
        for (const GraphNode& n : h.graph.nodes) l.push_back(n.label);
        return l;
      }, "list[str]: node labels")
      .def_property_readonly("captions", [](const GraphHandle& h) {
        std::vector<std::string> l;
        for (const GraphNode& n : h.graph.nodes) l.push_back(n.caption);
        return l;
      })
      .def_property_readonly("confidences", [](const GraphHandle& h) {
        py::array_t<float> a(static_cast<py::ssize_t>(h.graph.nodes.size()));
        for (std::size_t i = 0; i < h.graph.nodes.size(); ++i) a.mutable_data()[i] = h.graph.nodes[i].confidence;
        return a;
      })
      .def_property_readonly("centres", [](const GraphHandle& h) {
        py::array_t<float> a({static_cast<py::ssize_t>(h.graph.nodes.size()), py::ssize_t{3}});
        for (std::size_t i = 0; i < h.graph.nodes.size(); ++i)
          for (int k = 0; k < 3; ++k) a.mutable_data()[3 * i + k] = h.graph.nodes[i].centre[k];
        return a;
      }, "(n, 3) float32: box centres (metres)")
      .def_property_readonly("boxes", [](const GraphHandle& h) {
        py::array_t<float> a({static_cast<py::ssize_t>(h.graph.nodes.size()), py::ssize_t{2}, py::ssize_t{3}});
        for (std::size_t i = 0; i < h.graph.nodes.size(); ++i)
          for (int k = 0; k < 3; ++k) {
            a.mutable_data()[6 * i + k] = h.graph.nodes[i].bbox.min()[k];
            a.mutable_data()[6 * i + 3 + k] = h.graph.nodes[i].bbox.max()[k];
          }
        return a;
      }, "(n, 2, 3) float32: [min, max] corners of each node's box")
      .def_property_readonly("vertex_counts", [](const GraphHandle& h) {
        py::array_t<std::uint32_t> a(static_cast<py::ssize_t>(h.graph.nodes.size()));
        for (std::size_t i = 0; i < h.graph.nodes.size(); ++i) a.mutable_data()[i] = h.graph.nodes[i].vertex_count;
        return a;
      })
      .def_property_readonly("features", [](const GraphHandle& h) { return nodeFeatures(h.graph, false); },
                             "(n, d) float32: visual (IFA) features, unit length")
      .def_property_readonly("caption_features", [](const GraphHandle& h) { return nodeFeatures(h.graph, true); })
      .def_property_readonly("edges", [](const GraphHandle& h) {
        py::array_t<std::uint32_t> a({static_cast<py::ssize_t>(h.graph.edges.size()), py::ssize_t{2}});
        for (std::size_t e = 0; e < h.graph.edges.size(); ++e) {
          a.mutable_data()[2 * e] = h.graph.edges[e].i;
          a.mutable_data()[2 * e + 1] = h.graph.edges[e].j;
        }
        return a;
      }, "(e, 2) uint32: node indices i < j of each edge")
      .def_property_readonly("edge_relations", [](const GraphHandle& h) {
        std::vector<std::vector<std::string>> r;
        for (const GraphEdge& e : h.graph.edges) r.push_back(e.relation.words());
        return r;
      }, "list[list[str]]: per edge, the relations 'node i <word> node j'")
      .def_property_readonly("edge_distances", [](const GraphHandle& h) {
        py::array_t<float> a(static_cast<py::ssize_t>(h.graph.edges.size()));
        for (std::size_t e = 0; e < h.graph.edges.size(); ++e) a.mutable_data()[e] = h.graph.edges[e].distance;
        return a;
      })
      .def_property_readonly("metadata", [](const GraphHandle& h) {
        return h.graph.metadata.empty() ? py::object(py::dict()) : fromJson(nlohmann::json::parse(h.graph.metadata));
      }, "dict: what built the graph (scene, text encoder, vocabulary, config)")
      .def("find_node", [](const GraphHandle& h, std::uint32_t id) -> std::optional<std::uint32_t> {
        return h.graph.findNode(id);
      }, py::arg("id"), "The index of the node with this id, or None.")
      .def("occupied", [](const GraphHandle& h, const py::handle& points) {
        const SceneOccupancy& occ = h.occupancy();
        return perPoint<bool>(points, "points", [&](const Eigen::Vector3f& p) { return occ.occupied(p); });
      }, py::arg("points"), "(n,) bool: whether each point (n, 3) lies in an occupied octree leaf of some node.")
      .def("node_at", [](const GraphHandle& h, const py::handle& points) {
        const SceneOccupancy& occ = h.occupancy();
        return perPoint<std::int32_t>(points, "points", [&](const Eigen::Vector3f& p) {
          const auto n = occ.nodeAt(p);
          return n ? static_cast<std::int32_t>(*n) : -1;
        });
      }, py::arg("points"), "(n,) int32: the lowest node index whose octree holds each point, -1 for none.")
      .def("nearest_node", [](const GraphHandle& h, const py::handle& points) {
        const OctreeGraph& g = h.graph;
        return perPoint<std::int32_t>(points, "points", [&](const Eigen::Vector3f& p) {
          std::int32_t best = -1;
          float best_d = std::numeric_limits<float>::infinity();
          for (std::size_t i = 0; i < g.nodes.size(); ++i)
            if (const float d = boxDistance2(g.nodes[i].bbox, p); d < best_d) {
              best_d = d;
              best = static_cast<std::int32_t>(i);
            }
          return best;
        });
      }, py::arg("points"), "(n,) int32: the index of the node whose box is nearest to each point (-1: no nodes).")
      .def("raycast", [](const GraphHandle& h, const py::handle& origins, const py::handle& directions,
                         float max_distance) {
        const auto o = pointsArray(origins, "origins");
        const auto d = pointsArray(directions, "directions");
        if (o.shape(0) != d.shape(0)) throw InputError("origins and directions must have the same number of rows");
        const auto n = o.shape(0);
        py::array_t<float> t(n);
        py::array_t<std::int32_t> node(n);
        {
          py::gil_scoped_release release;
          for (py::ssize_t i = 0; i < n; ++i) {
            const Eigen::Vector3f a(o.data()[3 * i], o.data()[3 * i + 1], o.data()[3 * i + 2]);
            const Eigen::Vector3f dir(d.data()[3 * i], d.data()[3 * i + 1], d.data()[3 * i + 2]);
            float best = std::numeric_limits<float>::infinity();
            std::int32_t hit = -1;
            for (std::size_t k = 0; k < h.graph.nodes.size(); ++k)
              if (const auto r = h.graph.nodes[k].octree.raycast(a, dir, std::min(best, max_distance)); r && *r < best) {
                best = *r;
                hit = static_cast<std::int32_t>(k);
              }
            t.mutable_data()[i] = best;
            node.mutable_data()[i] = hit;
          }
        }
        return py::make_tuple(t, node);
      }, py::arg("origins"), py::arg("directions"), py::arg("max_distance") = std::numeric_limits<float>::infinity(),
         "(distances (n,) float32, nodes (n,) int32): the first occupied leaf along each ray; inf and -1 when none.");

  py::class_<InstanceMap, std::shared_ptr<InstanceMap>>(
      m, "InstanceMap", "3D object instances over the scene cloud's vertices (docs/mapping.md).")
      .def_static("load", [](const std::filesystem::path& f) { return std::make_shared<InstanceMap>(loadInstanceMap(f)); },
                  py::arg("path"), "Reads instances.npz.")
      .def("save", [](const InstanceMap& map, const std::filesystem::path& f) { saveInstanceMap(map, f); }, py::arg("path"))
      .def("__len__", [](const InstanceMap& map) { return map.instances.size(); })
      .def("__repr__", [](const InstanceMap& map) {
        return "<InstanceMap " + std::to_string(map.instances.size()) + " instances over " +
               std::to_string(map.vertex_count) + " vertices>";
      })
      .def_readonly("vertex_count", &InstanceMap::vertex_count)
      .def_property_readonly("labels", [](const InstanceMap& map) {
        std::vector<std::string> l;
        for (const MapInstance& i : map.instances) l.push_back(i.label_name);
        return l;
      })
      .def("vertices", [](const py::object& self, std::size_t i) {
        const auto& map = self.cast<const InstanceMap&>();
        if (i >= map.instances.size()) throw py::index_error("no instance " + std::to_string(i));
        const VertexSet& v = map.instances[i].vertices;
        // A read-only view into the map; the array keeps the map alive.
        py::array_t<std::uint32_t> a({static_cast<py::ssize_t>(v.size())}, {sizeof(std::uint32_t)},
                                     v.ids().data(), self);
        py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
        return a;
      }, py::arg("index"), "(k,) uint32, a read-only view: the sorted scene vertices of instance `index`.")
      .def_property_readonly("features", [](const InstanceMap& map) {
        const std::size_t n = map.instances.size(), d = n ? map.instances[0].feature.size() : 0;
        py::array_t<float> a({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(d)});
        for (std::size_t i = 0; i < n; ++i) std::copy_n(map.instances[i].feature.data(), d, a.mutable_data() + i * d);
        return a;
      }, "(n, d) float32: IFA features (not normalised)");
}

}  // namespace og::python
