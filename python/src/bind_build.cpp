// octree_graph.build_scene: the whole build (og::buildScene) from a scan folder, in-process.
#include "bindings.hpp"
#include "og/core/error.hpp"
#include "og/core/config.hpp"
#include "og/core/progress.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/oracle.hpp"
#include "og/pipeline/build_scene.hpp"
#include "og/synth/synth_scan.hpp"

namespace og::python {
namespace {

/// A build, and its graph as a handle of its own (queries and occupancy build indices on it).
struct Build {
  std::shared_ptr<SceneBuild> build;
  std::shared_ptr<GraphHandle> graph;
};

}  // namespace

void bindBuild(py::module_& m) {
  py::class_<Build>(m, "SceneBuild", "What build_scene made, in memory; write() writes the folder `octree-graph build` writes.")
      .def_property_readonly("graph", [](const Build& b) { return b.graph; })
      .def_property_readonly("instances", [](const Build& b) {
        return std::shared_ptr<InstanceMap>(b.build, &b.build->map);  // keeps the build alive
      })
      .def_property_readonly("report", [](const Build& b) { return fromJson(b.build->report); },
                             "dict: per-stage time and memory, counts, the settings used")
      .def_property_readonly("scene_name", [](const Build& b) { return b.build->scene_name; })
      .def_property_readonly("text_encoder", [](const Build& b) { return b.build->text_encoder->name(); })
      .def_property_readonly("points", [](const py::object& self) {
        const auto& b = self.cast<const Build&>();
        const auto& pts = b.build->scene.positions;
        static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
        py::array_t<float> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}},
                             {static_cast<py::ssize_t>(3 * sizeof(float)), static_cast<py::ssize_t>(sizeof(float))},
                             pts.empty() ? nullptr : pts[0].data(), self);
        py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
        return a;
      }, "(n, 3) float32, a read-only view: the scene cloud the instances index")
      .def_property_readonly("vertex_visibility", [](const Build& b) {
        return copyArray<std::uint32_t>(b.build->vertex_visibility.data(),
                                        {static_cast<py::ssize_t>(b.build->vertex_visibility.size())});
      }, "(n,) uint32: frames that saw each scene vertex")
      .def("write", [](const Build& b, const std::filesystem::path& out) {
        nlohmann::json report;
        {
          py::gil_scoped_release release;
          report = writeSceneOutputs(*b.build, out);
        }
        return fromJson(report);
      }, py::arg("out"), "Writes OUT (replaced whole, untouched on error) and returns report.json as a dict.")
      .def("__repr__", [](const Build& b) {
        return "<SceneBuild " + b.build->scene_name + ": " + std::to_string(b.build->map.instances.size()) +
               " instances, " + std::to_string(b.build->graph.edges.size()) + " edges>";
      });

  m.def("build_scene",
        [](const std::filesystem::path& dataset, std::optional<std::string> perception,
           std::optional<std::string> preset, const py::object& config, std::optional<int> stride,
           std::optional<std::string> vocabulary, std::optional<std::string> encoder,
           std::optional<std::filesystem::path> data_dir, std::optional<std::filesystem::path> clip,
           std::optional<std::string> protocol, bool quiet, const py::object& progress) {
          BuildRequest r;
          r.dataset = dataset;
          r.perception = perception.value_or("");
          r.preset = preset.value_or("");
          if (!config.is_none()) {
            if (py::isinstance<py::str>(config) || py::isinstance(config, py::module_::import("pathlib").attr("PurePath")))
              r.config_file = py::str(config).cast<std::string>();
            else
              r.config = toJson(config);
          }
          r.stride = stride;
          r.vocabulary = vocabulary.value_or("");
          r.encoder = encoder.value_or("");
          r.data_dir = data_dir.value_or("");
          r.clip = clip.value_or("");
          r.protocol = protocol.value_or("");
          r.quiet = quiet && progress.is_none();
          // The callback runs on whichever thread advanced, with the GIL taken; the Python
          // object stays here (no reference counting without the GIL), and its first error
          // stops the calls and is raised when the build returns.
          std::exception_ptr callback_error;
          if (!progress.is_none())
            r.progress = [fn = &progress, &callback_error](const std::string& stage, std::size_t done,
                                                            std::size_t total, bool final) {
              py::gil_scoped_acquire gil;
              if (callback_error) return;
              try {
                (*fn)(stage, done, total, final);
              } catch (...) {
                callback_error = std::current_exception();
              }
            };
          Build b;
          {
            py::gil_scoped_release release;
            b.build = std::make_shared<SceneBuild>(buildScene(r));
          }
          if (callback_error) std::rethrow_exception(callback_error);
          b.graph = std::make_shared<GraphHandle>();
          b.graph->graph = b.build->graph;
          return b;
        },
        py::arg("dataset"), py::kw_only(), py::arg("perception") = py::none(), py::arg("preset") = py::none(),
        py::arg("config") = py::none(), py::arg("stride") = py::none(), py::arg("vocabulary") = py::none(),
        py::arg("encoder") = py::none(), py::arg("data_dir") = py::none(), py::arg("clip") = py::none(),
        py::arg("protocol") = py::none(), py::arg("quiet") = true, py::arg("progress") = py::none(),
        "Builds instances and the Octree-Graph from a scan folder, as `octree-graph build` does "
        "(the same options, docs/cli.md#build): perception a folder, 'oracle', 'builtin' or "
        "'torchscript:FILE'; config a dict or a JSON file; progress a callable(stage, done, total, "
        "final), e.g. octree_graph.tqdm_progress(); nothing is written until write().");

  m.def("synth_scan",
        [](const std::filesystem::path& out, const std::string& preset, std::uint64_t seed,
           std::optional<int> frames, const py::object& config, bool noise, bool perception,
           const std::string& encoder, std::optional<std::filesystem::path> data_dir) {
          SynthScanConfig c;
          if (!config.is_none()) c = loadConfig<SynthScanConfig>(toJson(config), "synth config");
          c.scene.preset = preset;
          c.scene.seed = seed;
          if (frames) c.max_frames = *frames;
          if (noise) c.noise.enabled = true;
          try {
            validateConfig(c);
          } catch (const ConfigError& e) {
            throw InputError("synth config", e.what());
          }
          const std::string name = sceneNameOf(out);
          const auto text = perception ? makeTextEncoder(parseTextEncoderKind(encoder), data_dir.value_or(""))
                                       : nullptr;
          nlohmann::json summary;
          {
            py::gil_scoped_release release;
            Progress quiet = Progress::silent();
            AtomicDirectory dir(out);
            const ScanSummary s = writeSynthScan(c, dir.path(), name, &quiet);
            summary = s.toJson();
            if (text) {
              OracleConfig oracle;
              oracle.seed = seed;
              const OracleSummary os = writeOraclePerception(dir.path(), oracle, *text, &quiet);
              summary["perception"] = {{"frames", os.frames}, {"detections", os.detections}, {"encoder", os.encoder}};
            }
            dir.commit();
          }
          return fromJson(summary);
        },
        py::arg("out"), py::kw_only(), py::arg("preset") = "small", py::arg("seed") = 1,
        py::arg("frames") = py::none(), py::arg("config") = py::none(), py::arg("noise") = false,
        py::arg("perception") = true, py::arg("encoder") = "auto", py::arg("data_dir") = py::none(),
        "Writes a labelled synthetic RGB-D scan to OUT as `octree-graph synth` does (docs/synth.md): "
        "preset small, medium or large; config SynthScanConfig fields as a dict; with perception, "
        "the oracle's masks and features (text encoder auto, table or hash). Returns the summary.");

  m.def("scene_name_of", [](const std::filesystem::path& p) { return sceneNameOf(p); }, py::arg("folder"),
        "The scene name of a scan folder (its name).");
}

}  // namespace og::python
