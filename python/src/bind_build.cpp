// octree_graph.build_scene: the whole build (og::buildScene) from a scan folder, in-process.
#include "bindings.hpp"
#include "og/core/error.hpp"
#include "og/core/config.hpp"
#include "og/core/progress.hpp"
#include "og/io/array_dataset.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/array_perception.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/oracle.hpp"
#include "og/pipeline/build_scene.hpp"
#include "og/pipeline/evaluate_scene.hpp"
#include "og/synth/synth_scan.hpp"

namespace og::python {
namespace {

/// A build, and its graph as a handle of its own (queries and occupancy build indices on it).
struct Build {
  std::shared_ptr<SceneBuild> build;
  std::shared_ptr<GraphHandle> graph;
};

/// The request's settings from the keyword arguments both builds take.
BuildRequest settingsRequest(const std::optional<std::string>& preset, const py::object& config,
                             const std::optional<std::string>& vocabulary, const std::optional<std::string>& encoder,
                             const std::optional<std::filesystem::path>& data_dir,
                             const std::optional<std::string>& protocol, bool quiet, const py::object& progress) {
  BuildRequest r;
  r.preset = preset.value_or("");
  if (!config.is_none()) {
    if (py::isinstance<py::str>(config) || py::isinstance(config, py::module_::import("pathlib").attr("PurePath")))
      r.config_file = py::str(config).cast<std::string>();
    else
      r.config = toJson(config);
  }
  r.vocabulary = vocabulary.value_or("");
  r.encoder = encoder.value_or("");
  r.data_dir = data_dir.value_or(defaultDataDir());
  r.protocol = protocol.value_or("");
  r.quiet = quiet && progress.is_none();
  return r;
}

/// Runs `build` without the GIL. The progress callback runs on whichever thread advanced, with
/// the GIL taken; the Python object stays in the caller's frame (no reference counting without
/// the GIL), and its first error stops the calls and is raised when the build returns.
template <class F>
Build runBuild(BuildRequest r, const py::object& progress, F&& build) {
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
    b.build = std::make_shared<SceneBuild>(build(r));
  }
  if (callback_error) std::rethrow_exception(callback_error);
  b.graph = std::make_shared<GraphHandle>(std::shared_ptr<const OctreeGraph>(b.build, &b.build->graph));
  return b;
}

template <class T>
using CArray = py::array_t<T, py::array::c_style | py::array::forcecast>;

/// Shape check with a named error.
void requireShape(const py::array& a, std::initializer_list<py::ssize_t> shape, const char* what,
                  const char* expected) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  std::size_t k = 0;
  for (py::ssize_t s : shape) {
    if (ok && s >= 0 && a.shape(static_cast<py::ssize_t>(k)) != s) ok = false;
    ++k;
  }
  if (!ok) {
    std::string got = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) got += (d ? ", " : "") + std::to_string(a.shape(d));
    throw InputError(std::string(what) + " must have shape " + expected + ", got " + got + (a.ndim() == 1 ? ",)" : ")"));
  }
}

ArrayScan arrayScan(const py::handle& depth_in, const py::handle& poses_in, const py::handle& k_in,
                    const py::object& color_in, const py::object& points_in, double depth_scale) {
  ArrayScan scan;
  const py::array depth_any = py::array::ensure(depth_in);
  if (!depth_any) throw InputError("depth must be an array (F, H, W)");
  requireShape(depth_any, {-1, -1, -1}, "depth", "(F, H, W)");
  const bool raw = py::dtype::of<float>().kind() != depth_any.dtype().kind();
  if (raw && !(depth_scale > 0)) throw InputError("depth_scale must be positive");
  const CArray<float> depth = CArray<float>::ensure(depth_any);
  const auto F = depth.shape(0), H = depth.shape(1), W = depth.shape(2);
  const float scale = raw ? static_cast<float>(1.0 / depth_scale) : 1.0f;
  for (py::ssize_t f = 0; f < F; ++f) {
    std::vector<float> px(depth.data() + f * H * W, depth.data() + (f + 1) * H * W);
    for (float& v : px) v = std::isfinite(v) && v > 0 ? v * scale : 0.0f;
    scan.depth.emplace_back(static_cast<int>(W), static_cast<int>(H), std::move(px));
  }
  const CArray<double> poses = CArray<double>::ensure(poses_in);
  if (!poses) throw InputError("poses must be an array (F, 4, 4)");
  requireShape(poses, {F, 4, 4}, "poses", "(F, 4, 4) with F the number of depth images");
  for (py::ssize_t f = 0; f < F; ++f)
    scan.poses.push_back(Pose::fromMatrix(Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(poses.data() + 16 * f)));
  const CArray<double> k = CArray<double>::ensure(k_in);
  if (!k) throw InputError("intrinsics must be (3, 3) or (fx, fy, cx, cy)");
  if (k.ndim() == 2 && k.shape(0) == 3 && k.shape(1) == 3)
    scan.K = {k.data()[0], k.data()[4], k.data()[2], k.data()[5], static_cast<int>(W), static_cast<int>(H)};
  else if (k.ndim() == 1 && k.shape(0) == 4)
    scan.K = {k.data()[0], k.data()[1], k.data()[2], k.data()[3], static_cast<int>(W), static_cast<int>(H)};
  else
    throw InputError("intrinsics must be (3, 3) or (fx, fy, cx, cy)");
  if (!color_in.is_none()) {
    const CArray<std::uint8_t> color = CArray<std::uint8_t>::ensure(color_in);
    if (!color) throw InputError("color must be a uint8 array (F, H, W, 3)");
    requireShape(color, {F, H, W, 3}, "color", "(F, H, W, 3) like depth");
    for (py::ssize_t f = 0; f < F; ++f) {
      const auto* c = reinterpret_cast<const Rgb8*>(color.data() + f * H * W * 3);
      scan.color.emplace_back(static_cast<int>(W), static_cast<int>(H), std::vector<Rgb8>(c, c + H * W));
    }
  }
  if (!points_in.is_none()) {
    const auto p = pointsArray(points_in, "points");
    PointCloud cloud;
    for (py::ssize_t i = 0; i < p.shape(0); ++i)
      cloud.positions.emplace_back(p.data()[3 * i], p.data()[3 * i + 1], p.data()[3 * i + 2]);
    cloud.colors.assign(cloud.positions.size(), Rgb8{128, 128, 128});
    scan.scene_cloud = std::move(cloud);
  }
  return scan;
}

std::map<std::string, FrameDetections> arrayDetections(const py::sequence& masks, const py::sequence& features,
                                                       const py::object& scores, const std::vector<std::string>& ids) {
  if (masks.size() != ids.size() || features.size() != ids.size())
    throw InputError("masks and features need one entry per frame (" + std::to_string(ids.size()) + "), got " +
                     std::to_string(masks.size()) + " and " + std::to_string(features.size()));
  const bool have_scores = !scores.is_none();
  const py::sequence score_list = have_scores ? scores.cast<py::sequence>() : py::sequence();
  if (have_scores && score_list.size() != ids.size()) throw InputError("scores need one entry per frame");
  std::map<std::string, FrameDetections> out;
  for (std::size_t f = 0; f < ids.size(); ++f) {
    const std::string where = "frame " + ids[f];
    const CArray<std::uint8_t> m = CArray<std::uint8_t>::ensure(masks[f]);
    const CArray<float> x = CArray<float>::ensure(features[f]);
    if (!m || m.ndim() != 3) throw InputError(where + ": masks must have shape (M, H, W)");
    if (!x || x.ndim() != 2 || x.shape(0) != m.shape(0))
      throw InputError(where + ": features must have shape (M, D) with M = " + std::to_string(m.shape(0)));
    FrameDetections d;
    const auto M = m.shape(0), H = m.shape(1), W = m.shape(2);
    for (py::ssize_t i = 0; i < M; ++i) {
      std::vector<std::uint8_t> px(m.data() + i * H * W, m.data() + (i + 1) * H * W);
      for (auto& v : px) v = v != 0;
      d.masks.emplace_back(static_cast<int>(W), static_cast<int>(H), std::move(px));
    }
    d.features = FeatureMatrix(static_cast<std::size_t>(M), static_cast<std::size_t>(x.shape(1)));
    std::copy_n(x.data(), M * x.shape(1), d.features.row(0).data());
    if (have_scores) {
      const CArray<float> sc = CArray<float>::ensure(score_list[f]);
      if (!sc || sc.ndim() != 1 || sc.shape(0) != M) throw InputError(where + ": scores must have shape (M,)");
      d.scores.assign(sc.data(), sc.data() + M);
    } else {
      d.scores.assign(static_cast<std::size_t>(M), 1.0f);
    }
    out.emplace(ids[f], std::move(d));
  }
  return out;
}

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
      .def_property_readonly("instance_classes", [](const Build& b) {
        return copyArray<std::uint32_t>(b.build->instance_classes.data(), {static_cast<py::ssize_t>(b.build->instance_classes.size())});
      }, "(n,) uint32: the class id each instance is predicted as (pred/)")
      .def_property_readonly("instance_scores", [](const Build& b) {
        return copyArray<double>(b.build->instance_confidences.data(), {static_cast<py::ssize_t>(b.build->instance_confidences.size())});
      }, "(n,) float64: the confidence of each instance prediction")
      .def_property_readonly("vertex_labels", [](const Build& b) {
        const VertexLabels v = vertexLabels(*b.build);
        return copyArray<std::int32_t>(v.classes.data(), {static_cast<py::ssize_t>(v.classes.size())});
      }, "(N,) int32: vertex_labels.npy, the class id of each scene vertex (0 = none)")
      .def_property_readonly("vertex_visibility", [](const Build& b) {
        return copyArray<std::uint32_t>(b.build->vertex_visibility.data(),
                                        {static_cast<py::ssize_t>(b.build->vertex_visibility.size())});
      }, "(n,) uint32: frames that saw each scene vertex")
      .def("evaluate", [](const Build& b, const std::filesystem::path& gt, const std::string& protocol) {
        const EvalProtocol p = evalProtocolFromName(protocol);
        nlohmann::json j;
        {
          py::gil_scoped_release release;
          j = toJson(evaluateSceneBuild(*b.build, gt, p));
        }
        return fromJson(j);
      }, py::arg("gt"), py::kw_only(), py::arg("protocol") = "paper",
         "{'instance', 'agnostic', 'semantic'}: the scores `eval instance`, `eval instance "
         "--class-agnostic` and `eval semantic` give the written folder against the ground truth "
         "at gt (a scan folder with ground truth), under protocol 'paper' or 'benchmark'.")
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
           std::optional<std::string> preset, const py::object& config, const py::object& stride,
           std::optional<std::string> vocabulary, std::optional<std::string> encoder,
           std::optional<std::filesystem::path> data_dir, std::optional<std::filesystem::path> clip,
           std::optional<std::string> protocol, bool quiet, const py::object& progress) {
          BuildRequest r = settingsRequest(preset, config, vocabulary, encoder, data_dir, protocol, quiet, progress);
          r.dataset = dataset;
          r.perception = perception.value_or("");
          if (!stride.is_none())
            r.stride = parseStride(py::isinstance<py::str>(stride) ? stride.cast<std::string>()
                                                                   : std::to_string(stride.cast<long long>()),
                                   "stride");
          r.clip = clip.value_or("");
          return runBuild(r, progress, [&](const BuildRequest& req) { return buildScene(req); });
        },
        py::arg("dataset"), py::kw_only(), py::arg("perception") = py::none(), py::arg("preset") = py::none(),
        py::arg("config") = py::none(), py::arg("stride") = py::none(), py::arg("vocabulary") = py::none(),
        py::arg("encoder") = py::none(), py::arg("data_dir") = py::none(), py::arg("clip") = py::none(),
        py::arg("protocol") = py::none(), py::arg("quiet") = true, py::arg("progress") = py::none(),
        "Builds instances and the Octree-Graph from a scan folder, as `octree-graph build` does "
        "(the same options, docs/cli.md#build): perception a folder, 'oracle', 'builtin' or "
        "'torchscript:FILE'; config a dict or a JSON file; progress a callable(stage, done, total, "
        "final), e.g. octree_graph.tqdm_progress(); nothing is written until write().");

  m.def("build_scene_from_arrays",
        [](const py::handle& depth, const py::handle& poses, const py::handle& intrinsics,
           const py::sequence& masks, const py::sequence& features, const py::object& scores,
           const py::object& color, const py::object& points, std::optional<std::vector<std::string>> frame_ids,
           const std::string& name, int stride, double depth_scale, std::optional<std::string> preset,
           const py::object& config, std::optional<std::string> vocabulary, std::optional<std::string> encoder,
           std::optional<std::filesystem::path> data_dir, std::optional<std::string> protocol, bool quiet,
           const py::object& progress) {
          ArrayScan scan = arrayScan(depth, poses, intrinsics, color, points, depth_scale);
          if (frame_ids) scan.frame_ids = *frame_ids;
          scan.name = name;
          std::vector<std::string> ids = scan.frame_ids;
          if (ids.empty())
            for (std::size_t i = 0; i < scan.depth.size(); ++i) ids.push_back(std::to_string(i));
          ArrayPerception perception(arrayDetections(masks, features, scores, ids), "arrays");
          DatasetOptions options;
          options.stride = stride;
          const auto dataset = makeArrayDataset(std::move(scan), options);
          BuildRequest r = settingsRequest(preset, config, vocabulary, encoder, data_dir, protocol, quiet, progress);
          r.stride = stride;
          return runBuild(r, progress, [&](const BuildRequest& req) { return buildScene(*dataset, perception, req); });
        },
        py::arg("depth"), py::arg("poses"), py::arg("intrinsics"), py::arg("masks"), py::arg("features"),
        py::kw_only(), py::arg("scores") = py::none(), py::arg("color") = py::none(), py::arg("points") = py::none(),
        py::arg("frame_ids") = py::none(), py::arg("name") = "arrays", py::arg("stride") = 1,
        py::arg("depth_scale") = 1000.0, py::arg("preset") = py::none(), py::arg("config") = py::none(),
        py::arg("vocabulary") = py::none(), py::arg("encoder") = py::none(), py::arg("data_dir") = py::none(),
        py::arg("protocol") = py::none(), py::arg("quiet") = true, py::arg("progress") = py::none(),
        "Builds a scene from arrays, no files: depth (F, H, W) in metres (float) or raw units "
        "(integers, divided by depth_scale), poses (F, 4, 4) camera-to-world, intrinsics (3, 3) "
        "or (fx, fy, cx, cy); per frame, masks (M, H, W) bool and features (M, D) float32 (M may "
        "be 0), scores (M,) (default 1). Optional: color (F, H, W, 3) uint8, points (N, 3) as the "
        "scene cloud (default: fused from depth), frame_ids. The scene is named `name`.");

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
          const auto text = perception ? makeTextEncoder(parseTextEncoderKind(encoder), data_dir.value_or(defaultDataDir()))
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
