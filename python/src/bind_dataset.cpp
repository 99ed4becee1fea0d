// octree_graph.open_dataset (a scan folder's frames as arrays) and read_perception (one frame's
// masks and features from a perception folder).
#include "bindings.hpp"
#include "og/core/error.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/perception_directory.hpp"

namespace og::python {

void bindDataset(py::module_& m) {
  py::class_<Dataset, std::shared_ptr<Dataset>>(m, "Dataset", "A posed RGB-D scan folder (any layout `octree-graph info` reads).")
      .def_property_readonly("format", &Dataset::format)
      .def_property_readonly("path", [](const Dataset& d) { return d.path(); })
      .def("__len__", &Dataset::frameCount)
      .def("__repr__", [](const Dataset& d) {
        return "<Dataset " + d.format() + " " + d.path().string() + ": " + std::to_string(d.frameCount()) + " frames>";
      })
      .def_property_readonly("intrinsics", [](const Dataset& d) {
        const Eigen::Matrix3d k = d.intrinsics().matrix();
        const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> r = k;
        return copyArray<double>(r.data(), {3, 3});
      }, "(3, 3) float64: K at the frames' size")
      .def_property_readonly("poses", [](const Dataset& d) {
        py::array_t<double> a({static_cast<py::ssize_t>(d.frameCount()), py::ssize_t{4}, py::ssize_t{4}});
        for (std::size_t i = 0; i < d.frameCount(); ++i) {
          const Eigen::Matrix<double, 4, 4, Eigen::RowMajor> r = d.pose(i).matrix;
          std::copy_n(r.data(), 16, a.mutable_data() + 16 * i);
        }
        return a;
      }, "(F, 4, 4) float64: camera-to-world poses")
      .def("frame_id", [](const Dataset& d, std::size_t i) {
        if (i >= d.frameCount()) throw py::index_error("no frame " + std::to_string(i));
        return d.frame(i, FrameParts{false, false}).id;
      }, py::arg("index"))
      .def("depth", [](const Dataset& d, std::size_t i) {
        if (i >= d.frameCount()) throw py::index_error("no frame " + std::to_string(i));
        const Frame f = d.frame(i, FrameParts::depthOnly());
        return copyArray<float>(f.depth.pixels().data(), {f.depth.height(), f.depth.width()});
      }, py::arg("index"), "(H, W) float32: depth in metres (0 = none)")
      .def("color", [](const Dataset& d, std::size_t i) {
        if (i >= d.frameCount()) throw py::index_error("no frame " + std::to_string(i));
        const Frame f = d.frame(i, FrameParts{false, true});
        return copyArray<std::uint8_t>(reinterpret_cast<const std::uint8_t*>(f.color.pixels().data()),
                                       {f.color.height(), f.color.width(), 3});
      }, py::arg("index"), "(H, W, 3) uint8: the colour image at the depth's size")
      .def_property_readonly("points", [](const Dataset& d) {
        const PointCloud* cloud = nullptr;
        {
          py::gil_scoped_release release;
          cloud = &d.sceneCloud();
        }
        return copyArray<float>(cloud->positions.empty() ? nullptr : cloud->positions[0].data(),
                                {static_cast<py::ssize_t>(cloud->size()), 3});
      }, "(N, 3) float32: the scene cloud (the dataset's, or fused from depth)");

  m.def("open_dataset", [](const std::filesystem::path& folder, int stride) {
    DatasetOptions options;
    options.stride = stride;
    return std::shared_ptr<Dataset>(openDataset(folder, options));
  }, py::arg("folder"), py::kw_only(), py::arg("stride") = 1, "Opens a scan folder (ScanNet, Replica, TUM, Redwood, HM3D, manifest).");

  m.def("read_perception", [](const std::filesystem::path& folder, const std::string& frame_id) {
    PerceptionDirectory dir(folder);
    Frame f;
    f.id = frame_id;
    const FrameDetections d = dir.detect(f);
    const py::ssize_t M = static_cast<py::ssize_t>(d.masks.size());
    const py::ssize_t H = M ? d.masks[0].height() : 0, W = M ? d.masks[0].width() : 0;
    py::array_t<bool> masks({M, H, W});
    for (py::ssize_t i = 0; i < M; ++i)
      for (py::ssize_t p = 0; p < H * W; ++p) masks.mutable_data()[i * H * W + p] = d.masks[static_cast<std::size_t>(i)].pixels()[static_cast<std::size_t>(p)] != 0;
    const auto D = static_cast<py::ssize_t>(d.features.dim());
    py::array_t<float> features({M, D});
    if (M) std::copy_n(d.features.row(0).data(), M * D, features.mutable_data());
    return py::make_tuple(masks, features, copyArray<float>(d.scores.data(), {M}));
  }, py::arg("folder"), py::arg("frame_id"),
     "(masks (M, H, W) bool, features (M, D) float32, scores (M,) float32) of one frame of a "
     "perception folder (docs/perception-format.md); M = 0 for a frame without detections.");
}

}  // namespace og::python
