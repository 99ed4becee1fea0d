#include <gtest/gtest.h>

#include "og/query/query_plan.hpp"

namespace og {
namespace {

using nlohmann::json;

QueryPlan chainPlan() {
  // the lamp on the nightstand closest to the bed
  return relationPlan("lamp", QueryRelation::On,
                      {relationPlan("nightstand", QueryRelation::Closest, {targetPlan("bed")})});
}

QueryPlan conditionPlan() {
  // the chair next to the desk and closest to the window
  QueryPlan plan = relationPlan("chair", QueryRelation::Near, {targetPlan("desk")});
  plan.conditions.push_back({QueryRelation::Closest, {targetPlan("window")}});
  return plan;
}

TEST(QueryRelation, NamesRoundTripAndAreUnique) {
  ASSERT_EQ(allRelations().size(), 16u);
  for (QueryRelation r : allRelations()) {
    const auto name = relationName(r);
    ASSERT_EQ(relationFromName(name), r) << name;
  }
  EXPECT_EQ(relationName(QueryRelation::Farthest), "farthest");
  EXPECT_EQ(relationName(QueryRelation::Contains), "contains");
  EXPECT_FALSE(relationFromName("Closest"));
  EXPECT_FALSE(relationFromName("besides"));
  EXPECT_EQ(anchorCount(QueryRelation::Between), 2);
  EXPECT_EQ(anchorCount(QueryRelation::Near), 1);
  EXPECT_EQ(anchorCount(QueryRelation::Corner), 0);
  EXPECT_EQ(anchorCount(QueryRelation::Middle), 0);
  int room = 0;
  for (QueryRelation r : allRelations()) room += isRoomRelation(r);
  EXPECT_EQ(room, 2);
  EXPECT_EQ(relationFromName("corner"), QueryRelation::Corner);
  EXPECT_EQ(relationFromName("middle"), QueryRelation::Middle);
  int directional = 0;
  for (QueryRelation r : allRelations()) directional += isDirectional(r);
  EXPECT_EQ(directional, 4);
  EXPECT_TRUE(isDirectional(QueryRelation::Behind));
  EXPECT_FALSE(isDirectional(QueryRelation::Above));
}

TEST(QueryPlan, CanonicalJsonOfTheTwoQueryFunctions) {
  EXPECT_EQ(toJson(targetPlan("sofa")), json::parse(R"({"target":"sofa"})"));
  EXPECT_EQ(toJson(relationPlan("lamp", QueryRelation::Closest, {targetPlan("bed")})),
            json::parse(R"({"target":"lamp","relation":"closest","anchors":["bed"]})"));
  EXPECT_EQ(toJson(chainPlan()), json::parse(R"({"target":"lamp","relation":"on","anchors":[
              {"target":"nightstand","relation":"closest","anchors":["bed"]}]})"));
  QueryPlan facing = relationPlan("lamp", QueryRelation::Left, {targetPlan("bed")});
  facing.facing = targetPlan("bed");
  facing.attributes = {"small"};
  facing.unknown = true;
  EXPECT_EQ(toJson(facing), json::parse(R"({"target":"lamp","attributes":["small"],
              "relation":"left","anchors":["bed"],"frame":{"facing":"bed"},"unknown":true})"));
  QueryPlan tallest = targetPlan("lamp");
  tallest.size = SizeOrder::Tallest;
  EXPECT_EQ(toJson(tallest), json::parse(R"({"target":"lamp","size":"tallest"})"));
  EXPECT_EQ(formatPlan(tallest), R"(Query("lamp", size=tallest))");
  for (const SizeOrder o : {SizeOrder::Largest, SizeOrder::Smallest, SizeOrder::Tallest,
                            SizeOrder::Shortest})
    EXPECT_EQ(sizeOrderFromName(sizeOrderName(o)), o);
  EXPECT_FALSE(sizeOrderFromName("biggest"));
}

TEST(QueryPlan, JsonRoundTripIsExact) {
  QueryPlan between = relationPlan("chair", QueryRelation::Between,
                                   {targetPlan("bed"), relationPlan("door", QueryRelation::Near,
                                                                    {targetPlan("window")})});
  QueryPlan facing = relationPlan("lamp", QueryRelation::Right, {targetPlan("sofa")});
  facing.facing = relationPlan("sofa", QueryRelation::Closest, {targetPlan("tv")});
  QueryPlan unknown = targetPlan("gizmo");
  unknown.unknown = true;
  unknown.attributes = {"red", "old"};
  QueryPlan sized = relationPlan("pillow", QueryRelation::On, {targetPlan("bed")});
  sized.size = SizeOrder::Smallest;
  sized.anchors[0].size = SizeOrder::Largest;
  QueryPlan joined = conditionPlan();
  joined.conditions.push_back({QueryRelation::Between, {targetPlan("bed"), targetPlan("door")}});
  QueryPlan corner = relationPlan("chair", QueryRelation::Corner, {});
  corner.conditions.push_back({QueryRelation::Near, {targetPlan("window")}});
  QueryPlan middle = relationPlan("lamp", QueryRelation::On,
                                  {relationPlan("table", QueryRelation::Middle, {})});
  middle.conditions.push_back({QueryRelation::Corner, {}});
  for (const QueryPlan& plan : {targetPlan("sofa"), chainPlan(), between, facing, unknown, sized,
                                joined, corner, middle}) {
    const json j = toJson(plan);
    const QueryPlan back = planFromJson(j);
    EXPECT_EQ(back, plan) << j.dump();
    EXPECT_EQ(toJson(back), j);
    EXPECT_EQ(planFromJson(json::parse(j.dump())), plan);
  }
}

TEST(QueryPlan, ConditionsAreAnArrayOfRelationsWithAnchors) {
  const json j = toJson(conditionPlan());
  EXPECT_EQ(j, json::parse(R"({"target":"chair","relation":"near","anchors":["desk"],
              "and":[{"relation":"closest","anchors":["window"]}]})"));
  EXPECT_EQ(formatPlan(conditionPlan()),
            R"(Query(Query("desk"), near, "chair", and closest Query("window")))");
  EXPECT_EQ(describePlan(conditionPlan()),
            "target: chair\n"
            "  relation: near\n"
            "  anchor: desk\n"
            "  and: closest\n"
            "  anchor: window\n");
  // A facing frame applies to every direction among them, and is valid when one is directional.
  QueryPlan facing = conditionPlan();
  facing.conditions.push_back({QueryRelation::Left, {targetPlan("bed")}});
  facing.facing = targetPlan("door");
  EXPECT_FALSE(validatePlan(facing));
  EXPECT_TRUE(hasDirectional(facing));
  EXPECT_FALSE(hasDirectional(conditionPlan()));
  EXPECT_EQ(describePlan(facing),
            "target: chair\n"
            "  relation: near\n"
            "  anchor: desk\n"
            "  and: closest\n"
            "  anchor: window\n"
            "  and: left  (facing the front of door)\n"
            "  anchor: bed\n");
  // Depth and unknown nouns look into the conditions' anchors.
  QueryPlan deep = conditionPlan();
  deep.conditions[0].anchors[0] =
      relationPlan("window", QueryRelation::Near, {targetPlan("gizmo")});
  deep.conditions[0].anchors[0].anchors[0].unknown = true;
  EXPECT_EQ(planDepth(deep), 2);
  EXPECT_EQ(unknownNouns(deep), std::vector<std::string>{"gizmo"});
}

TEST(QueryPlan, RoomRelationsTakeNoAnchors) {
  QueryPlan plan = relationPlan("chair", QueryRelation::Corner, {});
  plan.conditions.push_back({QueryRelation::Near, {targetPlan("window")}});
  plan.conditions.push_back({QueryRelation::Middle, {}});
  EXPECT_EQ(toJson(plan), json::parse(R"({"target":"chair","relation":"corner",
              "and":[{"relation":"near","anchors":["window"]},{"relation":"middle"}]})"));
  EXPECT_EQ(formatPlan(plan),
            R"(Query(Room, corner, "chair", and near Query("window"), and middle))");
  EXPECT_EQ(describePlan(plan),
            "target: chair\n"
            "  relation: corner\n"
            "  and: near\n"
            "  anchor: window\n"
            "  and: middle\n");
  EXPECT_EQ(planDepth(plan), 1);
  EXPECT_FALSE(validatePlan(plan));
}

TEST(QueryPlan, AcceptsObjectAnchorsAndWorldFrame) {
  const QueryPlan plan = planFromJson(json::parse(
      R"({"target":"lamp","relation":"left","anchors":[{"target":"bed"}],"frame":"world"})"));
  EXPECT_EQ(plan, relationPlan("lamp", QueryRelation::Left, {targetPlan("bed")}));
  EXPECT_FALSE(plan.facing);
  // "world" is the default and allowed with any relation
  EXPECT_FALSE(validatePlanJson(
      json::parse(R"({"target":"lamp","relation":"on","anchors":["bed"],"frame":"world"})")));
}

TEST(QueryPlan, CopiesAreDeep) {
  QueryPlan a = relationPlan("lamp", QueryRelation::Left, {targetPlan("bed")});
  a.facing = targetPlan("bed");
  QueryPlan b = a;
  b.facing->target = "sofa";
  b.anchors[0].target = "sofa";
  EXPECT_EQ(a.facing->target, "bed");
  EXPECT_EQ(a.anchors[0].target, "bed");
  EXPECT_NE(a, b);
  QueryPlan c = std::move(b);
  EXPECT_EQ(c.facing->target, "sofa");
  a = c;
  EXPECT_EQ(a, c);
}

TEST(QueryPlan, DepthAndNouns) {
  EXPECT_EQ(planDepth(targetPlan("sofa")), 0);
  EXPECT_EQ(planDepth(relationPlan("lamp", QueryRelation::Near, {targetPlan("bed")})), 1);
  EXPECT_EQ(planDepth(chainPlan()), 2);
  QueryPlan p = targetPlan("office chair");
  p.attributes = {"red"};
  EXPECT_EQ(nounText(p), "red office chair");
  QueryPlan u = chainPlan();
  u.unknown = true;
  u.anchors[0].anchors[0].unknown = true;
  u.anchors[0].anchors[0].target = "lamp";
  EXPECT_EQ(unknownNouns(u), std::vector<std::string>{"lamp"});
  u.anchors[0].unknown = true;
  EXPECT_EQ(unknownNouns(u), (std::vector<std::string>{"lamp", "nightstand"}));
}

struct InvalidCase {
  const char* json;
  const char* reason;
};

class InvalidPlanJson : public ::testing::TestWithParam<InvalidCase> {};

TEST_P(InvalidPlanJson, GivesTheReason) {
  const auto& c = GetParam();
  const auto reason = validatePlanJson(json::parse(c.json));
  ASSERT_TRUE(reason) << c.json;
  EXPECT_EQ(*reason, c.reason) << c.json;
  try {
    planFromJson(json::parse(c.json));
    FAIL() << "accepted " << c.json;
  } catch (const InvalidPlan& e) {
    EXPECT_EQ(std::string(e.what()), c.reason);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Schema, InvalidPlanJson,
    ::testing::Values(
        InvalidCase{R"([1,2])", "a plan must be a JSON object"},
        InvalidCase{R"({"relation":"on"})", "missing 'target'"},
        InvalidCase{R"({"target":3})", "target: must be a string"},
        InvalidCase{R"({"target":""})", "empty target noun"},
        InvalidCase{R"({"target":"  "})", "empty target noun"},
        InvalidCase{R"({"target":"lamp","colour":"red"})",
                    "unknown key 'colour' (known: target, attributes, relation, size, anchors, "
                    "and, frame, unknown)"},
        InvalidCase{R"({"target":"lamp","size":"huge"})",
                    "size: must be \"largest\", \"smallest\", \"tallest\" or \"shortest\""},
        InvalidCase{R"({"target":"lamp","size":1})",
                    "size: must be \"largest\", \"smallest\", \"tallest\" or \"shortest\""},
        InvalidCase{R"({"target":"lamp","relation":"besides","anchors":["bed"]})",
                    "relation: unknown relation 'besides' (known: closest, farthest, between, on, "
                    "under, above, below, left, right, front, behind, near, inside, contains, corner, "
                    "middle)"},
        InvalidCase{R"({"target":"lamp","relation":7,"anchors":["bed"]})",
                    "relation: must be a string"},
        InvalidCase{R"({"target":"lamp","relation":"between","anchors":["bed"]})",
                    "'between' needs 2 anchors, got 1"},
        InvalidCase{R"({"target":"lamp","relation":"closest","anchors":["bed","door"]})",
                    "'closest' needs 1 anchor, got 2"},
        InvalidCase{R"({"target":"lamp","relation":"on"})", "'on' needs 1 anchor, got 0"},
        InvalidCase{R"({"target":"lamp","relation":"corner","anchors":["bed"]})",
                    "'corner' is a place in the room and takes no anchors, got 1"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["bed"],)"
                    R"("and":[{"relation":"middle","anchors":["door"]}]})",
                    "and[0]: 'middle' is a place in the room and takes no anchors, got 1"},
        InvalidCase{R"({"target":"lamp","anchors":["bed"]})",
                    "1 anchor(s) given without a relation"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":[""]})",
                    "anchors[0]: empty target noun"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":[5]})",
                    "anchors[0]: an anchor must be a string or a plan object"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":"bed"})",
                    "anchors: must be an array of anchors"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":[
                      {"target":"table","relation":"between","anchors":["bed"]}]})",
                    "anchors[0]: 'between' needs 2 anchors, got 1"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":[{"target":"table","x":1}]})",
                    "anchors[0]: unknown key 'x' (known: target, attributes, relation, size, "
                    "anchors, and, frame, unknown)"},
        InvalidCase{R"({"target":"lamp","and":[{"relation":"near","anchors":["bed"]}]})",
                    "'and' conditions given without a relation"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["desk"],"and":{"x":1}})",
                    "and: must be an array of {\"relation\", \"anchors\"} objects"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["desk"],"and":["near"]})",
                    "and[0]: a condition must be a JSON object"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["desk"],
                      "and":[{"anchors":["bed"]}]})",
                    "and[0]: missing 'relation'"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["desk"],
                      "and":[{"relation":"near","anchors":["bed"],"target":"x"}]})",
                    "and[0]: unknown key 'target' (known: relation, anchors)"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["desk"],
                      "and":[{"relation":"beside","anchors":["bed"]}]})",
                    "and[0].relation: unknown relation 'beside' (known: closest, farthest, "
                    "between, on, under, above, below, left, right, front, behind, near, inside, "
                    "contains, corner, middle)"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["desk"],
                      "and":[{"relation":"between","anchors":["bed"]}]})",
                    "and[0]: 'between' needs 2 anchors, got 1"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["desk"],
                      "and":[{"relation":"near","anchors":[""]}]})",
                    "and[0].anchors[0]: empty target noun"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["desk"],"and":[
                      {"relation":"near","anchors":["a"]},{"relation":"near","anchors":["b"]},
                      {"relation":"near","anchors":["c"]},{"relation":"near","anchors":["d"]}]})",
                    "and: 4 conditions, at most 3 are allowed"},
        InvalidCase{R"({"target":"lamp","relation":"on","anchors":["desk"],
                      "and":[{"relation":"near","anchors":["bed"]}],"frame":{"facing":"bed"}})",
                    "a facing frame applies only to left/right/front/behind, not 'on', 'near'"},
        InvalidCase{R"({"target":"a","relation":"on","anchors":["b"],"and":[{"relation":"on",
                      "anchors":[{"target":"c","relation":"on","anchors":[{"target":"d",
                      "relation":"on","anchors":[{"target":"e","relation":"on",
                      "anchors":["f"]}]}]}]}]})",
                    "the plan nests 4 relation levels, at most 3 are allowed"},
        InvalidCase{R"({"target":"lamp","relation":"closest","anchors":["bed"],
                      "frame":{"facing":"bed"}})",
                    "a facing frame applies only to left/right/front/behind, not 'closest'"},
        InvalidCase{R"({"target":"lamp","relation":"left","anchors":["bed"],"frame":"camera"})",
                    "frame: must be \"world\" or {\"facing\": anchor}"},
        InvalidCase{R"({"target":"lamp","relation":"left","anchors":["bed"],
                      "frame":{"facing":"bed","up":"z"}})",
                    "frame: must be \"world\" or {\"facing\": anchor}"},
        InvalidCase{R"({"target":"lamp","relation":"left","anchors":["bed"],
                      "frame":{"facing":""}})",
                    "frame.facing: empty target noun"},
        InvalidCase{R"({"target":"lamp","frame":{"facing":"bed"}})",
                    "a facing frame given without a relation"},
        InvalidCase{R"({"target":"lamp","attributes":"red"})",
                    "attributes: must be an array of strings"},
        InvalidCase{R"({"target":"lamp","attributes":[""]})", "attributes[0] is empty"},
        InvalidCase{R"({"target":"lamp","unknown":"yes"})", "unknown: must be true or false"},
        InvalidCase{R"({"target":"a","relation":"on","anchors":[{"target":"b","relation":"on",
                      "anchors":[{"target":"c","relation":"on","anchors":[{"target":"d",
                      "relation":"on","anchors":["e"]}]}]}]})",
                    "the plan nests 4 relation levels, at most 3 are allowed"}));

TEST(QueryPlan, ValidatePlanOnValues) {
  EXPECT_FALSE(validatePlan(chainPlan()));
  EXPECT_FALSE(validatePlan(targetPlan("sofa")));
  EXPECT_EQ(validatePlan(chainPlan(), 1),
            "the plan nests 2 relation levels, at most 1 are allowed");
  QueryPlan p = relationPlan("lamp", QueryRelation::Between, {targetPlan("bed")});
  EXPECT_EQ(validatePlan(p), "'between' needs 2 anchors, got 1");
  EXPECT_EQ(validatePlan(targetPlan("")), "empty target noun");
}

TEST(QueryPlan, FormatsInThePapersNotation) {
  EXPECT_EQ(formatPlan(targetPlan("sofa")), "Query(\"sofa\")");
  EXPECT_EQ(formatPlan(chainPlan()),
            "Query(Query(Query(\"bed\"), closest, \"nightstand\"), on, \"lamp\")");
  QueryPlan between =
      relationPlan("lamp", QueryRelation::Between, {targetPlan("bed"), targetPlan("door")});
  EXPECT_EQ(formatPlan(between), "Query([Query(\"bed\"), Query(\"door\")], between, \"lamp\")");
  QueryPlan facing = relationPlan("lamp", QueryRelation::Left, {targetPlan("bed")});
  facing.facing = targetPlan("bed");
  EXPECT_EQ(formatPlan(facing), "Query(Query(\"bed\"), left, \"lamp\", facing=Query(\"bed\"))");
}

TEST(QueryPlan, DescribesAsATree) {
  EXPECT_EQ(describePlan(chainPlan()),
            "target: lamp\n"
            "  relation: on\n"
            "  anchor: nightstand\n"
            "    relation: closest\n"
            "    anchor: bed\n");
  QueryPlan facing = relationPlan("lamp", QueryRelation::Left, {targetPlan("bed")});
  facing.facing = targetPlan("bed");
  EXPECT_EQ(describePlan(facing),
            "target: lamp\n"
            "  relation: left  (facing the front of bed)\n"
            "  anchor: bed\n");
  // A sized facing anchor keeps its size in the one-line mention and in its own subtree.
  facing.facing->size = SizeOrder::Largest;
  EXPECT_EQ(describePlan(facing),
            "target: lamp\n"
            "  relation: left  (facing the front of largest bed)\n"
            "  anchor: bed\n"
            "  facing: bed\n"
            "    size: largest\n");
  QueryPlan between =
      relationPlan("lamp", QueryRelation::Between, {targetPlan("bed"), targetPlan("door")});
  between.unknown = true;
  EXPECT_EQ(describePlan(between),
            "target: lamp  (not in the vocabulary)\n"
            "  relation: between\n"
            "  anchor 1: bed\n"
            "  anchor 2: door\n");
}


TEST(QueryPlan, ParsedPlanTextEndsWithTheUnknownNouns) {
  EXPECT_EQ(parsedPlanText(targetPlan("sofa")), "Query(\"sofa\")\ntarget: sofa\n");
  QueryPlan plan = relationPlan("lamp", QueryRelation::Closest, {targetPlan("bed")});
  plan.unknown = true;
  plan.anchors[0].unknown = true;
  EXPECT_EQ(parsedPlanText(plan), formatPlan(plan) + "\n" + describePlan(plan) + "not in the vocabulary: 'lamp' 'bed'\n");
}

TEST(QueryPlan, LoadQueryPlanNamesTheFile) {
  testing::TempDir dir;
  testing::writeFileBytes(dir / "ok.json", R"({"target": "chair", "relation": "left", "anchors": ["desk"]})");
  EXPECT_EQ(loadQueryPlan(dir / "ok.json"), planFromJson(nlohmann::json::parse(testing::readFileBytes(dir / "ok.json"))));
  testing::writeFileBytes(dir / "bad.json", R"({"target": "chair", "relation": "sideways"})");
  const std::string bad = testing::inputErrorOf([&] { loadQueryPlan(dir / "bad.json"); });
  EXPECT_TRUE(bad.starts_with((dir / "bad.json").string() + ": ")) << bad;
  EXPECT_NE(bad.find("sideways"), std::string::npos) << bad;
  EXPECT_NE(testing::inputErrorOf([&] { loadQueryPlan(dir / "missing.json"); }).find("missing.json"), std::string::npos);
}

}  // namespace
}  // namespace og
