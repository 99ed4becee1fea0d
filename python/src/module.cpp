// The extension module `octree_graph._octree_graph` (python/octree_graph/__init__.py re-exports it).
#include "bindings.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"

namespace og::python {

nlohmann::json toJson(const py::handle& value) {
  const py::module_ json = py::module_::import("json");
  // Dataclasses (at any depth) as the dicts of their fields; anything else json cannot
  // serialise is a named error.
  const py::module_ dataclasses = py::module_::import("dataclasses");
  const py::cpp_function as_dict([dataclasses](const py::object& o) -> py::object {
    if (dataclasses.attr("is_dataclass")(o).cast<bool>() && !py::isinstance<py::type>(o))
      return dataclasses.attr("asdict")(o);
    throw InputError("settings must be dicts, lists, numbers, strings, booleans, None or "
                     "dataclasses (got " + py::str(py::type::of(o).attr("__name__")).cast<std::string>() + ")");
  });
  return nlohmann::json::parse(json.attr("dumps")(value, py::arg("default") = as_dict).cast<std::string>());
}

py::object fromJson(const nlohmann::json& value) {
  const py::module_ json = py::module_::import("json");
  return json.attr("loads")(value.dump());
}

py::array_t<float, py::array::c_style | py::array::forcecast> pointsArray(const py::handle& points,
                                                                        const char* what) {
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(points);
  if (!a) throw InputError(std::string(what) + " must be an array of points (n, 3)");
  if (a.ndim() == 1 && a.shape(0) == 3) a = a.reshape({py::ssize_t{1}, py::ssize_t{3}});
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(std::string(what) + " must have shape (n, 3), got " +
                     std::string(py::str(py::tuple(py::cast(std::vector<py::ssize_t>(
                         a.shape(), a.shape() + a.ndim()))))));
  return a;
}

}  // namespace og::python

PYBIND11_MODULE(_octree_graph, m) {
  namespace py = pybind11;
  m.doc() = "Open-vocabulary Octree-Graph: build 3D scene graphs from posed RGB-D scans, query "
            "them with text and plan paths on them (docs/python.md).";
  // Bad input: the message the command line prints after "error: ", as a ValueError.
  static py::exception<og::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const og::InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const og::ConfigError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    }
  });
  og::python::bindGraph(m);
  og::python::bindScene(m);
  og::python::bindBuild(m);
  og::python::bindDataset(m);
  og::python::bindEval(m);
#ifdef OG_VERSION
  m.attr("__version__") = OG_VERSION;
#endif
}
