#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "../query/retrieval_scenes.hpp"
#include "og/graph/ogx.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "testing.hpp"

namespace og {
namespace {

using nlohmann::json;
using testing::runCli;
using ::testing::HasSubstr;

// The study scene of the retrieval tests as an .ogx with hash-512 features, and its ground truth.
class QueryCli : public ::testing::Test {
 protected:
  void SetUp() override {
    HashTextEncoder enc;
    OctreeGraph g = buildOctreeGraph(retrieval_test::labelledInputs(retrieval_test::studyObjects(), enc));
    g.metadata = R"({"encoder": "hash-512"})";
    saveOgx(g, ogx());
    json objects{{"scene", "study"}, {"objects", json::array()}};
    for (const auto& o : retrieval_test::studyObjects())
      objects["objects"].push_back({{"id", o.id},
                                    {"label", o.label},
                                    {"bbox_min", {o.lo.x(), o.lo.y(), o.lo.z()}},
                                    {"bbox_max", {o.hi.x(), o.hi.y(), o.hi.z()}}});
    std::filesystem::create_directories(dir_ / "scan/gt");
    testing::writeFileBytes(dir_ / "scan/gt/objects.json", objects.dump());
  }
  std::string ogx() const { return (dir_ / "study.ogx").string(); }
  std::string scan() const { return (dir_ / "scan").string(); }
  testing::TempDir dir_;
};

TEST_F(QueryCli, PrintsThePlanAndTheRankedAnswers) {
  const auto r = runCli({"query", ogx(), "the chair closest to the door"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("plan: Query(Query(\"door\"), closest, \"chair\")\n"));
  EXPECT_THAT(r.out, HasSubstr("encoder: hash-512 (recorded in the graph metadata)"));
  EXPECT_THAT(r.out, HasSubstr("rank    id  label                 score    fit  holds  bbox"));
  EXPECT_THAT(r.out, HasSubstr("   1     3  chair                 1.000  1.000  yes    "
                               "(1.50, 0.30, 0.00) – (2.00, 0.80, 0.90)\n"));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("steps:")));
  const auto explained = runCli({"query", ogx(), "the chair closest to the door", "--explain"});
  ASSERT_EQ(explained.exit_code, 0) << explained.err;
  EXPECT_THAT(explained.out, HasSubstr("steps:\n  'chair': 4 nodes labelled 'chair'"));
}

TEST_F(QueryCli, JsonAndTop) {
  const auto r = runCli({"query", ogx(), "the cup on the table closest to the door", "--json",
                         "--top", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["understood"], true);
  ASSERT_EQ(j["answers"].size(), 1u);
  EXPECT_EQ(j["answers"][0]["id"], 13);
  EXPECT_EQ(j["answers"][0]["label"], "cup");
  EXPECT_EQ(j["plan"], json::parse(R"({"target": "cup", "relation": "on",
      "anchors": [{"target": "table", "relation": "closest", "anchors": ["door"]}]})"));
  EXPECT_EQ(j["encoder"]["name"], "hash-512");
  EXPECT_FALSE(j.contains("steps"));
  const auto all = runCli({"query", ogx(), "the chair", "--json", "--top", "0", "--explain"});
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_EQ(json::parse(all.out)["answers"].size(), 17u);
  EXPECT_FALSE(json::parse(all.out)["steps"].empty());
}

TEST_F(QueryCli, PlanFile) {
  testing::writeFileBytes(dir_ / "plan.json",
                          R"({"target": "chair", "relation": "left", "anchors": ["desk"]})");
  const auto r = runCli({"query", ogx(), "--plan", (dir_ / "plan.json").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["answers"][0]["id"], 2);
  testing::writeFileBytes(dir_ / "bad.json", R"({"target": "chair", "relation": "sideways"})");
  const auto bad = runCli({"query", ogx(), "--plan", (dir_ / "bad.json").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("bad.json"));
}

TEST_F(QueryCli, ConditionsJoinedByAnd) {
  const auto r = runCli({"query", ogx(), "the chair left of the desk and closest to the door",
                         "--json", "--top", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["plan"], json::parse(R"({"target": "chair", "relation": "left", "anchors": ["desk"],
      "and": [{"relation": "closest", "anchors": ["door"]}]})"));
  ASSERT_EQ(j["answers"].size(), 1u);
  EXPECT_EQ(j["answers"][0]["id"], 2);  // chair 3 is closer to the door, but right of the desk
  EXPECT_EQ(j["answers"][0]["anchor_ids"], json::parse("[1, 6]"));
  testing::writeFileBytes(dir_ / "and.json", R"({"target": "chair", "relation": "left",
      "anchors": ["desk"], "and": [{"relation": "closest"}]})");
  const auto bad = runCli({"query", ogx(), "--plan", (dir_ / "and.json").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("and.json"));
  EXPECT_THAT(bad.err, HasSubstr("and[0]: 'closest' needs 1 anchor, got 0"));
}

TEST_F(QueryCli, NotUnderstoodExitsOne) {
  const auto r = runCli({"query", ogx(), "the chair the door"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err,
            "not understood: no relation word found between 'chair' and 'door' (no LLM "
            "configured)\n");
  const auto j = runCli({"query", ogx(), "the lamp between the bed", "--json"});
  EXPECT_EQ(j.exit_code, 1);
  EXPECT_EQ(json::parse(j.out)["understood"], false);
}

// A noun the text encoder cannot encode is "not understood" too: exit 1, the reason on stderr.
TEST_F(QueryCli, UnencodableNounExitsOne) {
  OG_REQUIRE_DATA("clip/scannet200_text_features_vitb.npy");
  const auto r = runCli({"query", ogx(), "the chair closest to the flibbertigibbet", "--encoder",
                         "table", "--data", testing::dataDir().string()});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("not understood"));
  EXPECT_THAT(r.err, HasSubstr("flibbertigibbet"));
}

TEST_F(QueryCli, BadInputExitsTwo) {
  testing::writeFileBytes(dir_ / "junk.ogx", "not a graph");
  const auto r = runCli({"query", (dir_ / "junk.ogx").string(), "the chair"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("junk.ogx"));
  const auto missing = runCli({"query", (dir_ / "none.ogx").string(), "the chair"});
  EXPECT_EQ(missing.exit_code, 2);
  // 64-d features, nothing recorded: no encoder fits.
  HashTextEncoder e64(HashTextEncoderConfig{.dim = 64});
  OctreeGraph g = buildOctreeGraph(retrieval_test::labelledInputs(retrieval_test::studyObjects(), e64));
  saveOgx(g, dir_ / "d64.ogx");
  const auto mismatch = runCli({"query", (dir_ / "d64.ogx").string(), "the chair", "--encoder", "hash"});
  EXPECT_EQ(mismatch.exit_code, 2);
  EXPECT_THAT(mismatch.err, HasSubstr("node features are 64-d but the text encoder 'hash-512'"));
  const auto unknown = runCli({"query", ogx(), "the chair", "--encoder", "bert"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_THAT(unknown.err, HasSubstr("unknown text encoder 'bert'"));
}

TEST_F(QueryCli, EvalRetrieval) {
  const std::string report = (dir_ / "report.json").string();
  const auto r = runCli({"eval", "retrieval", ogx(), "--gt", scan(), "--json", report});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("relation   queries   parsed  Acc@0.1  Acc@0.25   bound 0.1 / 0.25   "
                               "anchored 0.1 / 0.25\n"));
  EXPECT_THAT(r.out, HasSubstr("overall"));
  const json j = json::parse(testing::readFileBytes(report));
  EXPECT_EQ(j["kind"], "retrieval");
  EXPECT_EQ(j["scene"], "study");
  EXPECT_GT(j["overall"]["queries"].get<int>(), 10);
  EXPECT_EQ(j["overall"]["acc_025"], 1.0);
  EXPECT_EQ(j["overall"]["coverage"], 1.0);
  EXPECT_EQ(j["overall"]["anchored_bound_025"], 1.0);
  EXPECT_EQ(j["queries"][0]["anchors_found"], true);
  EXPECT_EQ(j["queries"].size(), j["overall"]["queries"]);

  const auto capped = runCli({"eval", "retrieval", "--gt-graph", "--gt", scan(), "--encoder", "hash",
                              "--queries", "3", "--seed", "2", "--list"});
  ASSERT_EQ(capped.exit_code, 0) << capped.err;
  EXPECT_THAT(capped.out, HasSubstr("3 queries generated (seed 2)"));
  EXPECT_THAT(capped.out, HasSubstr("hit   IoU 1.00"));

  const auto no_gt = runCli({"eval", "retrieval", ogx()});
  EXPECT_EQ(no_gt.exit_code, 2);
  const auto both = runCli({"eval", "retrieval", ogx(), "--gt-graph", "--gt", scan()});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_THAT(both.err, HasSubstr("not both"));
}

}  // namespace
}  // namespace og
