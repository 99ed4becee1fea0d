#include "og/query/retrieval.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "og/core/error.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "og/query/graph_encoder.hpp"
#include "retrieval_scenes.hpp"
#include "testing.hpp"

namespace og {
namespace {

using retrieval_test::labelledInputs;
using retrieval_test::studyObjects;
using ::testing::HasSubstr;

class StudyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    encoder_ = new HashTextEncoder();
    graph_ = new OctreeGraph(buildOctreeGraph(labelledInputs(studyObjects(), *encoder_)));
  }
  static void TearDownTestSuite() {
    delete graph_;
    delete encoder_;
  }
  static std::uint32_t bestId(const Retriever& r, const std::string& utterance) {
    const QueryOutcome o = r.query(utterance);
    EXPECT_TRUE(o.ok()) << utterance << ": " << (o.ok() ? "" : o.failure().reason);
    if (!o.ok() || o.answer().empty()) return 0;
    return o.answer().best().id;
  }
  static HashTextEncoder* encoder_;
  static OctreeGraph* graph_;
};
HashTextEncoder* StudyTest::encoder_ = nullptr;
OctreeGraph* StudyTest::graph_ = nullptr;

TEST_F(StudyTest, TargetQueryRanksTheLabelMatchesFirst) {
  const Retriever r(*graph_, *encoder_);
  EXPECT_EQ(r.featureSource(), "0.7 visual + 0.3 caption");
  const QueryOutcome o = r.query("the chair");
  ASSERT_TRUE(o.ok());
  const Answer& a = o.answer();
  ASSERT_EQ(a.ranked.size(), graph_->nodes.size());
  std::set<std::uint32_t> first;
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a.ranked[k].label, "chair");
    EXPECT_TRUE(a.ranked[k].candidate);
    EXPECT_NEAR(a.ranked[k].score, 1.0f, 1e-5f);  // features are the label's embedding
    first.insert(a.ranked[k].id);
  }
  EXPECT_EQ(first, (std::set<std::uint32_t>{2, 3, 4, 5}));
  for (std::size_t k = 4; k < a.ranked.size(); ++k) {
    EXPECT_FALSE(a.ranked[k].candidate);
    EXPECT_LT(a.ranked[k].score, 0.95f);
    if (k > 4) {
      EXPECT_LE(a.ranked[k].score, a.ranked[k - 1].score);
    }
  }
  EXPECT_EQ(a.ranked[0].bbox.min(), graph_->nodes[*graph_->findNode(a.ranked[0].id)].bbox.min());
}

TEST_F(StudyTest, UnlabelledNounUsesTheTopScores) {
  const Retriever r(*graph_, *encoder_);
  // No node is labelled "office chair": the top scores within the margin are the chairs.
  const Answer a = r.execute(targetPlan("office chair"));
  ASSERT_GE(a.ranked.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a.ranked[k].label, "chair");
    EXPECT_TRUE(a.ranked[k].candidate);
  }
  EXPECT_FALSE(a.ranked[4].candidate);
  EXPECT_THAT(a.steps[0], HasSubstr("no node labelled 'office chair'"));
  // The score is the cosine of the text with 0.7 visual + 0.3 caption.
  const TextFeatures f = r.encodeNouns(targetPlan("office chair"));
  const auto& t = f.at("office chair");
  const GraphNode& chair = graph_->nodes[*graph_->findNode(a.ranked[0].id)];
  EXPECT_NEAR(a.ranked[0].score,
              0.7f * cosine(t, chair.visual_feature) + 0.3f * cosine(t, chair.caption_feature), 1e-5f);
}

TEST_F(StudyTest, EveryRelationHasItsKnownAnswer) {
  const Retriever r(*graph_, *encoder_);
  EXPECT_EQ(bestId(r, "the chair closest to the door"), 3u);
  EXPECT_EQ(bestId(r, "find the chair that is farthest from the door"), 2u);
  EXPECT_EQ(bestId(r, "choose the chair between the desk and the bookshelf"), 2u);
  EXPECT_EQ(bestId(r, "the cup on the table"), 13u);
  EXPECT_EQ(bestId(r, "select the cup on the desk"), 15u);
  EXPECT_EQ(bestId(r, "the table supporting the laptop"), 11u);
  EXPECT_EQ(bestId(r, "the table under the laptop"), 11u);
  EXPECT_EQ(bestId(r, "the ceiling light above the desk"), 16u);
  EXPECT_EQ(bestId(r, "the book below the ceiling light"), 10u);
  EXPECT_EQ(bestId(r, "the chair to the left of the desk"), 2u);
  EXPECT_EQ(bestId(r, "the chair to the right of the desk"), 3u);
  EXPECT_EQ(bestId(r, "the chair in front of the desk"), 4u);
  EXPECT_EQ(bestId(r, "the chair behind the desk"), 5u);
  EXPECT_EQ(bestId(r, "the cup next to the laptop"), 13u);
  EXPECT_EQ(bestId(r, "the book inside the bookshelf"), 9u);
  EXPECT_EQ(bestId(r, "the bookshelf that contains the book"), 7u);
  // "with a Y" alone is near: the object Y stands on or in is at surface distance 0
  EXPECT_EQ(bestId(r, "the table with the laptop"), 11u);
  EXPECT_EQ(bestId(r, "the table that has a cup"), 11u);
  EXPECT_EQ(bestId(r, "the bookshelf with a book"), 7u);
}

TEST_F(StudyTest, ChainsResolveTheAnchorFirst) {
  const Retriever r(*graph_, *encoder_);
  EXPECT_EQ(bestId(r, "the cup on the table closest to the door"), 13u);
  EXPECT_EQ(bestId(r, "the cup on the table supporting the laptop"), 13u);
  const Answer a = r.query("the cup on the table closest to the door").answer();
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.best().anchors.size(), 1u);
  EXPECT_EQ(graph_->nodes[a.best().anchors[0]].id, 11u);
  EXPECT_TRUE(a.best().holds);
  EXPECT_FLOAT_EQ(a.best().fit, 1.0f);
}

TEST_F(StudyTest, ConditionsJoinedByAndMustAllHold) {
  const Retriever r(*graph_, *encoder_);
  // Alone, "closest to the door" is cup 13 (on table 11) and chair 3; the predicate narrows
  // the candidates first, and "closest" ranks those that satisfy it.
  EXPECT_EQ(bestId(r, "the cup closest to the door"), 13u);
  EXPECT_EQ(bestId(r, "the cup closest to the door and on the desk"), 15u);
  EXPECT_EQ(bestId(r, "the cup on the desk, nearest the door"), 15u);
  EXPECT_EQ(bestId(r, "the chair closest to the door"), 3u);
  EXPECT_EQ(bestId(r, "the chair left of the desk and closest to the door"), 2u);
  EXPECT_EQ(bestId(r, "the chair that is closest to the door and in front of the desk"), 4u);
  const Answer a = r.query("the cup closest to the door and on the desk").answer();
  ASSERT_EQ(a.ranked.size(), 2u);
  EXPECT_EQ(a.ranked[0].id, 15u);
  EXPECT_TRUE(a.ranked[0].holds);  // on the desk, and the closest of those that are
  EXPECT_FALSE(a.ranked[1].holds);
  ASSERT_EQ(a.ranked[0].anchor_ids, (std::vector<std::uint32_t>{6, 1}));  // door, desk
  EXPECT_TRUE(a.notes.empty());
  EXPECT_THAT(a.steps.back(), HasSubstr("'cup' closest and on (1 of 2 satisfy every predicate; "
                                        "the others follow): #15 cup"));
  // The same plan as JSON.
  const Answer j = r.execute(planFromJson(nlohmann::json::parse(
      R"({"target":"cup","relation":"closest","anchors":["door"],
          "and":[{"relation":"on","anchors":["desk"]}]})")));
  EXPECT_EQ(j.best().id, 15u);
  // Each condition's anchors are resolved and explained on their own.
  EXPECT_THAT(a.steps[1], HasSubstr("anchor 'door': 1 node labelled 'door'"));
  EXPECT_THAT(a.steps[2], HasSubstr("and 1: anchor 'desk': 1 node labelled 'desk'"));
  // No cup is on a bookshelf: the best partial fit, with a note naming both relations.
  const Answer none = r.query("the cup on the bookshelf and closest to the door").answer();
  ASSERT_FALSE(none.empty());
  EXPECT_FALSE(none.best().holds);
  ASSERT_EQ(none.notes.size(), 1u);
  EXPECT_THAT(none.notes[0], HasSubstr("no 'cup' candidate satisfies 'on' and 'closest'"));
}

// Chair 2 touches the table, chair 3 stands 0.45 m from it but 0.29 m nearer the door, chair 4
// is nearest the door and away from the table; pillows lie on chairs 2 and 3.
TEST(Retrieval, TheClosestOfTheCandidatesThatSatisfyThePredicatesWins) {
  using V = Eigen::Vector3f;
  const std::vector<retrieval_test::StagedObject> objects{
      {1, "table", V(0, 0, 0), V(1, 1, 0.75f)},
      {2, "chair", V(1.0f, 0.3f, 0), V(1.45f, 0.75f, 0.9f)},
      {3, "chair", V(0.3f, 1.45f, 0), V(0.75f, 1.9f, 0.9f)},
      {4, "chair", V(4, 4, 0), V(4.45f, 4.45f, 0.9f)},
      {5, "door", V(5.95f, 5.95f, 0), V(6.05f, 6.05f, 2)},
      {6, "pillow", V(1.1f, 0.4f, 0.9f), V(1.35f, 0.65f, 1.0f)},
      {7, "pillow", V(0.4f, 1.55f, 0.9f), V(0.65f, 1.8f, 1.0f)},
  };
  HashTextEncoder enc;
  const OctreeGraph g = buildOctreeGraph(labelledInputs(objects, enc));
  const Retriever r(g, enc);
  // Chair 2 fits "next to the table" better, chair 3 "closest to the door" among those next to
  // it: a product of the two fits would pick chair 2.
  const Answer a = r.query("the chair next to the table and closest to the door").answer();
  ASSERT_EQ(a.ranked.size(), 3u);
  EXPECT_EQ(a.ranked[0].id, 3u);
  EXPECT_TRUE(a.ranked[0].holds);
  EXPECT_EQ(a.ranked[1].id, 2u);
  EXPECT_EQ(a.ranked[2].id, 4u);  // not next to the table: after the pool
  EXPECT_TRUE(a.notes.empty());
  EXPECT_GE(a.ranked[1].score, 0.5f);
  EXPECT_LT(a.ranked[2].score, 0.5f);
  EXPECT_EQ(r.query("the chair closest to the door").answer().best().id, 4u);
  // As a nested anchor the pool's best is the anchor that counts, weights at most 1.
  const Answer nested = r.execute(planFromJson(nlohmann::json::parse(
      R"({"target":"pillow","relation":"on","anchors":[{"target":"chair","relation":"near",
          "anchors":["table"],"and":[{"relation":"closest","anchors":["door"]}]}]})")));
  EXPECT_EQ(nested.best().id, 7u);
  for (const RankedNode& n : nested.ranked) EXPECT_LE(n.score, 1.0f) << n.id;
  // No chair is on the table: none satisfies every predicate, and the explanation says so.
  const Answer none = r.query("the chair on the table and closest to the door").answer();
  EXPECT_FALSE(none.best().holds);
  EXPECT_THAT(none.steps.back(), HasSubstr("(none satisfies every predicate)"));
}

TEST_F(StudyTest, LabelHeadsMatchKindsOfTheNounWhenAsked) {
  const Retriever plain(*graph_, *encoder_);
  EXPECT_THAT(plain.execute(targetPlan("light")).steps[0], HasSubstr("no node labelled 'light'"));
  RetrievalConfig config;
  config.match_label_heads = true;
  const Retriever heads(*graph_, *encoder_, config);
  // A ceiling light is a light: both are candidates by label, weight 1.
  const Answer a = heads.execute(targetPlan("light"));
  EXPECT_THAT(a.steps[0], HasSubstr("'light': 2 nodes labelled 'ceiling light' (for 'light')"));
  ASSERT_GE(a.ranked.size(), 2u);
  EXPECT_EQ(a.ranked[0].label, "ceiling light");
  EXPECT_EQ(a.ranked[1].label, "ceiling light");
  EXPECT_EQ(heads.query("the light above the desk").answer().best().id, 16u);
  // Word boundaries: a bookshelf is not a kind of "shelf"; a cup is not a kind of "up".
  EXPECT_THAT(heads.execute(targetPlan("shelf")).steps[0], HasSubstr("no node labelled 'shelf'"));
  EXPECT_THAT(heads.execute(targetPlan("up")).steps[0], HasSubstr("no node labelled 'up'"));
  EXPECT_THROW(loadConfig<RetrievalConfig>(nlohmann::json::parse(R"({"match_label_heads": 1})"),
                                           "r.json"),
               InputError);
}

TEST_F(StudyTest, RelationalScoresAndExplanation) {
  const Retriever r(*graph_, *encoder_);
  const Answer a = r.query("the chair closest to the door").answer();
  ASSERT_EQ(a.ranked.size(), 4u);  // the chair candidates only
  EXPECT_FLOAT_EQ(a.ranked[0].fit, 1.0f);
  EXPECT_TRUE(a.ranked[0].holds);
  for (std::size_t k = 1; k < a.ranked.size(); ++k) {
    EXPECT_LT(a.ranked[k].score, a.ranked[k - 1].score);
    EXPECT_FALSE(a.ranked[k].holds);
  }
  // Fit = exp(−(d − d_best) / distance_scale) with centre distances.
  const auto& n = graph_->nodes;
  const auto door = *graph_->findNode(6);
  const float d0 = (n[a.ranked[0].index].centre - n[door].centre).norm();
  const float d1 = (n[a.ranked[1].index].centre - n[door].centre).norm();
  EXPECT_NEAR(a.ranked[1].fit, std::exp(-(d1 - d0) / 0.5f), 1e-4f);
  ASSERT_EQ(a.steps.size(), 3u);
  EXPECT_THAT(a.steps[0], HasSubstr("'chair': 4 nodes labelled 'chair'"));
  EXPECT_THAT(a.steps[1], HasSubstr("anchor 'door': 1 node labelled 'door'"));
  EXPECT_THAT(a.steps[2], HasSubstr("'chair' closest: #3 chair score 1.000"));
  EXPECT_TRUE(a.notes.empty());
}

TEST_F(StudyTest, WorldFrameIsStatedAndFacingFallsBackWithANote) {
  const Retriever r(*graph_, *encoder_);
  const Answer world = r.query("the chair to the left of the desk").answer();
  EXPECT_THAT(world.steps.back(), HasSubstr("left"));
  bool stated = false;
  for (const auto& s : world.steps) stated |= s.find("frame: world") != std::string::npos;
  EXPECT_TRUE(stated);
  EXPECT_TRUE(world.notes.empty());
  const Answer facing = r.query("facing the front of the desk, pick the chair to its right").answer();
  EXPECT_EQ(facing.best().id, 3u);  // world right
  ASSERT_EQ(facing.notes.size(), 1u);
  EXPECT_THAT(facing.notes[0], HasSubstr("records no front for #1 desk"));
}

TEST_F(StudyTest, FacingUsesTheRecordedFront) {
  OctreeGraph g = *graph_;
  g.metadata = R"({"node_fronts": {"1": [1, 0, 0]}})";  // the desk faces +x
  const Retriever r(g, *encoder_);
  ASSERT_TRUE(r.frontOf(*g.findNode(1)).has_value());
  // The viewer stands at +x looking −x: their right is +y.
  EXPECT_EQ(bestId(r, "facing the front of the desk, pick the chair to its right"), 5u);
  EXPECT_EQ(bestId(r, "facing the front of the desk, pick the chair to its left"), 4u);
  EXPECT_EQ(bestId(r, "facing the front of the desk, the chair in front of it"), 3u);
  EXPECT_EQ(bestId(r, "facing the front of the desk, the chair behind it"), 2u);
  const Answer a = r.query("facing the front of the desk, pick the chair to its right").answer();
  EXPECT_TRUE(a.notes.empty());
  EXPECT_TRUE(a.best().holds);
}

TEST_F(StudyTest, UnsatisfiedRelationIsSaid) {
  const Retriever r(*graph_, *encoder_);
  const Answer a = r.query("the chair on the laptop").answer();
  ASSERT_FALSE(a.empty());
  EXPECT_FALSE(a.best().holds);
  EXPECT_LT(a.best().fit, 0.5f);
  ASSERT_EQ(a.notes.size(), 1u);
  EXPECT_THAT(a.notes[0], HasSubstr("no 'chair' candidate satisfies 'on'"));
}

TEST_F(StudyTest, NotUnderstoodAndInvalidPlans) {
  const Retriever r(*graph_, *encoder_);
  const QueryOutcome o = r.query("the chair the desk");
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.failure().reason, "no relation word found between 'chair' and 'desk'");
  EXPECT_THROW(o.answer(), std::logic_error);
  QueryPlan bad = relationPlan("chair", QueryRelation::Between, {targetPlan("desk")});
  try {
    r.execute(bad);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("'between' needs 2 anchors"));
  }
}

TEST_F(StudyTest, PreEncodedFeaturesGiveTheSameAnswer) {
  const Retriever r(*graph_, *encoder_);
  const QueryPlan plan = r.parser().parse("the cup on the table closest to the door").plan();
  const TextFeatures f = r.encodeNouns(plan);
  EXPECT_EQ(f.size(), 3u);  // cup, table, door
  const Answer a = r.execute(plan, f), b = r.execute(plan);
  ASSERT_EQ(a.ranked.size(), b.ranked.size());
  for (std::size_t k = 0; k < a.ranked.size(); ++k) {
    EXPECT_EQ(a.ranked[k].id, b.ranked[k].id);
    EXPECT_EQ(a.ranked[k].score, b.ranked[k].score);
  }
  const nlohmann::json j = toJson(a, 1);
  EXPECT_EQ(j["answers"].size(), 1u);
  EXPECT_EQ(j["answers"][0]["id"], 13);
  EXPECT_EQ(j["answers"][0]["anchor_ids"], nlohmann::json::array({11}));
  EXPECT_EQ(j["answers"][0]["anchors"], nlohmann::json::array({*graph_->findNode(11)}));
  EXPECT_EQ(j["plan"], toJson(plan));
  EXPECT_EQ(j["answers"][0]["bbox"]["min"][2], 0.75);
}

// A 5 × 4 m room: chair 5 in the corner at (0, 0), chair 6 in the middle, chair 7 against the
// middle of the back wall, chair 8 in the corner at (5, 4) beside the window.
TEST(Retrieval, CornerAndMiddleAreMeasuredFromTheWalls) {
  using V = Eigen::Vector3f;
  const auto bestId = [](const Retriever& r, const std::string& utterance) -> std::uint32_t {
    const QueryOutcome o = r.query(utterance);
    EXPECT_TRUE(o.ok()) << utterance;
    return o.ok() && !o.answer().empty() ? o.answer().best().id : 0;
  };
  std::vector<retrieval_test::StagedObject> objects = retrieval_test::roomWalls();
  objects.insert(objects.end(), {{5, "chair", V(0.05f, 0.05f, 0), V(0.5f, 0.5f, 0.9f)},
                                 {6, "chair", V(2.3f, 1.8f, 0), V(2.75f, 2.25f, 0.9f)},
                                 {7, "chair", V(2.3f, 3.5f, 0), V(2.75f, 3.95f, 0.9f)},
                                 {8, "chair", V(4.45f, 3.45f, 0), V(4.9f, 3.9f, 0.9f)},
                                 {9, "window", V(4.95f, 2.8f, 1), V(5, 3.8f, 2)}});
  HashTextEncoder enc;
  const OctreeGraph g = buildOctreeGraph(labelledInputs(objects, enc));
  const Retriever r(g, enc);
  const Answer corner = r.query("the chair in the corner").answer();
  ASSERT_EQ(corner.ranked.size(), 4u);
  EXPECT_EQ(corner.best().id, 5u);
  EXPECT_TRUE(corner.best().holds);
  EXPECT_TRUE(corner.best().anchors.empty());
  EXPECT_EQ(corner.ranked[1].id, 8u);  // in the other corner, 0.05 m farther from its walls
  EXPECT_FALSE(corner.ranked[1].holds);
  EXPECT_TRUE(corner.notes.empty());
  EXPECT_THAT(corner.steps[1], HasSubstr("walls: 4 nodes labelled 'wall'"));
  EXPECT_THAT(corner.steps[2], HasSubstr("#5 chair 0.05 m; #8 chair 0.10 m; #6 chair 2.25 m"));
  EXPECT_THAT(corner.steps[3], HasSubstr("fit 1.000 to the walls, holds"));
  EXPECT_EQ(bestId(r, "the chair in the middle of the room"), 6u);
  // the corner by the window: the pool of chairs in a corner's reach, the nearest the window
  EXPECT_EQ(bestId(r, "the chair in the corner next to the window"), 8u);
  EXPECT_EQ(bestId(r, "the chair closest to the window"), 8u);
  // the walls are the nodes labelled wall even when candidates do not go by labels
  RetrievalConfig scores_only;
  scores_only.use_labels = false;
  const Answer by_score = Retriever(g, enc, scores_only).query("the chair in the corner").answer();
  EXPECT_THAT(by_score.steps[1], HasSubstr("walls: 4 nodes labelled 'wall'"));
  EXPECT_TRUE(by_score.notes.empty());
  // the walls are gathered once; every query that uses them names them
  EXPECT_THAT(r.query("the chair in the corner").answer().steps[1],
              HasSubstr("walls: 4 nodes labelled 'wall'"));
  // Without walls every chair fits alike, and a note says why.
  std::vector<retrieval_test::StagedObject> bare(objects.begin() + 4, objects.end());
  const OctreeGraph no_walls = buildOctreeGraph(labelledInputs(bare, enc));
  const Retriever nr(no_walls, enc);
  const Answer a = nr.query("the chair in the corner").answer();
  ASSERT_EQ(a.ranked.size(), 4u);
  EXPECT_FALSE(a.best().holds);
  for (const RankedNode& n : a.ranked) EXPECT_FLOAT_EQ(n.fit, 1.0f) << n.id;
  ASSERT_FALSE(a.notes.empty());
  EXPECT_THAT(a.notes[0], HasSubstr("no node is labelled 'wall'"));
}

TEST(Retrieval, CaptionWeightAndVisualOnly) {
  HashTextEncoder enc;
  auto feature = [&](const std::string& t) {
    const FeatureMatrix m = enc.encode({t});
    return std::vector<float>(m.row(0).begin(), m.row(0).end());
  };
  std::vector<NodeInput> inputs{staged::object("chair", {0, 0, 0}, {1, 1, 1})};
  inputs[0].visual_feature = feature("chair");
  inputs[0].caption_feature = feature("a wooden table");
  const OctreeGraph g = buildOctreeGraph(inputs);
  const Retriever r(g, enc);
  const auto t = feature("chair");
  const float expected = 0.7f + 0.3f * cosine(t, feature("a wooden table"));
  EXPECT_NEAR(r.scores(t)[0], expected, 1e-5f);
  RetrievalConfig c;
  c.visual_weight = 1.0;
  EXPECT_NEAR(Retriever(g, enc, c).scores(t)[0], 1.0f, 1e-5f);

  inputs[0].caption_feature.clear();
  const OctreeGraph visual_only = buildOctreeGraph(inputs);
  const Retriever v(visual_only, enc);
  EXPECT_EQ(v.featureSource(), "visual (the graph has no caption features)");
  EXPECT_NEAR(v.scores(t)[0], 1.0f, 1e-5f);
}

TEST(Retrieval, GraphWithoutFeaturesScoresLabels) {
  HashTextEncoder enc;
  std::vector<NodeInput> inputs{staged::object("lamp", {0, 0, 0}, {1, 1, 1}),
                                staged::object("bed", {2, 0, 0}, {3, 1, 1})};
  const OctreeGraph g = buildOctreeGraph(inputs);
  const Retriever r(g, enc);
  EXPECT_EQ(r.featureSource(), "label embeddings (the graph has no features)");
  const Answer a = r.execute(targetPlan("lamps"));  // plural matches the label
  EXPECT_EQ(a.best().label, "lamp");
  EXPECT_NEAR(a.best().score, 1.0f, 1e-5f);
}

TEST(Retrieval, DimensionMismatchIsAClearError) {
  HashTextEncoder enc;  // 512-d
  std::vector<NodeInput> inputs{staged::object("lamp", {0, 0, 0}, {1, 1, 1}, 16, 1)};
  const OctreeGraph g = buildOctreeGraph(inputs);
  try {
    Retriever r(g, enc);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("visual features are 16-d but the text encoder 'hash-512' "
                                    "gives 512-d"));
  }
}

TEST(Retrieval, ConfigValidation) {
  RetrievalConfig c;
  EXPECT_NO_THROW(c.validate());
  c.distance = "manhattan";
  EXPECT_THROW(c.validate(), ConfigError);
  c = {};
  c.visual_weight = 1.5;
  EXPECT_THROW(c.validate(), ConfigError);
  const auto loaded = loadConfig<RetrievalConfig>(nlohmann::json{{"max_candidates", 3}}, "x.json");
  EXPECT_EQ(loaded.max_candidates, 3);
  EXPECT_THROW(loadConfig<RetrievalConfig>(nlohmann::json{{"nope", 1}}, "x.json"), InputError);
  HashTextEncoder enc;
  const OctreeGraph empty;
  c = {};
  c.max_candidates = 0;
  EXPECT_THROW(Retriever(empty, enc, c), InputError);
}

TEST(Retrieval, EmptyGraphAnswersNothing) {
  HashTextEncoder enc;
  const OctreeGraph empty;
  const Retriever r(empty, enc);
  const Answer a = r.query("the lamp next to the bed").answer();
  EXPECT_TRUE(a.empty());
  EXPECT_THROW(a.best(), std::logic_error);
  EXPECT_THAT(a.notes, ::testing::Contains(std::string("the graph has no nodes")));
}

TEST(Retrieval, SplitAnchorCountsAsOne) {
  // A bed split in two nodes: "closest to the bed" is closest to either part.
  HashTextEncoder enc;
  const std::vector<retrieval_test::StagedObject> objects{
      {1, "bed", {0, 0, 0}, {1, 2, 0.5f}},
      {2, "bed", {1, 0, 0}, {2, 2, 0.5f}},
      {3, "lamp", {2.2f, 0, 0}, {2.4f, 0.2f, 1}},
      {4, "lamp", {-1.5f, 0, 0}, {-1.3f, 0.2f, 1}},
  };
  const OctreeGraph g = buildOctreeGraph(labelledInputs(objects, enc));
  const Retriever r(g, enc);
  const Answer a = r.query("the lamp closest to the bed").answer();
  EXPECT_EQ(a.best().id, 3u);
  ASSERT_EQ(a.best().anchors.size(), 1u);
  EXPECT_EQ(g.nodes[a.best().anchors[0]].id, 2u);
}

TEST(Retrieval, SizeWordsPickTheExtremeBoxAmongTheCandidates) {
  // Chair volumes 0.225, 0.288, 0.192 m³, heights 0.9, 0.8, 1.2 m; two pillows on the bed
  // (0.018 and 0.09 m³) and a smaller one on the floor (0.004 m³).
  HashTextEncoder enc;
  const std::vector<retrieval_test::StagedObject> objects{
      {1, "chair", {0, 0, 0}, {0.5f, 0.5f, 0.9f}},
      {2, "chair", {2, 0, 0}, {2.6f, 0.6f, 0.8f}},
      {3, "chair", {4, 0, 0}, {4.4f, 0.4f, 1.2f}},
      {4, "bed", {0, 5, 0}, {2, 7, 0.5f}},
      {5, "pillow", {0.2f, 5.2f, 0.5f}, {0.5f, 5.5f, 0.7f}},
      {6, "pillow", {1, 5.2f, 0.5f}, {1.6f, 5.8f, 0.75f}},
      {7, "pillow", {4, 5, 0}, {4.2f, 5.2f, 0.1f}},
  };
  const OctreeGraph g = buildOctreeGraph(labelledInputs(objects, enc));
  const Retriever r(g, enc);
  const Answer largest = r.query("the largest chair").answer();
  EXPECT_EQ(largest.best().id, 2u);
  EXPECT_NEAR(largest.best().score, 1.0f, 1e-5f);
  EXPECT_TRUE(largest.best().holds);
  ASSERT_GE(largest.ranked.size(), 3u);
  EXPECT_EQ(largest.ranked[1].id, 1u);
  EXPECT_NEAR(largest.ranked[1].score, std::cbrt(0.225f / 0.288f), 1e-3f);  // sizes, not volumes
  EXPECT_FALSE(largest.ranked[1].holds);
  EXPECT_EQ(r.query("the tallest chair").answer().best().id, 3u);
  EXPECT_EQ(r.query("the smallest chair").answer().best().id, 3u);
  EXPECT_EQ(r.query("the shortest chair").answer().best().id, 2u);
  EXPECT_EQ(r.query("the smallest pillow").answer().best().id, 7u);
  // With a relation the extreme is taken among the targets it holds for: the floor pillow is
  // smaller, but not on the bed.
  const Answer on_bed = r.query("the smallest pillow on the bed").answer();
  EXPECT_EQ(on_bed.best().id, 5u);
  EXPECT_TRUE(on_bed.best().holds);
  ASSERT_GE(on_bed.ranked.size(), 2u);
  EXPECT_EQ(on_bed.ranked[1].id, 6u);
  EXPECT_NEAR(on_bed.ranked[1].score, on_bed.best().score * std::cbrt(0.018f / 0.09f), 1e-3f);
  // A sized anchor weights its candidates by the same fit: the lamp over the largest chair.
  std::vector<retrieval_test::StagedObject> with_lamps = objects;
  with_lamps.push_back({8, "lamp", {0.1f, 0.1f, 1.5f}, {0.3f, 0.3f, 1.7f}});
  with_lamps.push_back({9, "lamp", {2.2f, 0.2f, 1.5f}, {2.4f, 0.4f, 1.7f}});
  with_lamps.push_back({10, "lamp", {4.1f, 0.1f, 1.5f}, {4.3f, 0.3f, 1.7f}});
  const OctreeGraph gl = buildOctreeGraph(labelledInputs(with_lamps, enc));
  const Retriever rl(gl, enc);
  EXPECT_EQ(rl.query("the lamp above the largest chair").answer().best().id, 9u);
  EXPECT_EQ(rl.query("the lamp above the smallest chair").answer().best().id, 10u);
}

TEST(Retrieval, ASizeAmongTheTargetsARelationHoldsForRanksThemFirst) {
  // Chairs 2 and 3 stand next to the table (chair 2 nearer, so its relation fit is higher);
  // chair 3 is the larger of the two; chair 4, the largest, stands 3 m away.
  HashTextEncoder enc;
  const std::vector<retrieval_test::StagedObject> objects{
      {1, "table", {0, 0, 0}, {1, 1, 0.75f}},
      {2, "chair", {1.1f, 0, 0}, {1.5f, 0.4f, 0.8f}},
      {3, "chair", {1.4f, 0.5f, 0}, {2.0f, 1.1f, 0.9f}},
      {4, "chair", {4, 0, 0}, {5, 1, 1.2f}},
      {5, "rug", {0, 3, 0}, {2, 4, 0}},  // flat: a box with no height
      {6, "rug", {3, 3, 0}, {4, 4, 0.02f}},
  };
  const OctreeGraph g = buildOctreeGraph(labelledInputs(objects, enc));
  const Retriever r(g, enc);
  const Answer near_table = r.query("the largest chair next to the table").answer();
  EXPECT_EQ(near_table.best().id, 3u);
  EXPECT_TRUE(near_table.best().holds);
  EXPECT_TRUE(near_table.notes.empty()) << near_table.notes.front();
  ASSERT_GE(near_table.ranked.size(), 3u);
  EXPECT_EQ(near_table.ranked[1].id, 2u);
  EXPECT_EQ(near_table.ranked[2].id, 4u);
  // A flat box counts as 1 cm thick: the flat rug is the smaller, the other keeps a score.
  const Answer rug = r.query("the smallest rug").answer();
  EXPECT_EQ(rug.best().id, 5u);
  ASSERT_GE(rug.ranked.size(), 2u);
  EXPECT_GT(rug.ranked[1].score, 0.1f);
}

TEST(Retrieval, EachGuessAtAnUnlabelledAnchorRanksTheTargetsOnItsOwn) {
  // No node is labelled "cup": the anchor guesses are a candle whose features are the cup's
  // (score 1) and a table that scores 0.95 (weight exp(−0.05 / 0.05) = 0.37). Chair 3 is the
  // chair closest to the candle (2 m); chair 4 stands 0.9 m from the table. "Closest" compares
  // chairs for one guess, so chair 3 wins; ranked over all pairs, chair 4's short distance to
  // the weaker guess would win.
  HashTextEncoder enc;
  const std::vector<retrieval_test::StagedObject> objects{
      {1, "candle", {0, 0, 0.7f}, {0.1f, 0.1f, 0.8f}},
      {2, "table", {5, 0, 0}, {6, 1, 0.75f}},
      {3, "chair", {1.8f, -0.2f, 0}, {2.3f, 0.3f, 0.9f}},
      {4, "chair", {6.2f, 0.2f, 0}, {6.6f, 0.6f, 0.9f}},
  };
  std::vector<NodeInput> inputs = labelledInputs(objects, enc);
  const FeatureMatrix m = enc.encode({"cup", "table"});
  const auto row = [&](std::size_t i) {
    const auto r = m.row(i);
    return Eigen::VectorXf(Eigen::Map<const Eigen::VectorXf>(r.data(), static_cast<Eigen::Index>(r.size())));
  };
  const Eigen::VectorXf cup = row(0);
  Eigen::VectorXf table = row(1);
  table = (table - table.dot(cup) * cup).normalized();
  const Eigen::VectorXf cupish = 0.95f * cup + std::sqrt(1.0f - 0.95f * 0.95f) * table;
  inputs[0].visual_feature.assign(cup.data(), cup.data() + cup.size());
  inputs[1].visual_feature.assign(cupish.data(), cupish.data() + cupish.size());
  for (int k : {0, 1}) inputs[k].caption_feature = inputs[k].visual_feature;
  const OctreeGraph g = buildOctreeGraph(inputs);

  const Retriever r(g, enc);
  const Answer a = r.query("the chair closest to the cup").answer();
  ASSERT_GE(a.steps.size(), 2u);
  EXPECT_THAT(a.steps[1], HasSubstr("no node labelled 'cup'"));
  EXPECT_EQ(a.best().id, 3u);
  ASSERT_EQ(a.best().anchors.size(), 1u);
  EXPECT_EQ(g.nodes[a.best().anchors[0]].id, 1u);
  EXPECT_NEAR(a.best().score, 1.0f, 1e-5f);
  EXPECT_NEAR(a.ranked[1].score, std::exp(-1.0f), 1e-3f);  // chair 4: the table's weight × 1

  RetrievalConfig overall;
  overall.fit_per_guess = false;
  EXPECT_EQ(Retriever(g, enc, overall).query("the chair closest to the cup").answer().best().id, 4u);

  // Nodes that carry the label are ranked together: with both labelled "cup", the chair
  // nearest either of them wins (ranked per node, both chairs would fit 1).
  std::vector<NodeInput> labelled = labelledInputs(objects, enc);
  for (int k : {0, 1}) {
    labelled[k].label = "cup";
    labelled[k].visual_feature = inputs[0].visual_feature;
    labelled[k].caption_feature = inputs[0].visual_feature;
  }
  const OctreeGraph cups = buildOctreeGraph(labelled);
  const Answer b = Retriever(cups, enc).query("the chair closest to the cup").answer();
  EXPECT_THAT(b.steps[1], HasSubstr("2 nodes labelled 'cup'"));
  EXPECT_EQ(b.best().id, 4u);
  EXPECT_LT(b.ranked[1].score, 0.5f);
}

TEST(Retrieval, CanonicalNoun) {
  EXPECT_EQ(canonicalNoun("Office Chairs"), "office chair");
  EXPECT_EQ(canonicalNoun("  book-shelves "), "book shelf");
  EXPECT_EQ(canonicalNoun(""), "");
}

TEST(GraphEncoder, RecordedNameAndKinds) {
  OctreeGraph g;
  EXPECT_EQ(recordedEncoderName(g), "");
  g.metadata = R"({"encoder": "hash-64"})";
  EXPECT_EQ(recordedEncoderName(g), "hash-64");
  g.metadata = R"({"perception": {"text_encoder": "table:scannet200_text_features_vitb"}})";
  EXPECT_EQ(recordedEncoderName(g), "table:scannet200_text_features_vitb");
  EXPECT_EQ(encoderKindFromName("hash-512"), TextEncoderKind::Hash);
  EXPECT_EQ(encoderKindFromName("table:scannet200_text_features_vitb"), TextEncoderKind::ClipTable);
  EXPECT_EQ(encoderKindFromName("torchscript:ViT-H"), std::nullopt);

  // A recorded hash-64 builds a 64-d hash encoder that fits 64-d features.
  HashTextEncoder e64(HashTextEncoderConfig{.dim = 64});
  std::vector<NodeInput> in{staged::object("lamp", {0, 0, 0}, {1, 1, 1})};
  const FeatureMatrix f = e64.encode({"lamp"});
  in[0].visual_feature.assign(f.row(0).begin(), f.row(0).end());
  OctreeGraph graph = buildOctreeGraph(in);
  graph.metadata = R"({"encoder": "hash-64"})";
  const GraphEncoder chosen = textEncoderForGraph(graph, TextEncoderKind::Auto, "/nonexistent");
  EXPECT_EQ(chosen.encoder->name(), "hash-64");
  EXPECT_EQ(chosen.reason, "recorded in the graph metadata");
  // Not recorded: no 64-d candidate.
  graph.metadata = "{}";
  EXPECT_THROW(textEncoderForGraph(graph, TextEncoderKind::Auto, "/nonexistent"), InputError);
  // Asked for a 512-d encoder on 64-d features.
  try {
    textEncoderForGraph(graph, TextEncoderKind::Hash, "/nonexistent");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("node features are 64-d but the text encoder 'hash-512'"));
  }
  graph.metadata = R"({"encoder": "torchscript:ViT-H"})";
  EXPECT_THROW(textEncoderForGraph(graph, TextEncoderKind::Auto, "/nonexistent"), InputError);
}

// eval retrieval over a folder of builds: one encoder per recorded name, each graph still checked.
TEST(GraphEncoder, TheCacheBuildsOneEncoderPerRecordedName) {
  HashTextEncoder e64(HashTextEncoderConfig{.dim = 64});
  std::vector<NodeInput> in{staged::object("lamp", {0, 0, 0}, {1, 1, 1})};
  const FeatureMatrix f = e64.encode({"lamp"});
  in[0].visual_feature.assign(f.row(0).begin(), f.row(0).end());
  OctreeGraph a = buildOctreeGraph(in), b = a, other = buildOctreeGraph({staged::object("lamp", {0, 0, 0}, {1, 1, 1})});
  a.metadata = b.metadata = R"({"encoder": "hash-64"})";
  GraphEncoderCache cache(TextEncoderKind::Auto, "/nonexistent");
  const TextEncoder* first = cache.forGraph(a).encoder.get();
  EXPECT_EQ(cache.forGraph(b).encoder.get(), first);
  EXPECT_EQ(cache.built(), 1u);
  EXPECT_EQ(cache.forGraph(b).reason, "recorded in the graph metadata");
  // The same name on features of another dimension is refused, as textEncoderForGraph refuses it.
  OctreeGraph wrong = buildOctreeGraph({staged::object("lamp", {0, 0, 0}, {1, 1, 1})});
  wrong.nodes[0].visual_feature.assign(32, 0.1f);
  wrong.metadata = a.metadata;
  EXPECT_THROW(cache.forGraph(wrong), InputError);
  // A graph that records nothing gets its own choice.
  EXPECT_EQ(cache.forGraph(other).encoder->name(), "hash-512");
  EXPECT_EQ(cache.built(), 2u);
  // A requested kind is one encoder for every graph.
  GraphEncoderCache hash(TextEncoderKind::Hash, "/nonexistent");
  EXPECT_EQ(hash.forGraph(other).encoder.get(), hash.forGraph(other).encoder.get());
  EXPECT_EQ(hash.built(), 1u);
}

TEST(GraphEncoder, AutoPicksTheEncoderTheFeaturesAgreeWith) {
  OG_REQUIRE_DATA("clip/scannet200_text_features_vitb.npy");
  const auto clip = makeTextEncoder(TextEncoderKind::ClipTable, testing::dataDir());
  HashTextEncoder hash;
  for (const TextEncoder* enc : {static_cast<const TextEncoder*>(clip.get()),
                                 static_cast<const TextEncoder*>(&hash)}) {
    const OctreeGraph g = buildOctreeGraph(labelledInputs(studyObjects(), *enc));
    const GraphEncoder chosen = textEncoderForGraph(g, TextEncoderKind::Auto, testing::dataDir());
    EXPECT_EQ(chosen.encoder->name(), enc->name());
    EXPECT_THAT(chosen.reason, HasSubstr("agree best"));
  }
}

TEST(Retrieval, ClipTableSynonymsMatchLabels) {
  OG_REQUIRE_DATA("clip/scannet200_text_features_vitb.npy");
  const auto clip = makeTextEncoder(TextEncoderKind::ClipTable, testing::dataDir());
  const std::vector<retrieval_test::StagedObject> objects{
      {1, "couch", {0, 0, 0}, {2, 1, 0.8f}},
      {2, "couch", {4, 0, 0}, {6, 1, 0.8f}},
      {3, "tv", {5, 3, 0.5f}, {6, 3.1f, 1.2f}},
  };
  const OctreeGraph g = buildOctreeGraph(labelledInputs(objects, *clip));
  const Retriever r(g, *clip);
  // "sofa" is the table's alias of "couch": both couches are candidates by label.
  const Answer a = r.query("the sofa closest to the television").answer();
  EXPECT_EQ(a.best().id, 2u);
  EXPECT_THAT(a.steps[0], HasSubstr("2 nodes labelled 'couch' (for 'sofa')"));
  const QueryOutcome unknown = r.query("the banana next to the tv");
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.failure().reason, HasSubstr("banana"));
}

}  // namespace
}  // namespace og
