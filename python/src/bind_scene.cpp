// octree_graph.Scene: a loaded graph with what answers and plans on it — the text encoder (chosen
// as `query` chooses it), the retrieval engine, the LLM fallback, the path planner.
#include <fmt/format.h>

#include "bindings.hpp"
#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/planning/plan_json.hpp"
#include "og/session/scene_session.hpp"

namespace og::python {
namespace {

/// The Python Scene: the graph handle it was made from and a session on its graph.
struct Scene {
  std::shared_ptr<GraphHandle> graph;
  std::unique_ptr<SceneSession> session;

  /// Asks `text` without the GIL; InputError when not understood.
  AskResult answer(const std::string& text) const {
    AskResult a;
    {
      py::gil_scoped_release release;
      a = session->ask(text);
    }
    if (!a.understood) throw InputError(fmt::format("\"{}\" {}", text, notUnderstoodText(a.reason)));
    return a;
  }
};

/// A planned path: the result and, for to_dict(), the plan JSON.
struct Path {
  PlanResult result;
  nlohmann::json json;
};

Eigen::Vector3d point3(const py::handle& p, const char* what) {
  const auto a = pointsArray(p, what);
  if (a.shape(0) != 1) throw InputError(std::string(what) + " must be one point (3,)");
  return {a.data()[0], a.data()[1], a.data()[2]};
}

}  // namespace

void bindScene(py::module_& m) {
  py::class_<RankedNode>(m, "Answer", "One ranked answer of a text query.")
      .def_readonly("index", &RankedNode::index, "index into the graph's nodes")
      .def_readonly("id", &RankedNode::id, "node id")
      .def_readonly("label", &RankedNode::label)
      .def_readonly("score", &RankedNode::score, "the ranking score")
      .def_readonly("semantic", &RankedNode::semantic, "text score of the target noun")
      .def_readonly("fit", &RankedNode::fit, "how well the relation (and the size word) fits, in [0, 1]")
      .def_readonly("holds", &RankedNode::holds,
                    "whether the relation holds by the stored edges (with a size word: and this is the extreme)")
      .def_readonly("anchor_ids", &RankedNode::anchor_ids, "ids of the nodes it was related to")
      .def_property_readonly("box", [](const RankedNode& r) {
        const float b[6] = {r.bbox.min().x(), r.bbox.min().y(), r.bbox.min().z(),
                            r.bbox.max().x(), r.bbox.max().y(), r.bbox.max().z()};
        return copyArray<float>(b, {2, 3});
      }, "(2, 3) float32: [min, max] of the node's box")
      .def("__repr__", [](const RankedNode& r) {
        return fmt::format("<Answer node {} '{}' score {:.3f}>", r.id, r.label, r.score);
      });

  py::class_<Path>(m, "Path", "A planned path (docs/planning.md#json).")
      .def_property_readonly("found", [](const Path& p) { return p.result.success; })
      .def_property_readonly("reason", [](const Path& p) { return p.result.reason; }, "why none was found")
      .def_property_readonly("points", [](const Path& p) {
        py::array_t<double> a({static_cast<py::ssize_t>(p.result.waypoints.size()), py::ssize_t{3}});
        for (std::size_t i = 0; i < p.result.waypoints.size(); ++i)
          for (int k = 0; k < 3; ++k) a.mutable_data()[3 * i + k] = p.result.waypoints[i][k];
        return a;
      }, "(k, 3) float64: waypoints from start to goal (metres)")
      .def_property_readonly("length", [](const Path& p) { return p.result.success ? p.result.length : 0.0; })
      .def_property_readonly("algorithm", [](const Path& p) { return p.result.algorithm; })
      .def_property_readonly("nodes_expanded", [](const Path& p) { return p.result.nodes_expanded; })
      .def_property_readonly("seconds", [](const Path& p) { return p.result.seconds; })
      .def_property_readonly("goal_node", [](const Path& p) { return fromJson(p.json["goal_node"]); },
                             "id of the node the path ends next to, or None")
      .def("to_dict", [](const Path& p) { return fromJson(p.json); },
           "The plan as `octree-graph plan --json` prints it.")
      .def("__repr__", [](const Path& p) { return "<Path " + planMessage(p.result) + ">"; });

  py::class_<Scene, std::shared_ptr<Scene>>(
      m, "Scene", "A graph with its text encoder, retrieval engine and path planner.")
      .def(py::init([](std::shared_ptr<GraphHandle> graph, const std::string& encoder,
                       const std::optional<std::filesystem::path>& data_dir, const py::object& planner,
                       const std::optional<std::filesystem::path>& llm_config) {
             if (!graph) throw InputError("Scene needs an OctreeGraph");
             SessionOptions o;
             o.encoder = parseTextEncoderKind(encoder);
             o.data_dir = data_dir.value_or(defaultDataDir());
             if (!planner.is_none()) o.planner = loadConfig<PlannerConfig>(toJson(planner), "planner settings");
             o.llm = resolveLlmConfig(llm_config.value_or(""));
             auto s = std::make_shared<Scene>();
             s->graph = std::move(graph);
             s->session = std::make_unique<SceneSession>(s->graph->owner, std::move(o));  // no copy
             return s;
           }),
           py::arg("graph"), py::kw_only(), py::arg("encoder") = "auto", py::arg("data_dir") = py::none(),
           py::arg("planner") = py::none(), py::arg("llm_config") = py::none(),
           "encoder: 'auto' (what the graph records, else the CLIP table under data_dir, else hash), "
           "'table' or 'hash'; planner: PlannerConfig settings as a dict (docs/planning.md); "
           "llm_config: an LLM planner config file for utterances the parser does not understand.")
      .def_property_readonly("graph", [](const Scene& s) { return s.graph; })
      .def_property_readonly("encoder", [](const Scene& s) { return s.session->encoderName(); },
                             "the text encoder's name ('' when the graph cannot be queried)")
      .def_property_readonly("encoder_reason", [](const Scene& s) { return s.session->encoderReason(); })
      .def("query", [](const Scene& s, const std::string& text, std::size_t top_k) {
             s.session->retriever();  // InputError when the graph cannot be queried
             AskResult a = s.answer(text);
             if (top_k && a.answer.ranked.size() > top_k) a.answer.ranked.resize(top_k);
             return a.answer.ranked;
           }, py::arg("text"), py::arg("top_k") = 5,
           "Ranked answers of a text query, best first (empty when no node answers it); "
           "InputError when the text is not understood.")
      .def("query_dict", [](const Scene& s, const std::string& text, std::size_t top_k) {
             const AskResult a = s.answer(text);
             return fromJson(s.session->answerJson(text, a.answer, planSourceName(a.source), top_k));
           }, py::arg("text"), py::arg("top_k") = 5,
           "The answer object of `octree-graph query --json --explain` and POST /api/query (text, "
           "plan, answers, best, features, steps, notes, source, encoder).")
      .def("plan", [](Scene& s, const py::handle& start, const py::object& goal, std::optional<std::uint32_t> node,
                      std::optional<std::string> text, std::optional<std::string> algorithm) {
             const int goals = int(!goal.is_none()) + int(node.has_value()) + int(text.has_value());
             if (goals != 1) throw InputError("give exactly one goal: goal (a point), node (an id) or text");
             const Eigen::Vector3d from = point3(start, "start");
             PlanGoal g;
             if (!goal.is_none()) g.point = point3(goal, "goal");
             g.node_id = node;
             g.text = text;
             std::optional<SearchAlgorithm> search;
             if (algorithm) {
               search = searchAlgorithmNamed(*algorithm);
               if (!search) throw InputError(std::string("algorithm must be ") + kAlgorithmNames);
             }
             Path p;
             {
               py::gil_scoped_release release;
               if (text) s.session->retriever();  // InputError when the graph cannot be queried
               const ResolvedGoal resolved = s.session->resolveGoal(g);
               if (resolved.failure == ResolvedGoal::Failure::NotUnderstood)
                 throw InputError(fmt::format("\"{}\" {}", *text, resolved.message));
               if (resolved.failure == ResolvedGoal::Failure::NoAnswer)
                 throw InputError(fmt::format("\"{}\": no object answers it", *text));
               p.result = s.session->plan(from, resolved, search);  // InputError for an unknown node
               p.json = s.session->planJson(p.result, resolved);
             }
             return p;
           }, py::arg("start"), py::arg("goal") = py::none(), py::kw_only(), py::arg("node") = py::none(),
           py::arg("text") = py::none(), py::arg("algorithm") = py::none(),
           "A collision-free path from start (3,) to one goal: a point, next to the node with id "
           "`node`, or next to the best answer of `text`. A path that cannot be found is "
           "Path.found False with the reason, not an error.");
}

}  // namespace og::python
