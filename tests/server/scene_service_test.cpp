#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstring>

#include "og/core/error.hpp"
#include "og/graph/export.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/ply.hpp"
#include "og/planning/planner.hpp"
#include "server_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

using nlohmann::json;
using server_test::studyService;
using ::testing::HasSubstr;

/// The status and message of the RequestError that f throws.
template <class F>
std::pair<int, std::string> refusal(F f) {
  try {
    f();
  } catch (const RequestError& e) {
    return {e.status(), e.what()};
  }
  return {0, "no RequestError"};
}

Eigen::Vector3f vec3(const json& j) { return {j[0].get<float>(), j[1].get<float>(), j[2].get<float>()}; }

TEST(SceneService, GraphJsonMatchesTheGraph) {
  const SceneService& s = studyService();
  const OctreeGraph& g = s.graph();
  const json& j = s.graphJson();
  EXPECT_EQ(j["scene"], "study");
  EXPECT_EQ(j["encoder"], "hash-512");
  EXPECT_EQ(j["capabilities"], json({{"query", true}, {"plan", true}}));
  EXPECT_EQ(vec3(j["bounds"]["min"]), g.bounds().min());
  EXPECT_EQ(vec3(j["bounds"]["max"]), g.bounds().max());
  EXPECT_EQ(vec3(j["bounds"]["min"]), Eigen::Vector3f(-3, -1, 0));
  ASSERT_EQ(j["nodes"].size(), 17u);
  for (std::size_t k = 0; k < g.nodes.size(); ++k) {
    const json& n = j["nodes"][k];
    const GraphNode& node = g.nodes[k];
    EXPECT_EQ(n["id"], node.id);
    EXPECT_EQ(n["label"], node.label);
    EXPECT_EQ(n["caption"], "a " + node.label);
    EXPECT_EQ(n["score"].get<float>(), 0.75f);
    EXPECT_EQ(vec3(n["centre"]), node.centre);
    EXPECT_EQ(vec3(n["bbox"]["min"]), node.bbox.min());
    EXPECT_EQ(vec3(n["bbox"]["max"]), node.bbox.max());
    EXPECT_EQ(n["leaves"], node.octree.leafCount());
    EXPECT_GT(n["leaves"].get<int>(), 0);
    EXPECT_EQ(n["points"], node.vertex_count);
    EXPECT_EQ(n.size(), 8u);
  }
  // Node 6 (the door) spans x 6 .. 6.9: shortest decimals, not float noise.
  EXPECT_EQ(j["nodes"][5]["bbox"]["max"].dump(), "[6.9,0.05,2.0]");
  ASSERT_EQ(j["edges"].size(), g.edges.size());
  ASSERT_FALSE(g.edges.empty());
  for (std::size_t k = 0; k < g.edges.size(); ++k) {
    const json& e = j["edges"][k];
    EXPECT_EQ(e["a"], g.nodes[g.edges[k].i].id);
    EXPECT_EQ(e["b"], g.nodes[g.edges[k].j].id);
    EXPECT_EQ(e["distance"].get<float>(), g.edges[k].distance);
    EXPECT_EQ(e["relations"].get<std::vector<std::string>>(), g.edges[k].relation.words());
  }
  EXPECT_EQ(json::parse(s.graphBody()), j);
}

TEST(SceneService, LeavesOfANode) {
  const SceneService& s = studyService();
  const auto leaves = s.leavesJson(10);
  ASSERT_TRUE(leaves);
  const GraphNode& book = s.graph().nodes[*s.graph().findNode(10)];
  EXPECT_EQ((*leaves)["id"], 10);
  const json& boxes = (*leaves)["boxes"];
  ASSERT_EQ(boxes.size(), 6 * book.octree.leafCount());
  for (std::size_t l = 0; l < book.octree.leafCount(); ++l) {
    const Box3f b = book.octree.leafBox(l);
    EXPECT_EQ(Eigen::Vector3f(boxes[6 * l].get<float>(), boxes[6 * l + 1].get<float>(), boxes[6 * l + 2].get<float>()),
              b.min());
    EXPECT_EQ(Eigen::Vector3f(boxes[6 * l + 3].get<float>(), boxes[6 * l + 4].get<float>(), boxes[6 * l + 5].get<float>()),
              b.max());
  }
  EXPECT_FALSE(s.leavesJson(0));
  EXPECT_FALSE(s.leavesJson(99));
}

TEST(SceneService, CloudSampledFromLeaves) {
  const SceneService& s = studyService();
  const OctreeGraph& g = s.graph();
  std::size_t leaves = 0;
  for (const auto& n : g.nodes) leaves += n.octree.leafCount();
  const SceneCloud& c = s.cloud();
  // 4×4×4 points per leaf while that stays under a million points.
  ASSERT_LT(leaves * 64, 1'000'000u);
  ASSERT_EQ(c.size(), leaves * 64);
  ASSERT_EQ(c.colours.size(), c.size());
  ASSERT_EQ(c.node_ids.size(), c.size());
  for (std::size_t i = 0; i < c.size(); i += 97) {
    const auto index = g.findNode(static_cast<std::uint32_t>(c.node_ids[i]));
    ASSERT_TRUE(index);
    EXPECT_TRUE(g.nodes[*index].bbox.contains(c.positions[i]));
    EXPECT_EQ(c.colours[i], nodeColour(*index));
  }
  const SceneCloud few = s.cloudSample(10);
  ASSERT_EQ(few.size(), 10u);
  EXPECT_EQ(few.positions[0], c.positions[0]);
  EXPECT_EQ(few.positions[5], c.positions[c.size() / 2]);
  EXPECT_EQ(s.cloudSample(c.size() + 5).size(), c.size());
}

TEST(SceneService, CloudBytesLayout) {
  const SceneService& s = studyService();
  const std::string bytes = s.cloudBytes(3);
  ASSERT_EQ(bytes.size(), 4u + 3 * 19);
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data(), 4);
  EXPECT_EQ(count, 3u);
  const SceneCloud c = s.cloudSample(3);
  float x = 0;
  std::memcpy(&x, bytes.data() + 4 + 12 * 2, 4);  // third point's x
  EXPECT_EQ(x, c.positions[2].x());
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[4 + 36 + 3]), c.colours[1].r);
  std::int32_t id = 0;
  std::memcpy(&id, bytes.data() + 4 + 36 + 9 + 8, 4);  // third id
  EXPECT_EQ(id, c.node_ids[2]);
  const SceneCloud back = decodeCloud(bytes);
  EXPECT_EQ(back.positions, c.positions);
  EXPECT_EQ(back.colours, c.colours);
  EXPECT_EQ(back.node_ids, c.node_ids);
  EXPECT_EQ(decodeCloud(encodeCloud({})).size(), 0u);
  EXPECT_THROW(decodeCloud(bytes.substr(0, bytes.size() - 1)), InputError);
}

TEST(SceneService, MaxPointsParameter) {
  EXPECT_EQ(parseMaxPoints("1"), 1u);
  EXPECT_EQ(parseMaxPoints("5000000"), 5'000'000u);
  for (const char* bad : {"", "0", "5000001", "-3", "12a", "1e3", " 5", "99999999999999999999"})
    EXPECT_EQ(refusal([&] { parseMaxPoints(bad); }),
              std::make_pair(400, std::string("max_points must be an integer in 1..5000000")))
        << bad;
}

TEST(SceneService, CloudFromPly) {
  testing::TempDir dir;
  PlyMesh mesh;
  mesh.cloud.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}};
  mesh.cloud.colors = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {10, 11, 12}, {13, 14, 15}};
  mesh.vertex_labels["instance"] = {1, 3, 0, 99, 6};
  writePly(dir / "instances.ply", mesh);
  SceneOptions o;
  o.cloud = dir / "instances.ply";
  o.enable_query = false;
  o.enable_plan = false;
  const SceneService s(server_test::studyGraph(), o);
  const SceneCloud& c = s.cloud();
  EXPECT_EQ(c.positions, mesh.cloud.positions);
  EXPECT_EQ(c.node_ids, (std::vector<std::int32_t>{1, 3, -1, -1, 6}));
  EXPECT_EQ(c.colours[0], nodeColour(0));
  EXPECT_EQ(c.colours[1], nodeColour(2));
  EXPECT_EQ(c.colours[2], (Rgb8{7, 8, 9}));
  EXPECT_EQ(c.colours[3], (Rgb8{10, 11, 12}));
  EXPECT_EQ(c.colours[4], nodeColour(5));
  EXPECT_EQ(s.graphJson()["capabilities"], json({{"query", false}, {"plan", false}}));

  testing::writeFileBytes(dir / "bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n");
  o.cloud = dir / "bad.ply";
  EXPECT_THROW(SceneService(server_test::studyGraph(), o), InputError);
  o.cloud = dir / "missing.ply";
  try {
    SceneService(server_test::studyGraph(), o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("missing.ply"));
  }
}

TEST(SceneService, LoadNamesTheSceneAfterTheFile) {
  testing::TempDir dir;
  saveOgx(server_test::studyGraph(), dir / "my-room.ogx");
  SceneOptions o;
  o.enable_plan = false;
  const SceneService s = SceneService::load(dir / "my-room.ogx", o);
  EXPECT_EQ(s.graphJson()["scene"], "my-room");
  EXPECT_EQ(s.graphJson()["capabilities"], json({{"query", true}, {"plan", false}}));
  EXPECT_EQ(s.planUnavailable(), "planning is off");
  EXPECT_THROW(SceneService::load(dir / "missing.ogx", o), InputError);
  testing::writeFileBytes(dir / "junk.ogx", "not an ogx file");
  EXPECT_THROW(SceneService::load(dir / "junk.ogx", o), InputError);
}

TEST(SceneService, QueryMatchesTheRetriever) {
  const SceneService& s = studyService();
  HashTextEncoder encoder;
  const Retriever retriever(s.graph(), encoder);
  for (const std::string text : {"the chair closest to the door", "the cup on the table closest to the door", "book"}) {
    const json r = s.query({{"text", text}});
    const Answer expected = retriever.query(text).answer();
    const json e = toJson(expected, 5);
    EXPECT_EQ(r["text"], text);
    EXPECT_EQ(r["plan"], e["plan"]) << text;
    EXPECT_EQ(r["answers"], e["answers"]) << text;
    EXPECT_EQ(r["best"], expected.best().id) << text;
    EXPECT_EQ(r["steps"], e["steps"]);
    EXPECT_EQ(r["source"], "parser");
  }
  const json chair = s.query({{"text", "the chair closest to the door"}, {"top_k", 1}});
  ASSERT_EQ(chair["answers"].size(), 1u);
  EXPECT_EQ(chair["best"], 3);
  EXPECT_EQ(chair["answers"][0]["label"], "chair");
  EXPECT_EQ(chair["plan"], json::parse(R"({"target": "chair", "relation": "closest", "anchors": ["door"]})"));
  EXPECT_EQ(s.query({{"text", "the chair"}, {"top_k", 50}})["answers"].size(), 17u);
}

TEST(SceneService, QueryValidation) {
  const SceneService& s = studyService();
  auto refused = [&](const json& request) { return refusal([&] { s.query(request); }); };
  using R = std::pair<int, std::string>;
  EXPECT_EQ(refused(json::array()), R(400, "the request body must be a JSON object"));
  EXPECT_EQ(refused(json::object()), R(400, "text is required"));
  EXPECT_EQ(refused({{"text", 3}}), R(400, "text must be a string"));
  EXPECT_EQ(refused({{"text", "  "}}), R(400, "text must not be empty"));
  EXPECT_EQ(refused({{"text", std::string(501, 'a')}}), R(400, "text must be at most 500 characters (got 501)"));
  EXPECT_EQ(refused({{"text", "chair"}, {"txt", "chair"}}), R(400, "unknown field \"txt\""));
  for (const json& k : {json(0), json(51), json(2.5), json("5"), json(true), json(-1), json(1ull << 63)})
    EXPECT_EQ(refused({{"text", "chair"}, {"top_k", k}}), R(400, "top_k must be an integer in 1..50")) << k;
  // 500 characters of UTF-8 (two bytes each) are within the limit.
  std::string umlauts;
  for (int k = 0; k < 500; ++k) umlauts += "\xc3\xa4";
  EXPECT_NE(refused({{"text", umlauts}}).second, "text must be at most 500 characters (got 500)");
  const auto [status, message] = refused({{"text", "the of the"}});
  EXPECT_EQ(status, 422);
  EXPECT_THAT(message, HasSubstr("not understood"));
}

TEST(SceneService, PlanMatchesThePlanner) {
  const SceneService& s = studyService();
  GridPlanner planner = GridPlanner::fromGraph(s.graph(), PlannerConfig{});
  const Eigen::Vector3d from(3.5, -0.5, 0), to(-1.5, 3.0, 0);
  const PlanResult expected = planner.plan(from, to);
  ASSERT_TRUE(expected.success) << expected.reason;
  const json r = s.plan({{"from", {3.5, -0.5, 0}}, {"to", {-1.5, 3.0, 0}}});
  EXPECT_EQ(r["found"], true);
  EXPECT_EQ(r["algorithm"], "astar");
  EXPECT_EQ(r["goal_node"], nullptr);
  EXPECT_DOUBLE_EQ(r["length_m"].get<double>(), expected.length);
  ASSERT_EQ(r["path"].size(), expected.waypoints.size());
  for (std::size_t k = 0; k < expected.waypoints.size(); ++k)
    for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(r["path"][k][a].get<double>(), expected.waypoints[k][a]);
  EXPECT_GE(r["time_ms"].get<double>(), 0.0);
  EXPECT_THAT(r["message"].get<std::string>(), HasSubstr(" m, "));

  const PlanResult jps = planner.plan(from, to, SearchAlgorithm::Jps);
  const json rj = s.plan({{"from", {3.5, -0.5, 0}}, {"to", {-1.5, 3.0, 0}}, {"algorithm", "jps"}});
  EXPECT_EQ(rj["algorithm"], "jps");
  EXPECT_DOUBLE_EQ(rj["length_m"].get<double>(), jps.length);
  const PlanResult multires = planner.plan(from, to, SearchAlgorithm::MultiRes);
  const json rm = s.plan({{"from", {3.5, -0.5, 0}}, {"to", {-1.5, 3.0, 0}}, {"algorithm", "multires"}});
  EXPECT_EQ(rm["algorithm"], "multires");
  EXPECT_DOUBLE_EQ(rm["length_m"].get<double>(), multires.length);

  // To a node and to the answer of a query: planToNode next to the node.
  const PlanResult door = planToNode(planner, s.graph(), from, *s.graph().findNode(6));
  ASSERT_TRUE(door.success) << door.reason;
  for (const json& goal : {json{{"to_node", 6}}, json{{"to_query", "the door"}}}) {
    json request = goal;
    request["from"] = {3.5, -0.5, 0};
    const json rn = s.plan(request);
    EXPECT_EQ(rn["found"], true) << request;
    EXPECT_EQ(rn["goal_node"], 6) << request;
    EXPECT_DOUBLE_EQ(rn["length_m"].get<double>(), door.length) << request;
    EXPECT_EQ(rn["path"].size(), door.waypoints.size());
  }
}

TEST(SceneService, PlanWithoutAPathAnswersFoundFalse) {
  const SceneService& s = studyService();
  GridPlanner planner = GridPlanner::fromGraph(s.graph(), PlannerConfig{});
  // The middle of the desk: blocked, and farther than the snap limit from free space.
  const PlanResult expected = planner.plan({3.5, -0.5, 0}, {0.5, 0.5, 0});
  ASSERT_FALSE(expected.success);
  const json r = s.plan({{"from", {3.5, -0.5, 0}}, {"to", {0.5, 0.5, 0}}});
  EXPECT_EQ(r["found"], false);
  EXPECT_EQ(r["path"], json::array());
  EXPECT_EQ(r["length_m"], 0.0);
  EXPECT_EQ(r["message"], expected.reason);
  EXPECT_FALSE(expected.reason.empty());
}

TEST(SceneService, PlanValidation) {
  const SceneService& s = studyService();
  auto refused = [&](const json& request) { return refusal([&] { s.plan(request); }); };
  using R = std::pair<int, std::string>;
  const json from = {0, -0.5, 0};
  EXPECT_EQ(refused("x"), R(400, "the request body must be a JSON object"));
  EXPECT_EQ(refused({{"to", from}}), R(400, "from is required"));
  EXPECT_EQ(refused({{"from", from}}), R(400, "give exactly one goal: to, to_query or to_node"));
  EXPECT_EQ(refused({{"from", from}, {"to", from}, {"to_node", 3}}), R(400, "give exactly one goal: to, to_query or to_node"));
  EXPECT_EQ(refused({{"from", from}, {"to", from}, {"speed", 1}}), R(400, "unknown field \"speed\""));
  EXPECT_EQ(refused({{"from", from}, {"to", from}, {"algorithm", "dijkstra"}}), R(400, "algorithm must be \"astar\", \"jps\" or \"multires\""));
  EXPECT_EQ(refused({{"from", from}, {"to", from}, {"algorithm", 1}}), R(400, "algorithm must be \"astar\", \"jps\" or \"multires\""));
  for (const json& bad : {json({1, 2}), json({1, 2, 3, 4}), json({1, "2", 3}), json("1,2,3"), json({1, true, 3}),
                          json({{"x", 1}})})
    EXPECT_EQ(refused({{"from", bad}, {"to", from}}), R(400, "from must be [x, y, z] in metres")) << bad;
  EXPECT_EQ(refused({{"from", from}, {"to", {std::nan(""), 0, 0}}}), R(400, "to must be [x, y, z] in metres"));
  // Bounds (-3, -1, 0) – (6.9, 5, 2.5) plus 1 m.
  EXPECT_EQ(refused({{"from", from}, {"to", {8.0, 0, 0}}}).first, 400);
  EXPECT_THAT(refused({{"from", {0, -2.01, 0}}, {"to", from}}).second,
              HasSubstr("from (0.000, -2.010, 0.000) is outside the map: (-4.00, -2.00, -1.00) – (7.90, 6.00, 3.50)"));
  EXPECT_TRUE(s.plan({{"from", {0, -1.99, 0}}, {"to", from}}).is_object());
  EXPECT_EQ(refused({{"from", from}, {"to_node", 99}}), R(404, "no node with id 99"));
  EXPECT_EQ(refused({{"from", from}, {"to_node", -1}}).first, 400);
  EXPECT_EQ(refused({{"from", from}, {"to_node", "6"}}).first, 400);
  EXPECT_EQ(refused({{"from", from}, {"to_query", ""}}), R(400, "to_query must not be empty"));
  EXPECT_EQ(refused({{"from", from}, {"to_query", "the of the"}}).first, 422);
}

TEST(SceneService, CapabilitiesOffAnswer503) {
  OctreeGraph g = server_test::studyGraph();
  for (auto& n : g.nodes) n.visual_feature.clear(), n.caption_feature.clear();
  SceneOptions o;
  o.enable_plan = false;
  const SceneService s(std::move(g), o);
  EXPECT_FALSE(s.canQuery());
  EXPECT_EQ(s.queryUnavailable(), "the graph has no node features");
  const auto [status, message] = refusal([&] { s.query({{"text", "chair"}}); });
  EXPECT_EQ(status, 503);
  EXPECT_EQ(message, "queries are unavailable: the graph has no node features");
  EXPECT_EQ(refusal([&] { s.plan({{"from", {0, 0, 0}}, {"to", {1, 0, 0}}}); }),
            std::make_pair(503, std::string("planning is unavailable: planning is off")));
  // Requests are still validated first.
  EXPECT_EQ(refusal([&] { s.query({{"text", 1}}); }).first, 400);
  EXPECT_EQ(s.graphJson()["encoder"], "hash-512");
}

}  // namespace
}  // namespace og
