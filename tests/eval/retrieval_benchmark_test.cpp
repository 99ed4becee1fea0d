#include "og/eval/retrieval_benchmark.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "og/core/error.hpp"
#include "og/io/npy.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "../query/retrieval_scenes.hpp"
#include "testing.hpp"

namespace og {
namespace {

using retrieval_test::labelledInputs;
using retrieval_test::studyObjects;
using retrieval_test::StagedObject;
using ::testing::HasSubstr;

/// The staged objects as benchmark ground truth (support from geometry).
GroundTruthScene groundTruthOf(const std::vector<StagedObject>& objects, const std::string& name = "staged") {
  GroundTruthScene scene;
  scene.name = name;
  scene.source = name;
  for (const auto& o : objects) scene.objects.push_back({o.id, o.label, Box3f(o.lo, o.hi), 0});
  return scene;
}

std::map<std::string, int> classCounts(const GroundTruthScene& scene) {
  std::map<std::string, int> n;
  for (const auto& o : scene.objects) ++n[canonicalNoun(o.label)];
  return n;
}

const GroundTruthObject& objectById(const GroundTruthScene& scene, std::uint32_t id) {
  for (const auto& o : scene.objects)
    if (o.id == id) return o;
  throw std::runtime_error("no object " + std::to_string(id));
}

// Every query: the target's class has distractors (exactly its other instances), anchors are of
// unique classes other than the target's, and the utterance parses back to the plan.
void expectValid(const GroundTruthScene& scene, const std::vector<BenchmarkQuery>& queries) {
  const auto counts = classCounts(scene);
  const QueryParser parser(sceneClassNames(scene));
  for (const auto& q : queries) {
    SCOPED_TRACE(q.utterance);
    const auto& target = objectById(scene, q.target_id);
    EXPECT_EQ(q.plan.target, target.label);
    EXPECT_EQ(q.plan.relation, q.relation);
    EXPECT_GE(counts.at(canonicalNoun(target.label)), 2);
    std::set<std::uint32_t> expected;
    for (const auto& o : scene.objects)
      if (o.id != target.id && canonicalNoun(o.label) == canonicalNoun(target.label))
        expected.insert(o.id);
    EXPECT_EQ(std::set<std::uint32_t>(q.distractor_ids.begin(), q.distractor_ids.end()), expected);
    ASSERT_EQ(q.anchor_ids.size(), static_cast<std::size_t>(anchorCount(q.relation)));
    for (std::size_t k = 0; k < q.anchor_ids.size(); ++k) {
      const auto& a = objectById(scene, q.anchor_ids[k]);
      EXPECT_EQ(counts.at(canonicalNoun(a.label)), 1);
      EXPECT_NE(canonicalNoun(a.label), canonicalNoun(target.label));
      EXPECT_EQ(q.plan.anchors[k].target, a.label);
    }
    const ParseResult parsed = parser.parse(q.utterance);
    ASSERT_TRUE(parsed.ok()) << parsed.failure().reason;
    EXPECT_EQ(parsed.plan(), q.plan);
  }
}

TEST(QueryGenerator, StudyQueriesAreValidAndDeterministic) {
  const GroundTruthScene scene = groundTruthOf(studyObjects());
  QueryGeneratorConfig config;
  config.seed = 3;
  const auto a = generateQueries(scene, config), b = generateQueries(scene, config);
  ASSERT_FALSE(a.empty());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].utterance, b[k].utterance);
    EXPECT_EQ(a[k].target_id, b[k].target_id);
  }
  expectValid(scene, a);
  // Known members: the chair nearest the door, the cup on the table beside the laptop.
  auto has = [&](QueryRelation r, std::uint32_t target, std::uint32_t anchor) {
    return std::any_of(a.begin(), a.end(), [&](const BenchmarkQuery& q) {
      return q.relation == r && q.target_id == target && q.anchor_ids[0] == anchor;
    });
  };
  EXPECT_TRUE(has(QueryRelation::Closest, 3, 6));
  EXPECT_TRUE(has(QueryRelation::Farthest, 2, 6));
  EXPECT_TRUE(has(QueryRelation::Left, 2, 1));
  EXPECT_TRUE(has(QueryRelation::Behind, 5, 1));
  EXPECT_TRUE(has(QueryRelation::On, 15, 1));     // the cup on the desk
  EXPECT_TRUE(has(QueryRelation::Near, 13, 14));  // the cup next to the laptop
  EXPECT_TRUE(has(QueryRelation::Above, 16, 1));  // the ceiling light above the desk
}

TEST(QueryGenerator, RelationsTakeTurnsAndCapsApply) {
  const GroundTruthScene scene = groundTruthOf(studyObjects());
  QueryGeneratorConfig config;
  config.max_per_relation = 1;
  const auto one = generateQueries(scene, config);
  std::set<QueryRelation> seen;
  for (const auto& q : one) EXPECT_TRUE(seen.insert(q.relation).second) << q.utterance;
  config = {};
  config.max_queries = 4;
  const auto four = generateQueries(scene, config);
  ASSERT_EQ(four.size(), 4u);
  EXPECT_EQ(four[0].relation, QueryRelation::Closest);
  EXPECT_EQ(four[1].relation, QueryRelation::Farthest);
  config = {};
  config.relations = {"sideways"};
  EXPECT_THROW(generateQueries(scene, config), InputError);
}

// A 5 × 4 m room: chair 5 in a corner, chair 6 in the middle, chair 7 against the back wall.
TEST(QueryGenerator, CornerAndMiddleQueriesComeFromTheWalls) {
  using V = Eigen::Vector3f;
  std::vector<StagedObject> objects = retrieval_test::roomWalls();
  objects.insert(objects.end(), {{5, "chair", V(0.05f, 0.05f, 0), V(0.5f, 0.5f, 0.9f)},
                                 {6, "chair", V(2.3f, 1.8f, 0), V(2.75f, 2.25f, 0.9f)},
                                 {7, "chair", V(2.3f, 3.5f, 0), V(2.75f, 3.95f, 0.9f)}});
  const GroundTruthScene scene = groundTruthOf(objects);
  QueryGeneratorConfig config;
  config.relations = {"corner", "middle"};
  const auto queries = generateQueries(scene, config);
  ASSERT_EQ(queries.size(), 2u);
  EXPECT_EQ(queries[0].relation, QueryRelation::Corner);
  EXPECT_EQ(queries[0].target_id, 5u);
  EXPECT_EQ(queries[1].relation, QueryRelation::Middle);
  EXPECT_EQ(queries[1].target_id, 6u);
  expectValid(scene, queries);
  // The default set has neither: the figures of the Sr3D relations stay as they were.
  for (const auto& q : generateQueries(scene, QueryGeneratorConfig{}))
    EXPECT_FALSE(isRoomRelation(q.relation)) << q.utterance;
  // A chair 0.2 m nearer the corner than chair 5 is within the margin: no corner query.
  std::vector<StagedObject> close = objects;
  close.push_back({8, "chair", V(4.3f, 0.05f, 0), V(4.75f, 0.5f, 0.9f)});
  const auto fewer = generateQueries(groundTruthOf(close), config);
  ASSERT_EQ(fewer.size(), 1u);
  EXPECT_EQ(fewer[0].relation, QueryRelation::Middle);
  // On the graph of the ground truth both are answered.
  HashTextEncoder enc;
  const OctreeGraph graph = buildOctreeGraph(labelledInputs(objects, enc));
  const RetrievalEvaluation ev = evaluateRetrieval(Retriever(graph, enc), scene, queries);
  EXPECT_EQ(ev.overall.hits_025, 2u);
}

TEST(QueryGenerator, SeedsChangeTheSelection) {
  const GroundTruthScene scene = groundTruthOf(studyObjects());
  QueryGeneratorConfig config;
  config.max_per_relation = 2;
  std::set<std::string> first, other;
  for (const auto& q : generateQueries(scene, config)) first.insert(q.utterance);
  config.seed = 99;
  for (const auto& q : generateQueries(scene, config)) other.insert(q.utterance);
  EXPECT_NE(first, other);
}

TEST(RetrievalEval, UpperBoundOnTheStudy) {
  HashTextEncoder enc;
  const auto objects = studyObjects();
  const OctreeGraph graph = buildOctreeGraph(labelledInputs(objects, enc));
  const Retriever retriever(graph, enc);
  const GroundTruthScene scene = groundTruthOf(objects);
  QueryGeneratorConfig config;
  config.max_per_relation = 0;
  const auto queries = generateQueries(scene, config);
  const RetrievalEvaluation ev = evaluateRetrieval(retriever, scene, queries);
  EXPECT_EQ(ev.overall.queries, queries.size());
  EXPECT_EQ(ev.overall.parsed, queries.size());
  EXPECT_EQ(ev.overall.plan_matches, queries.size());
  // Ground-truth boxes and label features: every query answered exactly.
  EXPECT_EQ(ev.overall.hits_025, queries.size());
  for (const auto& r : ev.results) EXPECT_NEAR(r.iou, 1.0f, 1e-5f) << queries[r.query].utterance;
  const nlohmann::json j = toJson(ev, queries);
  EXPECT_EQ(j["overall"]["acc_025"], 1.0);
  EXPECT_EQ(j["queries"].size(), queries.size());
  EXPECT_EQ(j["per_relation"].size(), ev.per_relation.size());
  const std::string table = formatRetrievalTable(ev);
  EXPECT_THAT(table, HasSubstr("relation   queries   parsed  Acc@0.1  Acc@0.25   bound 0.1 / 0.25   "
                               "anchored 0.1 / 0.25\n"));
  EXPECT_DOUBLE_EQ(ev.overall.anchoredBound025(), 1.0);
  for (const auto& r : ev.results) EXPECT_TRUE(r.anchors_found);
  EXPECT_THAT(table, HasSubstr("overall"));
}

TEST(RetrievalEval, UnparsedAndWrongAnswersCount) {
  HashTextEncoder enc;
  const auto objects = studyObjects();
  const OctreeGraph graph = buildOctreeGraph(labelledInputs(objects, enc));
  const Retriever retriever(graph, enc);
  const GroundTruthScene scene = groundTruthOf(objects);
  std::vector<BenchmarkQuery> queries(2);
  queries[0].utterance = "the chair the door";  // not understood
  queries[0].target_id = 3;
  queries[1].utterance = "the chair farthest from the door";  // answers 2, target says 3
  queries[1].relation = QueryRelation::Farthest;
  queries[1].target_id = 3;
  const RetrievalEvaluation ev = evaluateRetrieval(retriever, scene, queries);
  EXPECT_FALSE(ev.results[0].parsed);
  EXPECT_THAT(ev.results[0].failure, HasSubstr("not understood"));
  EXPECT_TRUE(ev.results[1].parsed);
  EXPECT_EQ(ev.results[1].answer_id, 2u);
  EXPECT_EQ(ev.results[1].iou, 0.0f);
  EXPECT_EQ(ev.overall.parsed, 1u);
  EXPECT_EQ(ev.overall.hits_010, 0u);
  EXPECT_DOUBLE_EQ(ev.overall.coverage(), 0.5);
  // The graph holds the target's own node, so the bound counts both queries, understood or not.
  EXPECT_FLOAT_EQ(ev.results[0].best_iou, 1.0f);
  EXPECT_FLOAT_EQ(ev.results[1].best_iou, 1.0f);
  EXPECT_DOUBLE_EQ(ev.overall.bound025(), 1.0);
  queries[1].target_id = 999;
  EXPECT_THROW(evaluateRetrieval(retriever, scene, queries), InputError);
}

// A door the map calls "window": queries anchored on the door miss, the target bound still
// counts them, and the anchored bound says the map, not the engine, lost them.
TEST(RetrievalEval, AnchorsTheEngineCannotLocateAreTheMapsMisses) {
  HashTextEncoder enc;
  auto objects = studyObjects();
  for (auto& o : objects)
    if (o.label == "door") o.label = "window";
  const OctreeGraph graph = buildOctreeGraph(labelledInputs(objects, enc));
  const Retriever retriever(graph, enc);
  const GroundTruthScene scene = groundTruthOf(studyObjects());
  QueryGeneratorConfig config;
  config.max_per_relation = 0;
  const auto queries = generateQueries(scene, config);
  const RetrievalEvaluation ev = evaluateRetrieval(retriever, scene, queries);
  std::size_t door_anchored = 0, door_misses = 0, engine_misses = 0;
  for (const auto& r : ev.results) {
    const BenchmarkQuery& q = queries[r.query];
    bool on_door = false;
    for (auto a : q.anchor_ids) on_door = on_door || objectById(scene, a).label == "door";
    SCOPED_TRACE(q.utterance);
    EXPECT_EQ(r.anchors_found, !on_door);
    EXPECT_FLOAT_EQ(r.best_iou, 1.0f);  // every target has its own node
    door_anchored += on_door;
    door_misses += on_door && r.iou < 0.25f;
    engine_misses += !on_door && r.iou < 0.25f;
  }
  ASSERT_GT(door_anchored, 0u);
  EXPECT_GT(door_misses, 0u);
  EXPECT_EQ(engine_misses, 0u);
  EXPECT_EQ(ev.overall.anchor_missing_025, door_misses);
  EXPECT_DOUBLE_EQ(ev.overall.bound025(), 1.0);
  EXPECT_DOUBLE_EQ(ev.overall.anchoredBound025(),
                   1.0 - double(door_misses) / double(queries.size()));
  // Hits and engine misses stay inside the anchored bound.
  EXPECT_LE(ev.overall.acc025(), ev.overall.anchoredBound025());
  RetrievalTally pooled = ev.overall;
  pooled += ev.overall;
  EXPECT_EQ(pooled.anchor_missing_025, 2 * door_misses);
  EXPECT_DOUBLE_EQ(pooled.anchoredBound025(), ev.overall.anchoredBound025());
}

TEST(RetrievalEval, BoxIoU) {
  const Box3f a(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 1, 1));
  const Box3f b(Eigen::Vector3f(0.5f, 0, 0), Eigen::Vector3f(1.5f, 1, 1));
  EXPECT_FLOAT_EQ(boxIoU(a, a), 1.0f);
  EXPECT_FLOAT_EQ(boxIoU(a, b), 0.5f / 1.5f);
  EXPECT_FLOAT_EQ(boxIoU(a, Box3f(Eigen::Vector3f(2, 2, 2), Eigen::Vector3f(3, 3, 3))), 0.0f);
  EXPECT_FLOAT_EQ(boxIoU(a, Box3f()), 0.0f);
}

TEST(GroundTruthObjects, ObjectsJson) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "scan/gt");
  testing::writeFileBytes(dir / "scan/gt/objects.json", R"({"scene": "s1", "objects": [
      {"id": 1, "label": "table", "bbox_min": [0, 0, 0], "bbox_max": [1, 1, 0.7], "supported_by": 0},
      {"id": 2, "label": "cup", "bbox_min": [0.4, 0.4, 0.7], "bbox_max": [0.5, 0.5, 0.8],
       "supported_by": 1}]})");
  const GroundTruthScene s = loadBenchmarkScene(dir / "scan");
  EXPECT_EQ(s.name, "s1");
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_TRUE(s.has_support);
  EXPECT_EQ(s.objects[1].supported_by, 1u);
  EXPECT_FLOAT_EQ(s.objects[1].bbox.max().z(), 0.8f);

  testing::writeFileBytes(dir / "bad.json",
                          R"({"objects": [{"id": 1, "label": "table", "bbox_min": [0, 0, 0]}]})");
  try {
    loadBenchmarkScene(dir / "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("objects[0]: missing \"bbox_min\" / \"bbox_max\""));
  }
  EXPECT_THROW(loadBenchmarkScene(dir / "nothing"), InputError);

  // An object the scan holds no point of is left out; queries cannot name it.
  testing::writeFileBytes(dir / "unseen.json", R"({"objects": [
      {"id": 1, "label": "table", "bbox_min": [0, 0, 0], "bbox_max": [1, 1, 0.7], "vertices": 120},
      {"id": 2, "label": "ceiling light", "bbox_min": [0, 0, 2.5], "bbox_max": [0.3, 0.3, 2.6], "vertices": 0},
      {"id": 3, "label": "lamp", "bbox_min": [2, 0, 0], "bbox_max": [2.3, 0.3, 1.5]}]})");
  const GroundTruthScene seen = loadBenchmarkScene(dir / "unseen.json");
  ASSERT_EQ(seen.objects.size(), 2u);
  EXPECT_EQ(seen.objects[0].id, 1u);
  EXPECT_EQ(seen.objects[1].id, 3u);  // no count: kept
  EXPECT_EQ(seen.unobserved, 1u);
  for (const BenchmarkQuery& q : generateQueries(seen, {}))
    for (std::uint32_t a : q.anchor_ids) EXPECT_NE(a, 2u) << q.utterance;
  testing::writeFileBytes(dir / "count.json", R"({"objects": [
      {"id": 1, "label": "table", "bbox_min": [0, 0, 0], "bbox_max": [1, 1, 0.7], "vertices": -3}]})");
  EXPECT_THAT(testing::inputErrorOf([&] { loadBenchmarkScene(dir / "count.json"); }),
              HasSubstr("objects[0].vertices must be a non-negative integer"));
}

TEST(GroundTruthObjects, FromPerVertexGroundTruth) {
  const std::vector<Eigen::Vector3f> p{{0, 0, 0}, {1, 1, 1}, {2, 0, 0}, {3, 1, 2}, {5, 5, 5}};
  GroundTruth gt;
  gt.instance = {4, 4, 7, 7, 0};
  gt.semantic = {3, 3, 5, 9, 1};
  gt.classes = {{3, "cabinet"}, {5, "chair"}};
  const auto objects = objectsFromGroundTruth(p, gt);
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0].id, 4u);
  EXPECT_EQ(objects[0].label, "cabinet");
  EXPECT_EQ(objects[0].bbox.max(), Eigen::Vector3f(1, 1, 1));
  EXPECT_EQ(objects[1].label, "chair");  // tie 5 vs 9: the lower id
  EXPECT_EQ(objects[1].bbox.min(), Eigen::Vector3f(2, 0, 0));
  gt.instance.pop_back();
  EXPECT_THROW(objectsFromGroundTruth(p, gt), InputError);
}

// ScanNet scene0000_00 with its annotated instances as nodes (real vertices, label features):
// an upper bound of the engine on real geometry.
TEST(RetrievalEval, ScanNetSceneUpperBound) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_ins_label_all.npy");
  const auto folder = testing::dataDir() / "scannet-scene0000";
  const GroundTruthScene scene =
      loadBenchmarkScene(folder, "scene0000_00", testing::dataDir() / "scannet-meta/nyu40_classes.tsv");
  EXPECT_EQ(scene.name, "scene0000_00");
  EXPECT_GT(scene.objects.size(), 50u);
  QueryGeneratorConfig config;
  config.seed = 1;
  const auto queries = generateQueries(scene, config);
  expectValid(scene, queries);
  EXPECT_GE(queries.size(), 40u);

  const NpyArray verts = readNpy(folder / "scene0000_00_vert_all.npy");
  const auto xyz = verts.as<float>();
  const auto ins = readNpy(folder / "scene0000_00_ins_label_all.npy").as<std::uint32_t>();
  std::map<std::uint32_t, std::string> labels;
  for (const auto& o : scene.objects) labels[o.id] = o.label;
  HashTextEncoder enc;
  std::map<std::uint32_t, NodeInput> by_id;
  for (std::size_t v = 0; v < ins.size(); ++v) {
    if (!ins[v]) continue;
    NodeInput& in = by_id[ins[v]];
    in.id = ins[v];
    in.label = labels.at(ins[v]);
    in.points.emplace_back(xyz[v * 6], xyz[v * 6 + 1], xyz[v * 6 + 2]);
  }
  std::vector<NodeInput> inputs;
  for (auto& [id, in] : by_id) {
    const FeatureMatrix f = enc.encode({in.label});
    in.visual_feature.assign(f.row(0).begin(), f.row(0).end());
    inputs.push_back(std::move(in));
  }
  const OctreeGraph graph = buildOctreeGraph(std::move(inputs));
  const Retriever retriever(graph, enc);
  const RetrievalEvaluation ev = evaluateRetrieval(retriever, scene, queries);
  EXPECT_EQ(ev.overall.parsed, queries.size());
  EXPECT_EQ(ev.overall.plan_matches, queries.size());
  EXPECT_GE(ev.overall.acc025(), 0.9) << formatRetrievalTable(ev);
}

}  // namespace
}  // namespace og
