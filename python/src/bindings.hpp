#pragma once
// What the binding files share: JSON ⇄ Python, NumPy views and copies, the graph handle.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "og/graph/octree_graph.hpp"
#include "og/graph/scene_occupancy.hpp"

namespace og::python {

namespace py = pybind11;

/// A Python value (dict, list, str, number, bool, None) as JSON, through Python's json module.
nlohmann::json toJson(const py::handle& value);
/// JSON as the Python value json.loads gives.
py::object fromJson(const nlohmann::json& value);

/// An (n, 3) float array of points as read-only rows, checked: a ValueError-derived InputError
/// names `what` when the shape is not (n, 3) or (3,).
py::array_t<float, py::array::c_style | py::array::forcecast> pointsArray(const py::handle& points,
                                                                        const char* what);

/// A copy of `data` as a new NumPy array of `shape`.
template <class T>
py::array_t<T> copyArray(const T* data, std::vector<py::ssize_t> shape) {
  py::array_t<T> a(shape);
  std::size_t n = 1;
  for (py::ssize_t s : shape) n *= static_cast<std::size_t>(s);
  std::copy(data, data + n, a.mutable_data());
  return a;
}

/// A graph, read-only, with the occupancy index built on first use (shared by the arrays and
/// scenes made from it, so they keep it alive). `owner` holds the graph: a loaded one, or the
/// graph inside a build (no copy).
struct GraphHandle {
  explicit GraphHandle(std::shared_ptr<const OctreeGraph> g) : owner(std::move(g)), graph(*owner) {}
  std::shared_ptr<const OctreeGraph> owner;
  const OctreeGraph& graph;
  const SceneOccupancy& occupancy() const {
    std::call_once(once_, [this] { occupancy_ = std::make_unique<SceneOccupancy>(graph); });
    return *occupancy_;
  }

 private:
  mutable std::once_flag once_;
  mutable std::unique_ptr<SceneOccupancy> occupancy_;
};

void bindGraph(py::module_& m);
void bindScene(py::module_& m);
void bindBuild(py::module_& m);
void bindDataset(py::module_& m);
void bindEval(py::module_& m);

}  // namespace og::python
