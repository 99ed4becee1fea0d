// The evaluation protocols from Python: a build's instance / semantic scores in memory
// (SceneBuild.evaluate), retrieval on a Scene and path planning on a graph, against a scan's
// ground truth, as `octree-graph eval …` computes them (docs/evaluation.md).
#include "bindings.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/eval/class_table.hpp"
#include "og/eval/ground_truth_input.hpp"
#include "og/eval/instance_ap.hpp"
#include "og/eval/report.hpp"
#include "og/eval/semantic.hpp"
#include "og/io/ground_truth.hpp"
#include "og/pipeline/evaluate_outputs.hpp"
#include "og/eval/planning_protocol.hpp"
#include "og/query/graph_encoder.hpp"
#include "og/eval/retrieval_benchmark.hpp"

namespace og::python {

namespace {

template <class T>
std::vector<T> vector1d(const py::handle& h, const char* what) {
  const auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 1) throw InputError(std::string(what) + " must be a 1-D array");
  return std::vector<T>(a.data(), a.data() + a.shape(0));
}

using OptionalPath = std::optional<std::filesystem::path>;
std::string text(const OptionalPath& p) { return p ? p->string() : std::string(); }

}  // namespace

void bindEval(py::module_& m) {
  m.def("load_ground_truth", [](const std::filesystem::path& path, const std::string& scene) {
    const SceneGroundTruth gt = loadSceneGroundTruth(path, scene);
    py::dict d;
    d["scene"] = gt.scene;
    d["instance"] = copyArray<std::uint32_t>(gt.instance.data(), {static_cast<py::ssize_t>(gt.instance.size())});
    d["semantic"] = copyArray<std::uint32_t>(gt.semantic.data(), {static_cast<py::ssize_t>(gt.semantic.size())});
    d["nyu40"] = copyArray<std::uint32_t>(gt.nyu40.data(), {static_cast<py::ssize_t>(gt.nyu40.size())});
    d["positions"] = copyArray<float>(gt.positions.empty() ? nullptr : gt.positions[0].data(),
                                      {static_cast<py::ssize_t>(gt.positions.size()), 3});
    py::dict classes;
    for (const ClassInfo& c : gt.classes) classes[py::int_(c.id)] = c.name;
    d["classes"] = classes;
    return d;
  }, py::arg("path"), py::arg("scene") = "",
     "A scan's per-vertex ground truth as `eval` reads it (a scan folder, a folder of ScanNet "
     "arrays, a benchmark .txt): {'scene', 'instance', 'semantic', 'nyu40', 'positions', 'classes'}.");

  m.def("evaluate_instances",
        [](const py::sequence& masks, const py::handle& classes, const py::handle& scores,
           const py::handle& gt_instance, const py::object& gt_semantic, const std::string& table_spec,
           const py::object& config) {
          InstanceEvalConfig c = config.is_none() ? InstanceEvalConfig{}
                                                  : loadConfig<InstanceEvalConfig>(toJson(config), "instance evaluation settings");
          c.validate();
          InstanceScene scene;
          scene.name = "arrays";
          scene.gt_instance = vector1d<std::uint32_t>(gt_instance, "gt_instance");
          if (!gt_semantic.is_none())
            scene.gt_class = majorityClassPerInstance(scene.gt_instance, vector1d<std::uint32_t>(gt_semantic, "gt_semantic"));
          else if (!c.class_agnostic)
            throw InputError("gt_semantic is needed unless the config is class_agnostic");
          const auto cls = vector1d<std::uint32_t>(classes, "classes");
          const auto conf = vector1d<double>(scores, "scores");
          if (cls.size() != masks.size() || conf.size() != masks.size())
            throw InputError("classes and scores need one entry per mask (" + std::to_string(masks.size()) + ")");
          for (std::size_t i = 0; i < masks.size(); ++i) {
            std::vector<std::uint32_t> v = vector1d<std::uint32_t>(masks[i], "each mask (vertex indices)");
            for (std::uint32_t x : v)
              if (x >= scene.gt_instance.size())
                throw InputError("mask " + std::to_string(i) + " has vertex " + std::to_string(x) + " of " +
                                 std::to_string(scene.gt_instance.size()));
            scene.predictions.push_back({VertexSet::fromUnsorted(std::move(v)), cls[i], conf[i]});
          }
          const ClassTable table = classTableFromSpec(table_spec);
          InstanceApResult r;
          {
            py::gil_scoped_release release;
            r = evaluateInstances(std::span<const InstanceScene>(&scene, 1), table, c);
          }
          nlohmann::json j = instanceResultJson(r);
          j["class_table"] = table.source();
          return fromJson(j);
        },
        py::arg("masks"), py::arg("classes"), py::arg("scores"), py::arg("gt_instance"), py::kw_only(),
        py::arg("gt_semantic") = py::none(), py::arg("table") = "scannet200", py::arg("config") = py::none(),
        "ScanNet-benchmark AP of instance predictions over one scene's vertices: masks a list of "
        "vertex-index arrays, classes and scores one per mask; gt_instance (N,) instance ids (0 = "
        "none), gt_semantic (N,) class ids; table a class table (scannet200, scannet20, nyu40, "
        "replica or a .tsv); config InstanceEvalConfig settings ({'class_agnostic': True}, …).");

  m.def("evaluate_semantic",
        [](const py::handle& predicted, const py::handle& gt, const py::object& positions, const std::string& table_spec,
           const py::object& config) {
          const SemanticEvalConfig c = config.is_none() ? SemanticEvalConfig{}
                                                        : loadConfig<SemanticEvalConfig>(toJson(config), "semantic evaluation settings");
          c.validate();
          const auto pred = vector1d<std::int64_t>(predicted, "predicted");
          const auto truth = vector1d<std::uint32_t>(gt, "gt");
          std::vector<Eigen::Vector3f> pos;
          if (!positions.is_none()) {
            const auto p = pointsArray(positions, "positions");
            for (py::ssize_t i = 0; i < p.shape(0); ++i) pos.emplace_back(p.data()[3 * i], p.data()[3 * i + 1], p.data()[3 * i + 2]);
          }
          const ClassTable table = classTableFromSpec(table_spec);
          SemanticResult r;
          {
            py::gil_scoped_release release;
            r = evaluateSemantic(pred, truth, pos, table, c);
          }
          nlohmann::json j = semanticResultJson(r);
          j["class_table"] = table.source();
          return fromJson(j);
        },
        py::arg("predicted"), py::arg("gt"), py::kw_only(), py::arg("positions") = py::none(),
        py::arg("table") = "scannet20", py::arg("config") = py::none(),
        "HOV-SG's semantic metrics (mIoU, F-mIoU, mAcc) of per-vertex class ids against ground truth "
        "ids in `table`; positions (N, 3) for the k-NN fill (config {'fill': 'none'} without).");

  m.def("evaluate_instance_files",
        [](const std::filesystem::path& pred, const OptionalPath& gt, const OptionalPath& gt_instance,
           const OptionalPath& gt_semantic, const std::string& classes, const std::vector<std::string>& scenes,
           const py::object& config) {
          InstanceEvalRequest r{pred.string(), text(gt), text(gt_instance), text(gt_semantic), classes, scenes, {}, false};
          if (!config.is_none()) r.config = loadConfig<InstanceEvalConfig>(toJson(config), "instance evaluation settings");
          nlohmann::json j;
          {
            py::gil_scoped_release release;
            j = evaluateInstancePredictions(r).json;
          }
          return fromJson(j);
        },
        py::arg("pred"), py::arg("gt") = py::none(), py::kw_only(), py::arg("gt_instance") = py::none(),
        py::arg("gt_semantic") = py::none(),
        py::arg("classes") = "", py::arg("scenes") = std::vector<std::string>{}, py::arg("config") = py::none(),
        "`eval instance --json` on files: a prediction folder (pred/, pred_agnostic/ with "
        "config {'class_agnostic': True}) or a folder of build outputs, against gt.");
  m.def("evaluate_semantic_files",
        [](const std::filesystem::path& pred, const OptionalPath& gt, const OptionalPath& gt_semantic,
           const OptionalPath& positions, const std::string& scene, const std::string& classes,
           const std::string& protocol, const py::object& config) {
          SemanticEvalRequest r{pred.string(), text(gt), text(gt_semantic), text(positions), scene, classes,
                                evalProtocolFromName(protocol), {}};
          if (!config.is_none()) r.config = loadConfig<SemanticEvalConfig>(toJson(config), "semantic evaluation settings");
          nlohmann::json j;
          {
            py::gil_scoped_release release;
            j = evaluateSemanticPredictions(r).json;
          }
          return fromJson(j);
        },
        py::arg("pred"), py::arg("gt") = py::none(), py::kw_only(), py::arg("gt_semantic") = py::none(),
        py::arg("positions") = py::none(),
        py::arg("scene") = "", py::arg("classes") = "", py::arg("protocol") = "paper", py::arg("config") = py::none(),
        "`eval semantic --json` on files: vertex_labels.npy, a prediction folder or a folder of build outputs.");

  m.def("evaluate_retrieval",
        [](const std::shared_ptr<GraphHandle>& graph, const std::filesystem::path& gt, const std::string& encoder,
           const std::optional<std::filesystem::path>& data_dir, const py::object& generator) {
          if (!graph) throw InputError("evaluate_retrieval needs an OctreeGraph");
          const GroundTruthScene scene = loadBenchmarkScene(gt);
          const QueryGeneratorConfig gen =
              generator.is_none() ? QueryGeneratorConfig{}
                                  : loadConfig<QueryGeneratorConfig>(toJson(generator), "query generator settings");
          nlohmann::json j;
          {
            py::gil_scoped_release release;
            const std::vector<BenchmarkQuery> queries = generateQueries(scene, gen);
            const GraphEncoder chosen = textEncoderForGraph(graph->graph, parseTextEncoderKind(encoder), data_dir.value_or(defaultDataDir()));
            const Retriever retriever(graph->graph, *chosen.encoder);
            j = toJson(evaluateRetrieval(retriever, scene, queries), queries);
            j["encoder"] = chosen.encoder->name();
          }
          return fromJson(j);
        },
        py::arg("graph"), py::arg("gt"), py::kw_only(), py::arg("encoder") = "auto", py::arg("data_dir") = py::none(),
        py::arg("generator") = py::none(),
        "Sr3D-style referring queries generated from the scan's ground truth, answered on the graph: "
        "{'overall': {acc_010, acc_025, bound…}, 'per_relation': …, 'queries': […]} as `eval retrieval "
        "--json` writes for one scene; generator: QueryGeneratorConfig settings as a dict.");

  m.def("evaluate_planning",
        [](const std::shared_ptr<GraphHandle>& graph, const std::filesystem::path& gt, const py::object& config,
           const py::object& cloud) {
          if (!graph) throw InputError("evaluate_planning needs an OctreeGraph");
          const PlanningProtocolConfig c =
              config.is_none() ? PlanningProtocolConfig{}
                               : loadConfig<PlanningProtocolConfig>(toJson(config), "planning protocol settings");
          std::vector<Eigen::Vector3f> points;
          if (!cloud.is_none()) {
            const auto p = pointsArray(cloud, "cloud");
            for (py::ssize_t i = 0; i < p.shape(0); ++i) points.emplace_back(p.data()[3 * i], p.data()[3 * i + 1], p.data()[3 * i + 2]);
          }
          nlohmann::json j;
          {
            py::gil_scoped_release release;
            const GroundTruthSpace space = loadGroundTruthSpace(gt);
            j = evaluatePlanning(graph->graph, space, points, c).toJson();
          }
          return fromJson(j);
        },
        py::arg("graph"), py::arg("gt"), py::kw_only(), py::arg("config") = py::none(), py::arg("cloud") = py::none(),
        "HOV-SG's planning protocol on the graph against the scan's ground-truth free space "
        "(gt/free_space.json, gt/free_volume.json for a drone): success rates at 1 / 0.5 / 0.25 m "
        "for A* and JPS, as `eval planning --json` writes; config: PlanningProtocolConfig settings "
        "as a dict ({'pairs', 'seed', 'planner': {'agent': 'drone', …}}); cloud (n, 3): also plan "
        "on the dense point-cloud grid.");
}

}  // namespace og::python
