#include <gtest/gtest.h>

#include "og/core/error.hpp"
#include "og/query/parser.hpp"

namespace og {
namespace {

using nlohmann::json;

struct Case {
  const char* utterance;
  const char* plan;  // expected canonical JSON
};

std::ostream& operator<<(std::ostream& os, const Case& c) { return os << c.utterance; }

void expectPlan(const QueryParser& parser, const Case& c) {
  const ParseResult result = parser.parse(c.utterance);
  ASSERT_TRUE(result.ok()) << c.utterance << " → " << result.failure().reason;
  EXPECT_EQ(toJson(result.plan()), json::parse(c.plan)) << c.utterance;
  EXPECT_FALSE(validatePlan(result.plan()));
}

// --- one case per Sr3D / Sr3D+ template ---------------------------------------------------

class Templates : public ::testing::TestWithParam<Case> {};
TEST_P(Templates, Parse) { expectPlan(QueryParser{}, GetParam()); }

INSTANTIATE_TEST_SUITE_P(
    Sr3d, Templates,
    ::testing::Values(
        Case{"the sofa", R"({"target":"sofa"})"},
        Case{"the lamp that is closest to the bed",
             R"({"target":"lamp","relation":"closest","anchors":["bed"]})"},
        Case{"find the chair that is far from the door",
             R"({"target":"chair","relation":"farthest","anchors":["door"]})"},
        Case{"choose the pillow between the lamp and the bed",
             R"({"target":"pillow","relation":"between","anchors":["lamp","bed"]})"},
        Case{"the table in the middle of the sofa and the tv",
             R"({"target":"table","relation":"between","anchors":["sofa","tv"]})"},
        Case{"select the book on the shelf",
             R"({"target":"book","relation":"on","anchors":["shelf"]})"},
        Case{"the bag under the desk", R"({"target":"bag","relation":"under","anchors":["desk"]})"},
        Case{"facing the front of the bed, pick the lamp to its left",
             R"({"target":"lamp","relation":"left","anchors":["bed"],"frame":{"facing":"bed"}})"},
        Case{"the chair that is next to the desk",
             R"({"target":"chair","relation":"near","anchors":["desk"]})"},
        Case{"the clock above the door",
             R"({"target":"clock","relation":"above","anchors":["door"]})"},
        Case{"the monitor supported by the desk",
             R"({"target":"monitor","relation":"on","anchors":["desk"]})"},
        Case{"the desk supporting the monitor",
             R"({"target":"desk","relation":"under","anchors":["monitor"]})"},
        Case{"the box on top of the cabinet",
             R"({"target":"box","relation":"on","anchors":["cabinet"]})"},
        Case{"the rug beneath the table",
             R"({"target":"rug","relation":"under","anchors":["table"]})"},
        Case{"the rug underneath the table",
             R"({"target":"rug","relation":"under","anchors":["table"]})"},
        Case{"the shelf below the window",
             R"({"target":"shelf","relation":"below","anchors":["window"]})"},
        Case{"the cup inside the cabinet",
             R"({"target":"cup","relation":"inside","anchors":["cabinet"]})"},
        Case{"the box containing the books",
             R"({"target":"box","relation":"contains","anchors":["book"]})"},
        Case{"the closest chair to the door",
             R"({"target":"chair","relation":"closest","anchors":["door"]})"},
        Case{"the farthest lamp from the bed",
             R"({"target":"lamp","relation":"farthest","anchors":["bed"]})"},
        // "with a Y <relation> it": the target is in the inverse relation to Y (Sr3D+ phrasing).
        Case{"the cabinet with a tv on top of it",
             R"({"target":"cabinet","relation":"under","anchors":["tv"]})"},
        Case{"select the bed with a tv on top",
             R"({"target":"bed","relation":"under","anchors":["tv"]})"},
        Case{"the table that has a lamp on it",
             R"({"target":"table","relation":"under","anchors":["lamp"]})"},
        Case{"the lamp having a table under it",
             R"({"target":"lamp","relation":"on","anchors":["table"]})"},
        Case{"the box with a ball inside it",
             R"({"target":"box","relation":"contains","anchors":["ball"]})"},
        Case{"the chair with the desk next to it",
             R"({"target":"chair","relation":"near","anchors":["desk"]})"},
        // "with a Y" and "has a Y" alone: Y stands on or next to the target.
        Case{"the table with a lamp",
             R"({"target":"table","relation":"near","anchors":["lamp"]})"},
        Case{"the bed with two pillows",
             R"({"target":"bed","relation":"near","anchors":["pillow"]})"},
        Case{"the couch that has a pillow",
             R"({"target":"couch","relation":"near","anchors":["pillow"]})"},
        Case{"the desk with the monitor please",
             R"({"target":"desk","relation":"near","anchors":["monitor"]})"},
        Case{"this is a table. it has a lamp.",
             R"({"target":"table","relation":"near","anchors":["lamp"]})"},
        Case{"the lamp on the desk with a monitor",
             R"({"target":"lamp","relation":"on","anchors":[{"target":"desk","relation":"near",)"
             R"("anchors":["monitor"]}]})"},
        Case{"the table with a lamp, closest to the door",
             R"({"target":"table","relation":"near","anchors":["lamp"],)"
             R"("and":[{"relation":"closest","anchors":["door"]}]})"},
        Case{"the table with a lamp is next to the bed",
             R"({"target":"table","relation":"near","anchors":["lamp"],)"
             R"("and":[{"relation":"near","anchors":["bed"]}]})"},
        Case{"the table next to the bed and with a lamp",
             R"({"target":"table","relation":"near","anchors":["bed"],)"
             R"("and":[{"relation":"near","anchors":["lamp"]}]})"},
        Case{"the table with three chairs",
             R"({"target":"table","relation":"near","anchors":["chair"]})"},
        // a component with a relation after it is an object on the target
        Case{"the shelf with a picture frame on it",
             R"({"target":"shelf","relation":"under","anchors":["picture frame"]})"}));

// --- one case per relation synonym ---------------------------------------------------------

struct Synonym {
  const char* phrase;
  const char* relation;
};
std::ostream& operator<<(std::ostream& os, const Synonym& s) { return os << s.phrase; }

class Synonyms : public ::testing::TestWithParam<Synonym> {};
TEST_P(Synonyms, MapToTheirRelation) {
  const auto& s = GetParam();
  const std::string utterance = std::string("the lamp ") + s.phrase + " the bed";
  const ParseResult result = parseQuery(utterance);
  ASSERT_TRUE(result.ok()) << utterance << " → " << result.failure().reason;
  const json expected = {{"target", "lamp"}, {"relation", s.relation}, {"anchors", {"bed"}}};
  EXPECT_EQ(toJson(result.plan()), expected) << utterance;
}

INSTANTIATE_TEST_SUITE_P(
    Lexicon, Synonyms,
    ::testing::Values(
        Synonym{"closest to", "closest"}, Synonym{"that is the closest to", "closest"},
        Synonym{"nearest to", "closest"}, Synonym{"nearest", "closest"},
        Synonym{"close to", "closest"}, Synonym{"closer to", "closest"},
        Synonym{"which is nearest to", "closest"}, Synonym{"far from", "farthest"},
        Synonym{"far away from", "farthest"}, Synonym{"farthest from", "farthest"},
        Synonym{"furthest from", "farthest"}, Synonym{"that is furthest away from", "farthest"},
        Synonym{"farther from", "farthest"}, Synonym{"most distant from", "farthest"},
        Synonym{"beside", "near"}, Synonym{"near", "near"}, Synonym{"next to", "near"},
        Synonym{"right next to", "near"}, Synonym{"by", "near"}, Synonym{"adjacent to", "near"},
        Synonym{"close by", "near"}, Synonym{"against", "near"},
        Synonym{"pushed up against", "near"}, Synonym{"at the end of", "near"},
        Synonym{"at the foot of", "near"}, Synonym{"at", "near"},
        Synonym{"that is located at", "near"}, Synonym{"on", "on"}, Synonym{"on top of", "on"},
        Synonym{"atop", "on"}, Synonym{"resting on", "on"}, Synonym{"that is sitting on", "on"},
        Synonym{"supported by", "on"}, Synonym{"under", "under"}, Synonym{"beneath", "under"},
        Synonym{"underneath", "under"}, Synonym{"supporting", "under"},
        Synonym{"that supports", "under"}, Synonym{"above", "above"}, Synonym{"over", "above"},
        Synonym{"hanging over", "above"}, Synonym{"directly above", "above"},
        Synonym{"below", "below"}, Synonym{"left of", "left"}, Synonym{"to the left of", "left"},
        Synonym{"on the left side of", "left"}, Synonym{"on the left hand side of", "left"},
        Synonym{"right of", "right"}, Synonym{"to the right of", "right"},
        Synonym{"at the right side of", "right"}, Synonym{"in front of", "front"},
        Synonym{"at the front of", "front"}, Synonym{"behind", "behind"},
        Synonym{"in back of", "behind"}, Synonym{"at the back of", "behind"},
        Synonym{"to the rear of", "behind"}, Synonym{"inside", "inside"},
        Synonym{"inside of", "inside"}, Synonym{"in", "inside"}, Synonym{"within", "inside"},
        Synonym{"containing", "contains"}, Synonym{"that contains", "contains"}));

class BetweenSynonyms : public ::testing::TestWithParam<const char*> {};
TEST_P(BetweenSynonyms, TakeTwoAnchors) {
  const ParseResult result = parseQuery(GetParam());
  ASSERT_TRUE(result.ok()) << GetParam() << " → " << result.failure().reason;
  EXPECT_EQ(toJson(result.plan()),
            json::parse(R"({"target":"table","relation":"between","anchors":["sofa","tv"]})"))
      << GetParam();
}
INSTANTIATE_TEST_SUITE_P(
    Lexicon, BetweenSynonyms,
    ::testing::Values("the table between the sofa and the tv",
                      "the table in between the sofa and the tv",
                      "the table that is in the middle of the sofa and the tv",
                      "the table in the center of the sofa and the tv",
                      "the table at the centre of the sofa and tv",
                      "the table halfway between the sofa and the tv",
                      "the table, which is between the sofa and the tv"));

// --- leading verbs, articles, punctuation, case ----------------------------------------------

class Phrasing : public ::testing::TestWithParam<const char*> {};
TEST_P(Phrasing, IsTheSamePlan) {
  const ParseResult result = parseQuery(GetParam());
  ASSERT_TRUE(result.ok()) << GetParam() << " → " << result.failure().reason;
  EXPECT_EQ(toJson(result.plan()),
            json::parse(R"({"target":"chair","relation":"closest","anchors":["door"]})"))
      << GetParam();
}
INSTANTIATE_TEST_SUITE_P(
    Verbs, Phrasing,
    ::testing::Values("find the chair closest to the door", "Choose the chair closest to the door.",
                      "select a chair closest to the door", "pick the chair closest to the door",
                      "pick out the chair closest to the door",
                      "show me the chair closest to the door",
                      "Where is the chair closest to the door?",
                      "where's the chair that's closest to the door",
                      "please, locate the chair closest to the door!",
                      "can you find the chair closest to the door please",
                      "THE CHAIR CLOSEST TO THE DOOR", "  the   chair,  closest to the door  ",
                      "identify the chair which is closest to the door",
                      "I am looking for the chair that is closest to the door",
                      "the chair closest to door", "chair closest to door",
                      "the chair that is the one closest to the door",
                      "a chair. it is the one closest to the door"));

// --- free-form descriptions (Nr3D / ScanRefer style) -----------------------------------------

class FreeForm : public ::testing::TestWithParam<Case> {};
TEST_P(FreeForm, Parse) { expectPlan(QueryParser{}, GetParam()); }
INSTANTIATE_TEST_SUITE_P(
    Descriptions, FreeForm,
    ::testing::Values(
        // left / right before the anchor's noun describe it; the relation is "on" / "in"
        Case{"the lamp on the left nightstand",
             R"({"target":"lamp","relation":"on","anchors":["left nightstand"]})"},
        Case{"the book in the right drawer",
             R"({"target":"book","relation":"inside","anchors":["right drawer"]})"},
        Case{"the lamp on the left nightstand now",
             R"({"target":"lamp","relation":"on","anchors":["left nightstand"]})"},
        Case{"facing the bed, the lamp on the left now",
             R"({"target":"lamp","relation":"left","anchors":["bed"],"frame":{"facing":"bed"}})"},
        Case{"facing the bed, the lamp on its right thank you",
             R"({"target":"lamp","relation":"right","anchors":["bed"],"frame":{"facing":"bed"}})"},
        Case{"the stool at the kitchen counter",
             R"({"target":"stool","relation":"near","anchors":["kitchen counter"]})"},
        Case{"the lamp on the left when facing the bed",
             R"({"target":"lamp","relation":"left","anchors":["bed"],"frame":{"facing":"bed"}})"},
        Case{"the lamp on the right of the bed",
             R"({"target":"lamp","relation":"right","anchors":["bed"]})"},
        // "hanging from": held up by the anchor
        Case{"the white towel hanging from the shower rod",
             R"({"target":"white towel","relation":"on","anchors":["shower rod"]})"},
        Case{"the lamp that is suspended from the ceiling",
             R"({"target":"lamp","relation":"on","anchors":["ceiling"]})"},
        Case{"the couch pushed against the wall",
             R"({"target":"couch","relation":"near","anchors":["wall"]})"},
        Case{"this is a brown chair. it is placed at the end of the table.",
             R"({"target":"brown chair","relation":"near","anchors":["table"]})"}));

// --- descriptions in two sentences (ScanRefer style) ------------------------------------------

class Sizes : public ::testing::TestWithParam<Case> {};
TEST_P(Sizes, SetTheSizeOrderOfTheirNoun) { expectPlan(QueryParser{}, GetParam()); }
INSTANTIATE_TEST_SUITE_P(
    Superlatives, Sizes,
    ::testing::Values(
        Case{"the biggest chair", R"({"target":"chair","size":"largest"})"},
        Case{"select the smallest pillow on the bed",
             R"({"target":"pillow","size":"smallest","relation":"on","anchors":["bed"]})"},
        Case{"the lamp on the largest table",
             R"({"target":"lamp","relation":"on","anchors":[{"target":"table","size":"largest"}]})"},
        Case{"the taller brown lamp", R"({"target":"brown lamp","size":"tallest"})"},
        Case{"the shortest bookshelves", R"({"target":"bookshelf","size":"shortest"})"},
        Case{"find the littlest cup", R"({"target":"cup","size":"smallest"})"},
        Case{"the larger of the two chairs", R"({"target":"chair","size":"largest"})"},
        Case{"the biggest one of the chairs", R"({"target":"chair","size":"largest"})"},
        Case{"the taller of the lamps on the desk",
             R"({"target":"lamp","size":"tallest","relation":"on","anchors":["desk"]})"},
        Case{"the lamp near the bigger chair of the two",
             R"({"target":"lamp","relation":"near","anchors":[{"target":"chair","size":"largest"}]})"}));

class TwoSentences : public ::testing::TestWithParam<Case> {};
TEST_P(TwoSentences, TheSecondPlacesTheTarget) { expectPlan(QueryParser{}, GetParam()); }
INSTANTIATE_TEST_SUITE_P(
    Descriptions, TwoSentences,
    ::testing::Values(
        Case{"this is a brown chair. it is next to the table.",
             R"({"target":"brown chair","relation":"near","anchors":["table"]})"},
        Case{"This is a tall bookshelf. It's beside the door.",
             R"({"target":"tall bookshelf","relation":"near","anchors":["door"]})"},
        Case{"this is a white pillow. the pillow is on the bed.",
             R"({"target":"white pillow","relation":"on","anchors":["bed"]})"},
        Case{"a black office chair. this chair sits in front of the desk",
             R"({"target":"black office chair","relation":"front","anchors":["desk"]})"},
        Case{"it's the lamp on the nightstand",
             R"({"target":"lamp","relation":"on","anchors":["nightstand"]})"},
        Case{"it is the lamp closest to the bed",
             R"({"target":"lamp","relation":"closest","anchors":["bed"]})"},
        Case{"there is a trash can. it is between the desk and the bed.",
             R"({"target":"trash can","relation":"between","anchors":["desk","bed"]})"},
        Case{"a case of water bottles. the case is on the table",
             R"({"target":"case of water bottles","relation":"on","anchors":["table"]})"},
        Case{"this is a table. it has a lamp on it",
             R"({"target":"table","relation":"under","anchors":["lamp"]})"},
        Case{"this is a lamp, facing the bed. it is on the left",
             R"({"target":"lamp","relation":"left","anchors":["bed"],"frame":{"facing":"bed"}})"},
        Case{"this is a lamp. it is on the nightstand closest to the bed.",
             R"({"target":"lamp","relation":"on","anchors":[
                 {"target":"nightstand","relation":"closest","anchors":["bed"]}]})"},
        Case{"there are two chairs. this one is closer to the door.",
             R"({"target":"chair","relation":"closest","anchors":["door"]})"},
        // A size word in the subject is the target's.
        Case{"this is a chair. the biggest chair is next to the desk.",
             R"({"target":"chair","size":"largest","relation":"near","anchors":["desk"]})"},
        Case{"the tallest lamp. the tallest lamp is on the desk",
             R"({"target":"lamp","size":"tallest","relation":"on","anchors":["desk"]})"},
        Case{"this is a table. the smaller table has a lamp on it",
             R"({"target":"table","size":"smallest","relation":"under","anchors":["lamp"]})"}));

// A place in the room: the corner or the middle; no anchor object.
class RoomPlaces : public ::testing::TestWithParam<Case> {};
TEST_P(RoomPlaces, TakeNoAnchor) { expectPlan(QueryParser{}, GetParam()); }
INSTANTIATE_TEST_SUITE_P(
    Descriptions, RoomPlaces,
    ::testing::Values(
        Case{"the chair in the corner", R"({"target":"chair","relation":"corner"})"},
        Case{"the chair in the corner of the room", R"({"target":"chair","relation":"corner"})"},
        Case{"find the lamp that is in a corner", R"({"target":"lamp","relation":"corner"})"},
        Case{"the plant closest to the corner", R"({"target":"plant","relation":"corner"})"},
        Case{"the chair near the corner of the room", R"({"target":"chair","relation":"corner"})"},
        Case{"the table in the middle of the room", R"({"target":"table","relation":"middle"})"},
        Case{"the table at the center of the room", R"({"target":"table","relation":"middle"})"},
        Case{"the rug in the centre of the room", R"({"target":"rug","relation":"middle"})"},
        Case{"the tallest lamp in the corner",
             R"({"target":"lamp","size":"tallest","relation":"corner"})"},
        Case{"this is a brown chair. it is in the corner of the room.",
             R"({"target":"brown chair","relation":"corner"})"},
        // a relation right after a place describes the target: the place has no anchor
        Case{"the chair in the corner next to the window",
             R"({"target":"chair","relation":"corner","and":[{"relation":"near","anchors":["window"]}]})"},
        Case{"the chair in the corner and closest to the door",
             R"({"target":"chair","relation":"corner","and":[{"relation":"closest","anchors":["door"]}]})"},
        // after an anchor it describes the anchor, as any relation does
        Case{"the lamp on the table in the corner",
             R"({"target":"lamp","relation":"on","anchors":[{"target":"table","relation":"corner"}]})"},
        Case{"the chair in the corner with a pillow",
             R"({"target":"chair","relation":"corner","and":[{"relation":"near","anchors":["pillow"]}]})"},
        Case{"the chair in the corner and with a pillow on it",
             R"({"target":"chair","relation":"corner","and":[{"relation":"under","anchors":["pillow"]}]})"},
        Case{"the lamp closest to the middle of the room", R"({"target":"lamp","relation":"middle"})"},
        Case{"the table in the middle of the room and the one closest to the door",
             R"({"target":"table","relation":"middle","and":[{"relation":"closest","anchors":["door"]}]})"},
        Case{"the chair in the corner, which is next to the window",
             R"({"target":"chair","relation":"corner","and":[{"relation":"near","anchors":["window"]}]})"},
        // "in the middle of" or "in the middle between" two objects is between
        Case{"the chair in the middle of the desk and the bed",
             R"({"target":"chair","relation":"between","anchors":["desk","bed"]})"},
        Case{"the chair in the middle between the bed and the desk",
             R"({"target":"chair","relation":"between","anchors":["bed","desk"]})"}));

// Several relations of one target, joined by "and", a comma or a further sentence.
class Conjunctions : public ::testing::TestWithParam<Case> {};
TEST_P(Conjunctions, EachRelationIsACondition) { expectPlan(QueryParser{}, GetParam()); }
INSTANTIATE_TEST_SUITE_P(
    Descriptions, Conjunctions,
    ::testing::Values(
        Case{"the chair next to the desk and closest to the window",
             R"({"target":"chair","relation":"near","anchors":["desk"],
                 "and":[{"relation":"closest","anchors":["window"]}]})"},
        Case{"the chair that is next to the desk and that is closest to the window",
             R"({"target":"chair","relation":"near","anchors":["desk"],
                 "and":[{"relation":"closest","anchors":["window"]}]})"},
        Case{"the lamp near the bed and above the table",
             R"({"target":"lamp","relation":"near","anchors":["bed"],
                 "and":[{"relation":"above","anchors":["table"]}]})"},
        Case{"the pillow on the bed, closest to the lamp",
             R"({"target":"pillow","relation":"on","anchors":["bed"],
                 "and":[{"relation":"closest","anchors":["lamp"]}]})"},
        Case{"the plant between the window and the sofa, closest to the door",
             R"({"target":"plant","relation":"between","anchors":["window","sofa"],
                 "and":[{"relation":"closest","anchors":["door"]}]})"},
        Case{"the closest chair to the door and next to the table",
             R"({"target":"chair","relation":"closest","anchors":["door"],
                 "and":[{"relation":"near","anchors":["table"]}]})"},
        Case{"the cabinet with a tv on top of it and next to the bed",
             R"({"target":"cabinet","relation":"under","anchors":["tv"],
                 "and":[{"relation":"near","anchors":["bed"]}]})"},
        // a relation after an anchor describes it; after "and" the target
        Case{"the lamp on the nightstand closest to the bed and near the window",
             R"({"target":"lamp","relation":"on","anchors":[
                   {"target":"nightstand","relation":"closest","anchors":["bed"]}],
                 "and":[{"relation":"near","anchors":["window"]}]})"},
        Case{"the chair next to the table, under the window and far from the door",
             R"({"target":"chair","relation":"near","anchors":["table"],
                 "and":[{"relation":"under","anchors":["window"]},
                        {"relation":"farthest","anchors":["door"]}]})"},
        // a finite verb says its relation of the subject; a relative clause of the noun before
        Case{"the lamp on the table is next to the bed",
             R"({"target":"lamp","relation":"on","anchors":["table"],
                 "and":[{"relation":"near","anchors":["bed"]}]})"},
        Case{"the lamp on the table sits next to the bed",
             R"({"target":"lamp","relation":"on","anchors":["table"],
                 "and":[{"relation":"near","anchors":["bed"]}]})"},
        Case{"the pillow on the bed is the one closest to the lamp",
             R"({"target":"pillow","relation":"on","anchors":["bed"],
                 "and":[{"relation":"closest","anchors":["lamp"]}]})"},
        Case{"the lamp on the nightstand that is closest to the bed is next to the window",
             R"({"target":"lamp","relation":"on","anchors":[
                   {"target":"nightstand","relation":"closest","anchors":["bed"]}],
                 "and":[{"relation":"near","anchors":["window"]}]})"},
        Case{"the cup on the table which is next to the sofa",
             R"({"target":"cup","relation":"on","anchors":[
                   {"target":"table","relation":"near","anchors":["sofa"]}]})"},
        Case{"this is a brown chair. it is next to the table. it is in front of the window.",
             R"({"target":"brown chair","relation":"near","anchors":["table"],
                 "and":[{"relation":"front","anchors":["window"]}]})"},
        Case{"this is a chair. it is next to the table. that is in front of the door",
             R"({"target":"chair","relation":"near","anchors":["table"],
                 "and":[{"relation":"front","anchors":["door"]}]})"},
        Case{"this is a chair. it is next to the table. it is in front of the window. it is "
             "near the door",
             R"({"target":"chair","relation":"near","anchors":["table"],
                 "and":[{"relation":"front","anchors":["window"]},
                        {"relation":"near","anchors":["door"]}]})"},
        Case{"this is a table. it is next to the bed. it has a lamp on it",
             R"({"target":"table","relation":"near","anchors":["bed"],
                 "and":[{"relation":"under","anchors":["lamp"]}]})"},
        Case{"the chair next to the desk and it is in front of the window",
             R"({"target":"chair","relation":"near","anchors":["desk"],
                 "and":[{"relation":"front","anchors":["window"]}]})"},
        Case{"the chair next to the desk and the one closest to the window",
             R"({"target":"chair","relation":"near","anchors":["desk"],
                 "and":[{"relation":"closest","anchors":["window"]}]})"},
        Case{"the table next to the bed and with a lamp on it",
             R"({"target":"table","relation":"near","anchors":["bed"],
                 "and":[{"relation":"under","anchors":["lamp"]}]})"},
        Case{"the table with a lamp on it and that has a book on it",
             R"({"target":"table","relation":"under","anchors":["lamp"],
                 "and":[{"relation":"under","anchors":["book"]}]})"},
        // plural between: the "and" before a relation joins a condition
        Case{"the chair between the two desks and near the door",
             R"({"target":"chair","relation":"between","anchors":["desk","desk"],
                 "and":[{"relation":"near","anchors":["door"]}]})"},
        Case{"a brown table. it is between the two couches and in front of the tv.",
             R"({"target":"brown table","relation":"between","anchors":["couch","couch"],
                 "and":[{"relation":"front","anchors":["tv"]}]})"},
        // a direction in a condition's anchor takes the viewpoint
        Case{"facing the door, the chair near the desk and next to the table left of the bed",
             R"({"target":"chair","relation":"near","anchors":["desk"],
                 "and":[{"relation":"near","anchors":[{"target":"table","relation":"left",
                          "anchors":["bed"],"frame":{"facing":"door"}}]}]})"},
        Case{"the chair near the desk and next to the table left of the bed, facing it",
             R"({"target":"chair","relation":"near","anchors":["desk"],
                 "and":[{"relation":"near","anchors":[{"target":"table","relation":"left",
                          "anchors":["bed"],"frame":{"facing":"bed"}}]}]})"},
        Case{"the chair on the left of the desk, when facing the bed, and closest to the door",
             R"({"target":"chair","relation":"left","anchors":["desk"],
                 "and":[{"relation":"closest","anchors":["door"]}],"frame":{"facing":"bed"}})"},
        Case{"a lamp. it is on the desk and near the window",
             R"({"target":"lamp","relation":"on","anchors":["desk"],
                 "and":[{"relation":"near","anchors":["window"]}]})"},
        // one viewpoint for every direction, whichever relation it is
        Case{"facing the bed, the lamp on the table and to the left of the chair",
             R"({"target":"lamp","relation":"on","anchors":["table"],
                 "and":[{"relation":"left","anchors":["chair"]}],"frame":{"facing":"bed"}})"},
        Case{"the lamp on the table and on its left, facing the bed",
             R"({"target":"lamp","relation":"on","anchors":["table"],
                 "and":[{"relation":"left","anchors":["bed"]}],"frame":{"facing":"bed"}})"},
        Case{"the lamp on the table and left of the chair, when facing it",
             R"({"target":"lamp","relation":"on","anchors":["table"],
                 "and":[{"relation":"left","anchors":["chair"]}],"frame":{"facing":"chair"}})"}));

TEST(Parser, SecondSentenceSubjectIsTheTargetsHeadNoun) {
  // "the pillow is on the bed" after "a white pillow": the subject is the target; after "a lamp"
  // it is another object, so the two sentences name two objects with no relation between them.
  const ParseResult other = parseQuery("this is a lamp. the pillow is on the bed.");
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.failure().reason, "no relation word found between 'lamp' and 'pillow'");
  // The head noun as a possessive or the start of a compound is not the subject.
  EXPECT_EQ(parseQuery("a lamp. the lamp's shade is above the table").failure().reason,
            "no relation word found between 'lamp' and 'lamp'");
  EXPECT_EQ(parseQuery("this is a desk. the desk lamp is on it").failure().reason,
            "no relation word found between 'desk' and 'desk lamp'");
  // The head noun of "X of Y" is X.
  EXPECT_EQ(parseQuery("a case of water bottles. the bottles are on the table").failure().reason,
            "no relation word found between 'case of water bottles' and 'bottles'");
  // A trailing viewpoint is not a second sentence.
  const ParseResult facing = parseQuery("the lamp to the left of the bed, facing it");
  ASSERT_TRUE(facing.ok()) << facing.failure().reason;
  EXPECT_EQ(toJson(facing.plan())["frame"]["facing"], json("bed"));
}

// --- plurals and multi-word class names -----------------------------------------------------

TEST(Singularize, RegularAndIrregular) {
  const std::vector<std::pair<const char*, const char*>> cases{
      {"chairs", "chair"},     {"shelves", "shelf"},       {"bookshelves", "bookshelf"},
      {"boxes", "box"},        {"couches", "couch"},       {"dishes", "dish"},
      {"glasses", "glass"},    {"bodies", "body"},         {"libraries", "library"},
      {"knives", "knife"},     {"leaves", "leaf"},         {"people", "person"},
      {"women", "woman"},      {"children", "child"},      {"mice", "mouse"},
      {"feet", "foot"},        {"potatoes", "potato"},     {"shoes", "shoe"},
      {"stoves", "stove"},     {"movies", "movie"},        {"buses", "bus"},
      {"keys", "key"},         {"sofas", "sofa"},          {"radiators", "radiator"},
      {"clothes", "clothes"},  {"stairs", "stairs"},       {"blinds", "blinds"},
      {"headphones", "headphones"}, {"glass", "glass"},    {"mattress", "mattress"},
      {"cactus", "cactus"},    {"chassis", "chassis"},     {"lens", "lens"},
      {"tv", "tv"},            {"chair", "chair"},         {"cabinet", "cabinet"}};
  for (const auto& [plural, singular] : cases) EXPECT_EQ(singularize(plural), singular) << plural;
}

TEST(Parser, PluralNouns) {
  expectPlan(QueryParser{}, {"the chairs", R"({"target":"chair"})"});
  expectPlan(QueryParser{}, {"the shelves near the windows",
                             R"({"target":"shelf","relation":"near","anchors":["window"]})"});
  expectPlan(QueryParser{}, {"the kitchen cabinets above the dishwashers",
                             R"({"target":"kitchen cabinet","relation":"above",
                                 "anchors":["dishwasher"]})"});
  // "between the two Xs" and "between the Xs" name two anchors of one class
  expectPlan(QueryParser{}, {"the table between the two beds",
                             R"({"target":"table","relation":"between","anchors":["bed","bed"]})"});
  expectPlan(QueryParser{}, {"the lamp in the middle of the chairs",
                             R"({"target":"lamp","relation":"between",
                                 "anchors":["chair","chair"]})"});
}

TEST(Parser, MultiWordNames) {
  expectPlan(QueryParser{}, {"the office chair closest to the kitchen cabinet",
                             R"({"target":"office chair","relation":"closest",
                                 "anchors":["kitchen cabinet"]})"});
  expectPlan(QueryParser{}, {"find the trash can next to the coffee table",
                             R"({"target":"trash can","relation":"near",
                                 "anchors":["coffee table"]})"});
  expectPlan(QueryParser{}, {"the trash-can", R"({"target":"trash can"})"});
  expectPlan(QueryParser{}, {"the case of water bottles on the counter",
                             R"({"target":"case of water bottles","relation":"on",
                                 "anchors":["counter"]})"});
  // relation words used as adjectives at the start of a noun phrase
  expectPlan(QueryParser{}, {"the chair near the far wall",
                             R"({"target":"chair","relation":"near","anchors":["far wall"]})"});
  expectPlan(QueryParser{}, {"the book on the top shelf",
                             R"({"target":"book","relation":"on","anchors":["top shelf"]})"});
  expectPlan(QueryParser{}, {"the mat in front of the front door",
                             R"({"target":"mat","relation":"front","anchors":["front door"]})"});
  expectPlan(QueryParser{}, {"the left drawer of the dresser",
                             R"({"target":"left drawer of dresser"})"});
  expectPlan(QueryParser{}, {"the standing lamp beside the couch",
                             R"({"target":"standing lamp","relation":"near",
                                 "anchors":["couch"]})"});
}

// --- vocabulary -------------------------------------------------------------------------------

TEST(Parser, VocabularyPrefersTheLongestKnownName) {
  const QueryParser parser({"chair", "office chair", "table", "coffee table", "Kitchen Cabinets",
                            "case of water bottles", "front door"});
  ASSERT_TRUE(parser.hasVocabulary());
  expectPlan(parser, {"the red office chair next to the coffee table",
                      R"({"target":"office chair","attributes":["red"],"relation":"near",
                          "anchors":["coffee table"]})"});
  expectPlan(parser, {"the big old chair", R"({"target":"chair","attributes":["big","old"]})"});
  // plural and singular forms reach the vocabulary's name
  expectPlan(parser, {"the kitchen cabinet", R"({"target":"kitchen cabinets"})"});
  expectPlan(parser, {"the office chairs", R"({"target":"office chair"})"});
  // unknown nouns are reported, not rejected
  const ParseResult result = parser.parse("the lamp on the nightstand closest to the table");
  ASSERT_TRUE(result.ok()) << result.failure().reason;
  EXPECT_EQ(toJson(result.plan()), json::parse(R"({"target":"lamp","unknown":true,
      "relation":"on","anchors":[{"target":"nightstand","unknown":true,"relation":"closest",
      "anchors":["table"]}]})"));
  EXPECT_EQ(unknownNouns(result.plan()), (std::vector<std::string>{"lamp", "nightstand"}));
}

TEST(Parser, VocabularyNamesHoldTogether) {
  // "by" is a relation word, but not inside a known name
  const QueryParser parser({"chair", "stand by light", "door"});
  expectPlan(parser, {"the chair next to the stand by light",
                      R"({"target":"chair","relation":"near","anchors":["stand by light"]})"});
  expectPlan(QueryParser{}, {"the chair next to the stand by the light",
                             R"({"target":"chair","relation":"near","anchors":[
                                 {"target":"stand","relation":"near","anchors":["light"]}]})"});
}

// --- chains and viewpoints -------------------------------------------------------------------

TEST(Parser, Chains) {
  expectPlan(QueryParser{}, {"the lamp on the nightstand closest to the bed",
                             R"({"target":"lamp","relation":"on","anchors":[
                                 {"target":"nightstand","relation":"closest","anchors":["bed"]}]})"});
  expectPlan(QueryParser{}, {"the cup that is on the table that is next to the sofa",
                             R"({"target":"cup","relation":"on","anchors":[
                                 {"target":"table","relation":"near","anchors":["sofa"]}]})"});
  expectPlan(QueryParser{}, {"the table between the bed and the door closest to the window",
                             R"({"target":"table","relation":"between","anchors":["bed",
                                 {"target":"door","relation":"closest","anchors":["window"]}]})"});
  expectPlan(QueryParser{}, {"the book on the shelf above the desk near the window",
                             R"({"target":"book","relation":"on","anchors":[{"target":"shelf",
                                 "relation":"above","anchors":[{"target":"desk",
                                 "relation":"near","anchors":["window"]}]}]})"});
}

TEST(Parser, Viewpoints) {
  const char* left = R"({"target":"lamp","relation":"left","anchors":["bed"],
                         "frame":{"facing":"bed"}})";
  for (const char* u : {"facing the front of the bed, pick the lamp to its left",
                        "facing the bed, the lamp on its left",
                        "facing the front of the bed the lamp on the left",
                        "if you are facing the bed, find the lamp on the left side of it",
                        "while looking at the bed, choose the lamp to the left of it",
                        "the lamp to the left of the bed when facing it",
                        "the lamp on the left of the bed, facing the front of it",
                        "the lamp left of the bed while you face the bed"}) {
    expectPlan(QueryParser{}, {u, left});
  }
  expectPlan(QueryParser{}, {"facing the tv, the chair behind it",
                             R"({"target":"chair","relation":"behind","anchors":["tv"],
                                 "frame":{"facing":"tv"}})"});
  expectPlan(QueryParser{}, {"facing the sofa, select the table in front of it",
                             R"({"target":"table","relation":"front","anchors":["sofa"],
                                 "frame":{"facing":"sofa"}})"});
  // world frame: no facing clause
  expectPlan(QueryParser{}, {"the lamp to the right of the bed",
                             R"({"target":"lamp","relation":"right","anchors":["bed"]})"});
  expectPlan(QueryParser{}, {"the lamp to the bed's right",
                             R"({"target":"lamp","relation":"right","anchors":["bed"]})"});
}

// --- failures and their reasons --------------------------------------------------------------

struct FailureCase {
  const char* utterance;
  const char* reason;
};
std::ostream& operator<<(std::ostream& os, const FailureCase& c) { return os << c.utterance; }

class Failures : public ::testing::TestWithParam<FailureCase> {};
TEST_P(Failures, SayWhy) {
  const auto& c = GetParam();
  const ParseResult result = parseQuery(c.utterance);
  ASSERT_FALSE(result.ok()) << c.utterance << " → " << toJson(result.plan()).dump();
  EXPECT_EQ(result.failure().reason, c.reason) << c.utterance;
  EXPECT_THROW((void)result.plan(), std::logic_error);
}

INSTANTIATE_TEST_SUITE_P(
    Reasons, Failures,
    ::testing::Values(
        FailureCase{"", "empty utterance"}, FailureCase{" ?! ", "empty utterance"},
        FailureCase{"find the", "empty target"}, FailureCase{"show me", "empty target"},
        FailureCase{"the lamp the bed", "no relation word found between 'lamp' and 'bed'"},
        FailureCase{"the lamp, the bed", "no relation word found between 'lamp' and 'bed'"},
        FailureCase{"what is on the table", "empty target before 'on'"},
        FailureCase{"the one closest to the door", "empty target: 'one' names no object"},
        FailureCase{"it is next to the bed", "empty target: 'it' does not name an object"},
        FailureCase{"the lamp closest to", "'closest to' needs an anchor after it"},
        FailureCase{"the lamp on", "'on' needs an anchor after it"},
        FailureCase{"the nearest chair", "'nearest' needs an anchor ('the nearest chair to' what?)"},
        FailureCase{"the lamp between the bed",
                    "'between' needs two anchors joined by 'and', got only 'bed'"},
        FailureCase{"the table in the middle of the bed",
                    "'in the middle of' needs two anchors joined by 'and', got only 'bed'"},
        FailureCase{"the lamp between", "'between' needs two anchors ('between the Y and the Z')"},
        FailureCase{"the lamp between the bed and", "'between' needs a second anchor after 'and'"},
        FailureCase{"the lamp between the bed near the door and the sofa",
                    "the first anchor of 'between' ('bed') cannot have a relation of its own"},
        FailureCase{"the lamp on its left",
                    "'on its left': 'its' has nothing to refer to; say 'facing the Y, ...'"},
        FailureCase{"the lamp next to it",
                    "'it' has nothing to refer to: name the object or the viewpoint ('facing the "
                    "Y, the X on its left')"},
        FailureCase{"the lamp on the left",
                    "'on the left' needs an anchor: say 'the X left of the Y' or 'facing the Y, "
                    "the X left of it'"},
        FailureCase{"the lamp on the left the bed",
                    "no relation word found between 'lamp' and 'bed'"},
        FailureCase{"the chair in the back",
                    "'in the back' needs an anchor: say 'the X behind the Y' or 'facing the Y, "
                    "the X behind it'"},
        FailureCase{"facing the bed, the lamp closest to it",
                    "'facing the bed' sets the viewpoint of left/right/front/behind, but the "
                    "utterance has 'closest'"},
        FailureCase{"the chair facing the tv",
                    "'facing the tv' sets the viewpoint of left/right/front/behind, but the "
                    "utterance has no relation"},
        FailureCase{"facing the bed, the lamp left of the bed, facing the door",
                    "two viewpoints given ('facing' twice)"},
        FailureCase{"the chair that is not near the door", "negation ('not') is not supported"},
        FailureCase{"the chair not near the door", "negation ('not') is not supported"},
        FailureCase{"the second chair from the left", "ordinals ('second') are not supported"},
        FailureCase{"the widest table",
                    "size comparisons other than largest, smallest, tallest and shortest "
                    "('widest') are not supported"},
        FailureCase{"the biggest tallest chair",
                    "two size words in one noun phrase ('tallest')"},
        FailureCase{"the chair taller than the table",
                    "comparisons with another object ('taller than') are not supported: say 'the "
                    "tallest X'"},
        FailureCase{"the chair that is bigger than the table",
                    "comparisons with another object ('bigger than') are not supported: say 'the "
                    "largest X'"},
        FailureCase{"the chair that is smaller",
                    "a size word describes a noun ('smaller'): say 'the smallest X'"},
        FailureCase{"the lamp on the table bigger",
                    "a size word goes before its noun ('bigger' after 'table'): say 'the largest "
                    "table'"},
        FailureCase{"the chair or the table", "'or' is not supported: name one object"},
        FailureCase{"the lamp and the bed",
                    "'and' can only join two relations of one object or the two anchors of "
                    "'between' (found after 'lamp')"},
        FailureCase{"the chair and closest to the door",
                    "'and' joins a relation to another one: 'chair' has none before it ('the X "
                    "on the Y and near the Z')"},
        FailureCase{"the lamp near the bed and above the table and left of the door and on the "
                    "desk and under the shelf",
                    "too many relations for 'lamp' (at most 4 per object)"},
        FailureCase{"the lamp to the bed's left near the door",
                    "a second relation ('near') after 'bed': join the relations of one object "
                    "with 'and' ('the X on the Y and near the Z')"},
        FailureCase{"the lamp that is red", "expected a relation after 'that is', found 'red'"},
        FailureCase{"the tallest lamp. the shortest lamp is on the desk",
                    "two size words for 'lamp' ('tallest' and 'shortest')"},
        FailureCase{"this is a brown chair. it has four legs.",
                    "'four legs' is a part or a look of 'brown chair', not an object beside it: "
                    "not supported (say where it is: 'next to the Y', 'with a Y on it')"},
        FailureCase{"the chair next to the table. it is not near the door.",
                    "negation ('not') is not supported"},
        FailureCase{"this is a brown chair. it is brown.",
                    "the sentence 'it is brown' gives 'brown chair' no spatial relation: say "
                    "where it is ('it is next to the Y')"},
        FailureCase{"the lamp with the shade",
                    "'shade' is a part or a look of 'lamp', not an object beside it: not "
                    "supported (say where it is: 'next to the Y', 'with a Y on it')"},
        FailureCase{"the table with a glass top",
                    "'glass top' is a part or a look of 'table', not an object beside it: not "
                    "supported (say where it is: 'next to the Y', 'with a Y on it')"},
        FailureCase{"the toilet with the lid open",
                    "'lid open' is a part or a look of 'toilet', not an object beside it: not "
                    "supported (say where it is: 'next to the Y', 'with a Y on it')"},
        FailureCase{"the table with the most chairs", "counting ('most') is not supported"},
        FailureCase{"the chair with wheels next to the desk",
                    "no relation word found between 'wheel' and 'desk'"},
        FailureCase{"the chair in the far corner",
                    "'far corner' is a place, not an object: say 'in the corner' or 'closest to "
                    "the corner' (of the room), or where it is beside an object"},
        FailureCase{"the chair farthest from the corner",
                    "'corner' is a place, not an object: say 'in the corner' or 'closest to the "
                    "corner' (of the room), or where it is beside an object"},
        FailureCase{"the lamp in the corner of the desk",
                    "'corner of desk' is a place, not an object: say 'in the corner' or 'closest "
                    "to the corner' (of the room), or where it is beside an object"},
        FailureCase{"the pillow in the middle",
                    "'middle' is a place, not an object: say 'in the middle of the room' or "
                    "'between the Y and the Z'"},
        FailureCase{"the chair on the left in the corner",
                    "a second relation ('in the corner') after 'chair': join the relations of one "
                    "object with 'and' ('the X on the Y and in the corner')"},
        FailureCase{"the table with a lamp that is next to the bed",
                    "unsupported relation word 'with' after 'table'"},
        FailureCase{"the lamp on the left near the bed",
                    "a second relation ('near') after 'lamp': join the relations of one object "
                    "with 'and' ('the X on the Y and near the Z')"},
        FailureCase{"there are two chairs. the one on the left is closer to the door",
                    "'on the left' needs an anchor: say 'the X left of the Y' or 'facing the Y, "
                    "the X left of it'"},
        FailureCase{"the lamp on the nightstand, which is next to the bed",
                    "'which is next to' after a comma may describe 'nightstand' or 'lamp': say "
                    "'and next to' for 'lamp', or drop the comma for 'nightstand'"},
        FailureCase{"the chair next to the desk and not near the door",
                    "negation ('not') is not supported"},
        FailureCase{"the chair next to the desk and across from the door",
                    "unsupported relation word 'across' after 'and'"},
        FailureCase{"the chair next to the desk and near the door the bed",
                    "no relation word found between 'door' and 'bed'"},
        FailureCase{"the chair next to the desk and closest to the window, facing the bed",
                    "'facing the bed' sets the viewpoint of left/right/front/behind, but the "
                    "utterance has 'near' and 'closest'"},
        FailureCase{"the chair near the desk and on the left",
                    "'on the left' needs an anchor: say 'the X left of the Y' or 'facing the Y, "
                    "the X left of it'"},
        FailureCase{"the towel from the rack", "unsupported relation word 'from' after 'towel'"},
        FailureCase{"the book at the top of the shelf",
                    "'at the top of' names a part of an object: not supported (say where 'book' "
                    "is: 'on', 'next to', 'above' … the object)"},
        FailureCase{"the chair at the far end of the table",
                    "'at the far end of' names a part of an object: not supported (say where "
                    "'chair' is: 'on', 'next to', 'above' … the object)"},
        FailureCase{"the chair on the left end of the table",
                    "no relation word found between 'chair' and 'end of table'"},
        FailureCase{"the chair on the left as you enter",
                    "no relation word found between 'chair' and 'as you enter'"},
        FailureCase{"the nightstand on the left at the head of the bed",
                    "a second relation ('at the head of') after 'nightstand': join the relations "
                    "of one object with 'and' ('the X on the Y and at the head of the Z')"},
        FailureCase{"the armchair opposite the couch",
                    "unsupported relation word 'opposite' after 'armchair'"},
        FailureCase{"the cup on the plate on the tray on the table on the desk",
                    "too many nested relations (at most 3)"}));

TEST(Parser, DepthLimitIsConfigurable) {
  const QueryParser flat({}, ParserConfig{.max_depth = 1});
  EXPECT_TRUE(flat.parse("the lamp on the table").ok());
  const ParseResult chain = flat.parse("the lamp on the nightstand closest to the bed");
  ASSERT_FALSE(chain.ok());
  EXPECT_EQ(chain.failure().reason, "too many nested relations (at most 1)");
  EXPECT_THROW(QueryParser({}, ParserConfig{.max_depth = 0}), InputError);
  EXPECT_THROW(QueryParser({}, ParserConfig{.max_depth = kMaxPlanDepth + 1}), InputError);
  const auto config = loadConfig<ParserConfig>(json::parse(R"({"max_depth":2})"), "parser.json");
  EXPECT_EQ(config.max_depth, 2);
}

TEST(Parser, LongRunsOfRelationWordsFailWithoutDeepRecursion) {
  // Matching a relation looks ahead at words only: 9,000 repeats of "on left" (72 KB, above the
  // server's default body limit) fail with a reason instead of exhausting the stack.
  std::string utterance = "lamp ";
  for (int i = 0; i < 9000; ++i) utterance += "on left ";
  const ParseResult r = parseQuery(utterance + "x");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.failure().reason,
            "a second relation ('on left') after 'lamp': join the relations of one object with "
            "'and' ('the X on the Y and on left the Z')");
}

TEST(Parser, NormalizeText) {
  EXPECT_EQ(normalizeText("  Trash-Can_2 "), "trash can 2");
  EXPECT_EQ(normalizeText("Office   Chair!"), "office chair");
  EXPECT_EQ(normalizeText(""), "");
}

TEST(Parser, EveryPlanItReturnsIsValidAndRoundTrips) {
  const QueryParser parser({"chair", "office chair", "table"});
  for (const char* u :
       {"the sofa", "the lamp on the nightstand closest to the bed",
        "facing the bed, the lamp on its left", "the table between the two beds",
        "the red office chair far from the table", "the box containing the books"}) {
    const ParseResult result = parser.parse(u);
    ASSERT_TRUE(result.ok()) << u << " → " << result.failure().reason;
    EXPECT_FALSE(validatePlan(result.plan())) << u;
    EXPECT_EQ(planFromJson(toJson(result.plan())), result.plan()) << u;
  }
}

}  // namespace
}  // namespace og
