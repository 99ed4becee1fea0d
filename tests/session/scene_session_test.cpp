// SceneSession: capabilities, goal resolution, plans and their JSON on the study graph.
#include "og/session/scene_session.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "../query/retrieval_scenes.hpp"
#include "og/core/error.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "testing.hpp"

namespace og {
namespace {

OctreeGraph studyGraph() {
  HashTextEncoder encoder;
  OctreeGraph g = buildOctreeGraph(retrieval_test::labelledInputs(retrieval_test::studyObjects(), encoder));
  g.metadata = R"({"encoder": "hash-512"})";
  return g;
}

using F = ResolvedGoal::Failure;

TEST(SceneSession, ResolvesPointsNodesAndTexts) {
  const SceneSession s(studyGraph());
  ASSERT_TRUE(s.canQuery()) << s.queryUnavailable();
  EXPECT_EQ(s.encoderName(), "hash-512");
  const ResolvedGoal point = s.resolveGoal({.point = Eigen::Vector3d(1, 2, 0)});
  EXPECT_TRUE(point.ok());
  EXPECT_EQ(*point.point, Eigen::Vector3d(1, 2, 0));
  EXPECT_FALSE(point.node_index);

  const ResolvedGoal door = s.resolveGoal({.node_id = 6});
  ASSERT_TRUE(door.ok());
  EXPECT_EQ(s.graph().nodes[*door.node_index].label, "door");
  const ResolvedGoal unknown = s.resolveGoal({.node_id = 99});
  EXPECT_EQ(unknown.failure, F::UnknownNode);
  EXPECT_EQ(unknown.message, "no node with id 99");

  const ResolvedGoal text = s.resolveGoal({.text = "the chair nearest the door"});
  ASSERT_TRUE(text.ok()) << text.message;
  EXPECT_EQ(s.graph().nodes[*text.node_index].id, 3u);  // the right chair
  ASSERT_TRUE(text.asked);
  EXPECT_EQ(text.asked->source, PlanSource::Parser);
  const ResolvedGoal nonsense = s.resolveGoal({.text = "the of the"});
  EXPECT_EQ(nonsense.failure, F::NotUnderstood);
  EXPECT_TRUE(nonsense.message.starts_with("not understood")) << nonsense.message;
  EXPECT_NE(testing::inputErrorOf([&] { s.resolveGoal({}); }).find("needs a goal"), std::string::npos);
}

// A session over a shared graph reads that object (no copy) and keeps it alive.
TEST(SceneSession, SharesAGraphItIsGiven) {
  auto graph = std::make_shared<const OctreeGraph>(studyGraph());
  const OctreeGraph* object = graph.get();
  const SceneSession s(graph);
  EXPECT_EQ(&s.graph(), object);
  EXPECT_EQ(graph.use_count(), 2);
  graph.reset();
  ASSERT_TRUE(s.canQuery()) << s.queryUnavailable();
  const ResolvedGoal door = s.resolveGoal({.node_id = 6});
  ASSERT_TRUE(door.ok());
  EXPECT_EQ(s.graph().nodes[*door.node_index].label, "door");
}

TEST(SceneSession, PlansAndItsJsonMatchThePlanner) {
  SceneSession s(studyGraph());
  GridPlanner planner = GridPlanner::fromGraph(s.graph(), PlannerConfig{});
  const Eigen::Vector3d from(3.5, -0.5, 0);
  const ResolvedGoal door = s.resolveGoal({.node_id = 6});
  const PlanResult r = s.plan(from, door);
  const PlanResult expected = planToNode(planner, s.graph(), from, *s.graph().findNode(6));
  ASSERT_TRUE(r.success) << r.reason;
  EXPECT_EQ(r.waypoints, expected.waypoints);
  const nlohmann::json j = s.planJson(r, door);
  EXPECT_EQ(j["goal_node"], 6);
  EXPECT_EQ(j["goal_label"], "door");
  EXPECT_EQ(j["found"], true);
  const PlanResult jps = s.plan(from, s.resolveGoal({.point = Eigen::Vector3d(-1.5, 3.0, 0)}), SearchAlgorithm::Jps);
  EXPECT_EQ(jps.algorithm, "jps");
  EXPECT_NE(testing::inputErrorOf([&] { s.plan(from, s.resolveGoal({.node_id = 99})); }).find("no node with id 99"),
            std::string::npos);
}

TEST(SceneSession, CapabilitiesOffSayWhy) {
  OctreeGraph bare = studyGraph();
  for (auto& n : bare.nodes) n.visual_feature.clear(), n.caption_feature.clear();
  // The command line answers from labels; the server's rules need features.
  EXPECT_TRUE(SceneSession(bare).canQuery());
  SceneSession strict(bare, {.strict_capabilities = true});
  EXPECT_FALSE(strict.canQuery());
  EXPECT_EQ(strict.queryUnavailable(), "the graph has no node features");
  EXPECT_EQ(testing::inputErrorOf([&] { strict.ask("the chair"); }), "the graph has no node features");
  EXPECT_EQ(strict.resolveGoal({.text = "the chair"}).failure, F::QueryUnavailable);

  SceneSession off(studyGraph(), {.enable_query = false, .enable_plan = false});
  EXPECT_EQ(off.queryUnavailable(), "queries are off");
  EXPECT_EQ(off.planUnavailable(), "planning is off");
  EXPECT_EQ(testing::inputErrorOf([&] { off.planner(); }), "planning is off");

  PlannerConfig bad;
  bad.resolution = 1e-6;  // a grid far too large: building it fails, planning turns off
  SceneSession huge(studyGraph(), {.planner = bad});
  huge.buildPlanner();
  EXPECT_FALSE(huge.canPlan());
  EXPECT_FALSE(huge.planUnavailable().empty());
}


// query --json and POST /api/query give this one object.
TEST(SceneSession, AnswerJsonIsTheOneAnswerSchema) {
  const SceneSession s(studyGraph());
  const AskResult asked = s.ask("the chair nearest the door");
  ASSERT_TRUE(asked.understood) << asked.reason;
  const nlohmann::json j = s.answerJson("the chair nearest the door", asked.answer, "parser", 1);
  const nlohmann::json answer = toJson(asked.answer, 1);
  EXPECT_EQ(j["text"], "the chair nearest the door");
  EXPECT_EQ(j["understood"], true);
  EXPECT_EQ(j["plan"], answer["plan"]);
  EXPECT_EQ(j["answers"], answer["answers"]);
  ASSERT_EQ(j["answers"].size(), 1u);
  EXPECT_EQ(j["best"], 3);
  EXPECT_EQ(j["steps"], answer["steps"]);
  EXPECT_EQ(j["source"], "parser");
  EXPECT_EQ(j["encoder"]["name"], "hash-512");
  EXPECT_EQ(j["encoder"]["reason"], s.encoderReason());
  EXPECT_TRUE(s.answerJson("", Answer{}, "plan file")["best"].is_null());
}

}  // namespace
}  // namespace og
