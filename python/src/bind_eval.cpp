// The evaluation protocols from Python: a build's instance / semantic scores in memory
// (SceneBuild.evaluate), retrieval on a Scene and path planning on a graph, against a scan's
// ground truth, as `octree-graph eval …` computes them (docs/evaluation.md).
#include "bindings.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/planning/protocol.hpp"
#include "og/query/graph_encoder.hpp"
#include "og/query/retrieval_benchmark.hpp"

namespace og::python {

void bindEval(py::module_& m) {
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
            const GraphEncoder chosen = textEncoderForGraph(graph->graph, parseTextEncoderKind(encoder), data_dir.value_or(""));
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
