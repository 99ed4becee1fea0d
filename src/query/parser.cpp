#include "og/query/parser.hpp"

#include <algorithm>
#include <cctype>
#include <array>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace og {
namespace {

// ---------------------------------------------------------------------------------------------
// Words

using WordSet = std::unordered_set<std::string_view>;

bool contains(const WordSet& set, std::string_view word) { return set.count(word) != 0; }

const WordSet kArticles{"the", "a", "an"};
const WordSet kDeterminers{"the", "a", "an", "this", "these", "those", "some", "any"};
const WordSet kCountTwo{"two", "2", "both"};
// Relative-clause words: they always end a noun phrase.
const WordSet kClauseWords{"that", "which", "who", "is", "are", "was", "were", "be", "being",
                           "thats", "also", "whose"};
// Participles: they end a noun phrase only when a relation follows ("the lamp hanging over").
const WordSet kParticiples{"located", "situated", "placed", "positioned", "standing", "sitting",
                           "lying",   "laying",   "resting", "hanging",   "kept",     "found",
                           "sits",    "stands",   "lies",    "rests",     "hangs",    "mounted",
                           "seated",  "stored",   "pushed",  "leaning",   "leans",    "propped",
                           "tucked",  "hung",     "suspended", "dangling"};
// Finite verbs: a relation they start is said of the sentence's subject, not of the noun just
// before them ("the lamp on the table is next to the bed": the lamp is next to the bed).
const WordSet kFiniteVerbs{"is", "are", "was", "were", "sits", "stands", "lies", "rests", "hangs",
                           "leans"};
// Words that sit before a relation without changing it ("right next to", "directly above").
const WordSet kIntensifiers{"right", "directly", "just", "immediately", "exactly", "very",
                            "slightly", "somewhat", "also", "most"};
// Prepositions that are not relations of the language: they end a noun phrase.
const WordSet kOtherPrepositions{"with",    "to",      "from",    "at",       "for",
                                 "along",   "across",  "around",  "toward",   "towards",
                                 "opposite", "through", "into",    "beyond",   "via",   "than",
                                 "past",    "off",     "out",      "about", "like"};
const WordSet kReferringPronouns{"it", "its", "them", "their"};
// Parts of an object that "at the X of" names ("at the top of the shelf"): not a relation.
const WordSet kPartWords{"top", "bottom", "edge", "corner", "back", "front", "side", "end",
                         "middle", "center", "centre", "foot", "head"};
const WordSet kEmptyNouns{"one", "ones", "thing", "things", "something", "anything", "stuff"};
// Words that count ("the table with the most chairs") and numbers ("with three chairs").
const WordSet kQuantityWords{"most", "fewest", "least", "more", "fewer", "less", "many", "lots",
                             "several", "few", "no", "multiple"};
const WordSet kNumberWords{"one", "two",   "three",  "four", "five", "six",  "seven", "eight",
                           "nine", "ten", "eleven", "twelve", "2", "3", "4", "5", "6", "7", "8"};
// How an object is rather than what stands by it: "the toilet with the lid open".
const WordSet kStateWords{"open", "opened", "closed", "shut", "down", "up", "off", "ajar",
                          "raised", "lowered", "folded", "unfolded", "drawn", "pulled", "empty",
                          "full", "on"};
// The middle of the room ("in the middle / center of the room").
const WordSet kMiddleWords{"middle", "center", "centre"};
// Politeness at the end of an utterance.
const std::vector<std::vector<std::string_view>> kTrailingPhrases{
    {"please"}, {"thanks"}, {"thank", "you"}, {"for", "me"}, {"now"}};
// Components and looks of an object, not objects of their own: "the chair with four legs", "the
// lamp with a white shade" say nothing about where the object is.
const WordSet kComponentWords{"leg",    "wheel",  "arm",     "armrest", "backrest", "seat",
                              "handle", "knob",   "drawer",  "lid",     "shade",    "screen",
                              "frame",  "panel",  "button",  "cord",    "pattern",  "design",
                              "stripe", "print",  "logo",    "color",   "colour",   "texture",
                              "finish", "surface", "writing", "cover",  "base",     "rim"};
// Words that start something other than an object's noun after a direction or "at": a
// viewpoint, a direction, a trailing word, another part ("on the left as you enter", "on the
// left now", "at the other end of", "at the base of").
const WordSet kStartsOtherPhrase{"left",   "right",  "front",   "back",     "rear",  "if",
                                 "when",   "while",  "as",      "assuming", "you",   "we",
                                 "i",      "facing", "looking", "now",      "there", "here",
                                 "please", "thanks", "thank",   "and",      "or",    "three",
                                 "other",  "either", "base",    "own"};
// Words that continue a phrase but never start an object's noun ("at least", "on the left
// hand", "the left drawer of").
const WordSet kNeverNounStart{"of", "hand", "least"};
const WordSet kNegations{"not", "no", "isnt", "arent", "never", "without", "except",
                         "excluding", "neither", "nor", "none"};
const WordSet kOrdinals{"first", "second", "third", "fourth", "fifth", "sixth", "last",
                        "1st",   "2nd",    "3rd",   "4th",    "5th",   "penultimate"};
// Size words the language has (a SizeOrder on the noun) and those it has not.
const std::map<std::string, SizeOrder, std::less<>> kSizeOrderWords{
    {"largest", SizeOrder::Largest},   {"biggest", SizeOrder::Largest},
    {"larger", SizeOrder::Largest},    {"bigger", SizeOrder::Largest},
    {"smallest", SizeOrder::Smallest}, {"littlest", SizeOrder::Smallest},
    {"tiniest", SizeOrder::Smallest},  {"smaller", SizeOrder::Smallest},
    {"littler", SizeOrder::Smallest},  {"tinier", SizeOrder::Smallest},
    {"tallest", SizeOrder::Tallest},   {"taller", SizeOrder::Tallest},
    {"shortest", SizeOrder::Shortest}, {"shorter", SizeOrder::Shortest}};
const WordSet kSizeWords{"widest",   "longest",  "highest",   "lowest",  "wider",
                         "longer",   "thinnest", "thickest",  "narrowest", "higher",
                         "lower",    "thinner",  "thicker",   "narrower"};
// Verbs that end the noun phrase of a leading "facing the Y" clause.
const WordSet kVerbs{"find", "choose", "select", "pick", "show", "locate", "identify", "grab",
                     "fetch", "bring", "point", "please", "get", "give", "highlight"};
// Adjectives that double as relation words; at the start of a noun phrase followed by a noun
// they describe it ("the far wall", "the left drawer", "the top shelf").
const WordSet kAdjectival{"far",    "near",  "left",  "right", "front", "back",  "rear",
                          "middle", "center", "centre", "top", "bottom", "upper", "lower",
                          "inner",  "outer", "side"};
const WordSet kSuperlativeFirst{"closest", "nearest", "farthest", "furthest"};

// ---------------------------------------------------------------------------------------------
// Plurals

const WordSet kNotPlural{"clothes", "pants", "shorts", "jeans", "trousers", "pajamas", "pyjamas",
                         "scissors", "pliers", "tongs", "tweezers", "binoculars", "goggles",
                         "headphones", "earphones", "stairs", "blinds", "series", "species",
                         "news", "lens", "canvas", "gas", "atlas", "christmas", "chess",
                         "thermos", "chaos", "sheep", "fish", "deer", "aircraft", "swiss",
                         "cosmos", "alias", "bias", "always", "perhaps", "this", "its", "has",
                         "was", "is", "yes", "us", "as"};

struct Irregular {
  std::string_view plural, singular;
};
// Also match as the end of a compound ("bookshelves" → "bookshelf").
constexpr std::array<Irregular, 10> kIrregularSuffix{{{"shelves", "shelf"},
                                                      {"knives", "knife"},
                                                      {"leaves", "leaf"},
                                                      {"halves", "half"},
                                                      {"scarves", "scarf"},
                                                      {"wolves", "wolf"},
                                                      {"loaves", "loaf"},
                                                      {"thieves", "thief"},
                                                      {"wives", "wife"},
                                                      {"calves", "calf"}}};
constexpr std::array<Irregular, 47> kIrregularWord{{{"lives", "life"},
                                                    {"men", "man"},
                                                    {"women", "woman"},
                                                    {"people", "person"},
                                                    {"children", "child"},
                                                    {"feet", "foot"},
                                                    {"teeth", "tooth"},
                                                    {"mice", "mouse"},
                                                    {"geese", "goose"},
                                                    {"oxen", "ox"},
                                                    {"dice", "die"},
                                                    {"cacti", "cactus"},
                                                    {"fungi", "fungus"},
                                                    {"indices", "index"},
                                                    {"matrices", "matrix"},
                                                    {"vertices", "vertex"},
                                                    {"criteria", "criterion"},
                                                    {"potatoes", "potato"},
                                                    {"tomatoes", "tomato"},
                                                    {"heroes", "hero"},
                                                    {"echoes", "echo"},
                                                    {"volcanoes", "volcano"},
                                                    {"mangoes", "mango"},
                                                    {"mosquitoes", "mosquito"},
                                                    {"buses", "bus"},
                                                    {"lenses", "lens"},
                                                    {"gases", "gas"},
                                                    {"canvases", "canvas"},
                                                    {"atlases", "atlas"},
                                                    {"quizzes", "quiz"},
                                                    {"movies", "movie"},
                                                    {"cookies", "cookie"},
                                                    {"pies", "pie"},
                                                    {"ties", "tie"},
                                                    {"lies", "lie"},
                                                    {"hoodies", "hoodie"},
                                                    {"zombies", "zombie"},
                                                    {"calories", "calorie"},
                                                    {"brownies", "brownie"},
                                                    {"smoothies", "smoothie"},
                                                    {"goalies", "goalie"},
                                                    {"niches", "niche"},
                                                    {"caches", "cache"},
                                                    {"headaches", "headache"},
                                                    {"moustaches", "moustache"},
                                                    {"mustaches", "mustache"},
                                                    {"thermoses", "thermos"}}};

// ---------------------------------------------------------------------------------------------
// Tokens

struct Token {
  std::string word;         // lower case; "," for a clause break
  bool possessive = false;  // "bed's" → {"bed", possessive}
  bool comma() const { return word == ","; }
};

bool isWordByte(unsigned char c) { return std::isalnum(c) || c >= 0x80 || c == '\''; }

void pushWord(std::string& word, std::vector<Token>& out) {
  if (word.empty()) return;
  static const WordSet kIsContractions{"it",    "that", "where", "what", "there",
                                       "here",  "who",  "which", "he",   "she"};
  std::string base = word;
  bool possessive = false;
  bool extra_is = false;
  if (base.ends_with("'s")) {
    base.resize(base.size() - 2);
    if (contains(kIsContractions, base)) extra_is = true;
    else possessive = true;
  } else if (base.size() > 1 && base.back() == '\'') {
    base.pop_back();
    possessive = true;
  }
  base.erase(std::remove(base.begin(), base.end(), '\''), base.end());
  word.clear();
  if (base.empty()) return;
  out.push_back({base, possessive});
  if (extra_is) out.push_back({"is", false});
}

std::vector<Token> tokenize(std::string_view text) {
  std::vector<Token> out;
  std::string word;
  for (std::size_t i = 0; i < text.size(); ++i) {
    auto c = static_cast<unsigned char>(text[i]);
    // U+2019 right single quotation mark as an apostrophe
    if (c == 0xE2 && i + 2 < text.size() && static_cast<unsigned char>(text[i + 1]) == 0x80 &&
        static_cast<unsigned char>(text[i + 2]) == 0x99) {
      word += '\'';
      i += 2;
      continue;
    }
    if (c == '`') c = '\'';
    if (isWordByte(c)) {
      word += static_cast<char>(std::tolower(c));
      continue;
    }
    pushWord(word, out);
    if (c == ',' || c == ';' || c == ':' || c == '.' || c == '!' || c == '?') {
      if (!out.empty() && !out.back().comma()) out.push_back({",", false});
    }
  }
  pushWord(word, out);
  while (!out.empty() && out.back().comma()) out.pop_back();
  return out;
}

// ---------------------------------------------------------------------------------------------
// QueryRelation phrases

struct Pattern {
  std::vector<std::string> words;
  QueryRelation relation;
};

// "?the" marks an optional article.
const std::vector<std::pair<QueryRelation, std::vector<std::string_view>>>& relationPhrases() {
  static const std::vector<std::pair<QueryRelation, std::vector<std::string_view>>> phrases{
      {QueryRelation::Closest,
       {"?the closest to", "?the closest", "?the nearest to", "?the nearest", "closer to",
        "closer", "close to", "close", "nearer to", "nearer", "?the most close to",
        "?the closest one to", "?the nearest one to"}},
      {QueryRelation::Farthest,
       {"?the farthest from", "?the farthest away from", "?the farthest", "?the farthest away",
        "?the furthest from", "?the furthest away from", "?the furthest", "?the furthest away",
        "far from", "far away from", "far", "far away", "farther from", "farther away from",
        "farther", "further from", "further away from", "further", "?the most distant from",
        "distant from", "away from", "?the farthest one from", "?the furthest one from"}},
      {QueryRelation::Near,
       {"next to", "beside", "besides", "near", "near to", "nearby", "close by", "by",
        "adjacent to", "alongside", "neighboring", "neighbouring", "by ?the side of",
        "at ?the side of", "against", "up against", "at ?the end of", "at ?the foot of",
        "at ?the head of"}},  // and "at" before an object's noun (matchCore)
      {QueryRelation::Between,
       {"between", "in between", "halfway between", "midway between", "in ?the middle of",
        "at ?the middle of", "middle of", "in ?the center of", "at ?the center of", "center of",
        "in ?the centre of", "at ?the centre of", "centre of", "in ?the middle between",
        "among", "amongst", "amid", "amidst"}},
      {QueryRelation::On,
       {"on", "on top of", "on ?the top of", "atop", "atop of", "upon", "onto", "supported by",
        "on top", "hanging from", "hangs from", "hung from", "suspended from", "dangling from"}},
      {QueryRelation::Under,
       {"under", "underneath", "beneath", "supporting", "supports", "support", "holding up",
        "underneath of"}},
      {QueryRelation::Above, {"above", "over", "higher than"}},
      {QueryRelation::Below, {"below", "lower than"}},
      {QueryRelation::Inside,
       {"inside", "inside of", "in", "within", "contained in", "contained within", "enclosed in"}},
      {QueryRelation::Contains, {"containing", "contains", "contain", "enclosing"}},
      {QueryRelation::Behind, {"behind"}},
  };
  return phrases;
}

std::vector<std::string> splitWords(std::string_view text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    auto end = text.find(' ', start);
    if (end == std::string_view::npos) end = text.size();
    if (end > start) out.emplace_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

// First word → patterns starting with it, longest first.
using PatternIndex = std::unordered_map<std::string, std::vector<Pattern>>;

const PatternIndex& patternIndex() {
  static const PatternIndex index = [] {
    PatternIndex out;
    for (const auto& [relation, phrases] : relationPhrases()) {
      for (auto phrase : phrases) {
        std::vector<std::vector<std::string>> variants{{}};
        for (const auto& w : splitWords(phrase)) {
          if (w == "?the") {
            const auto n = variants.size();
            for (std::size_t i = 0; i < n; ++i) {
              auto with = variants[i];
              with.push_back("the");
              variants.push_back(std::move(with));
            }
          } else {
            for (auto& v : variants) v.push_back(w);
          }
        }
        for (auto& v : variants) {
          auto& list = out[v.front()];
          const bool duplicate = std::any_of(list.begin(), list.end(),
                                             [&](const Pattern& p) { return p.words == v; });
          if (!duplicate) list.push_back({std::move(v), relation});
        }
      }
    }
    for (auto& [first, list] : out) {
      std::stable_sort(list.begin(), list.end(), [](const Pattern& a, const Pattern& b) {
        return a.words.size() > b.words.size();
      });
    }
    return out;
  }();
  return index;
}

// ---------------------------------------------------------------------------------------------
// The parse of one utterance

struct Fail {
  std::string reason;
};

std::string quote(const std::string& text) { return "'" + text + "'"; }

enum class AnchorMode {
  Explicit,    // a noun phrase follows: "left of the bed"
  Pronoun,     // "to its left": the viewpoint object
  Possessive,  // "to the bed's left": the noun phrase came before the direction word
  Implied,     // "on the left": no anchor given; the viewpoint object
  Room,        // "in the corner", "in the middle of the room": the room itself, no anchor
};

struct RelationMatch {
  QueryRelation relation{};
  std::size_t length = 0;  // tokens consumed
  AnchorMode mode = AnchorMode::Explicit;
  std::size_t anchor_begin = 0, anchor_end = 0;  // the possessive noun phrase
  std::string phrase;                            // the words, for messages
};

struct NounPhrase {
  std::vector<std::string> words;
  std::string pronoun;  // "it", "its", ... when the phrase is a pronoun
  bool count_two = false;
  std::optional<SizeOrder> size;  // "the largest chair"
  bool empty() const { return words.empty() && pronoun.empty(); }
  std::string text() const {
    std::string out;
    for (const auto& w : words) out += (out.empty() ? "" : " ") + w;
    return out.empty() ? pronoun : out;
  }
};

// Marks an anchor that refers to the viewpoint object ("its", or a bare "on the left").
constexpr std::string_view kViewpointRef = "\x01viewpoint";

class Parse {
 public:
  Parse(std::vector<Token> tokens, const std::unordered_map<std::string, std::string>& vocabulary,
        std::size_t vocabulary_max_words, int max_depth)
      : t_(std::move(tokens)),
        vocabulary_(vocabulary),
        vocabulary_max_words_(vocabulary_max_words),
        max_depth_(max_depth) {}

  QueryPlan run() {
    if (t_.empty()) throw Fail{"empty utterance"};
    skipLeading();
    // Leading viewpoint: "facing the front of the bed, pick the lamp to its left".
    std::optional<QueryPlan> viewpoint;
    std::string viewpoint_text;
    if (auto intro = matchFrameIntro(pos_)) {
      const std::size_t intro_begin = pos_;
      pos_ += *intro;
      if (atEnd() || pronounAt(pos_))
        throw Fail{"'" + joinTokens(intro_begin, pos_) + "' needs an object to face"};
      viewpoint = parseChain(0, Role::Viewpoint);
      viewpoint_text = nounTextOf(*viewpoint);
      skipLeading();
    }
    if (atEnd()) throw Fail{"empty target"};
    QueryPlan plan = parseChain(0, Role::Target);
    parseFurtherRelations(plan);

    // Trailing viewpoint: "..., facing it" / "when facing the bed".
    std::size_t save = pos_;
    skipCommas();
    if (auto intro = matchFrameIntro(pos_)) {
      const std::size_t intro_begin = pos_;
      pos_ += *intro;
      if (viewpoint) throw Fail{"two viewpoints given ('facing' twice)"};
      if (atEnd()) throw Fail{"'" + joinTokens(intro_begin, pos_) + "' needs an object to face"};
      if (pronounAt(pos_)) {
        const std::string word = t_[pos_].word;
        ++pos_;
        const std::vector<QueryPlan>* directional = firstDirectional(plan);
        if (!directional || directional->empty() || (*directional)[0].target == kViewpointRef) {
          throw Fail{"'" + joinTokens(intro_begin, pos_) + "': " + quote(word) +
                     " has nothing to refer to"};
        }
        viewpoint = (*directional)[0];
      } else {
        viewpoint = parseChain(0, Role::Viewpoint);
      }
      viewpoint_text = nounTextOf(*viewpoint);
    } else {
      pos_ = save;
    }
    // "the chair left of the desk, facing the bed, and closest to the door"; "this is a lamp,
    // facing the bed. it is on the left"
    parseFurtherRelations(plan);
    skipTrailing();
    if (!atEnd()) throw Fail{leftoverReason(plan)};

    if (viewpoint) {
      if (!firstDirectional(plan)) {
        const std::string what = plan.relation ? relationList(plan, true) : "no relation";
        throw Fail{"'facing the " + viewpoint_text +
                   "' sets the viewpoint of left/right/front/behind, but the utterance has " +
                   what};
      }
      attachViewpoint(plan, *viewpoint);
    } else if (!viewpoint_refs_.empty()) {
      throw Fail{viewpoint_refs_.front()};
    }
    return plan;
  }

 private:
  enum class Role { Target, Anchor, Viewpoint };

  // --- token helpers ---
  bool atEnd(std::size_t i) const { return i >= t_.size(); }
  bool atEnd() const { return atEnd(pos_); }
  const std::string& word(std::size_t i) const {
    static const std::string kNone;
    return i < t_.size() ? t_[i].word : kNone;
  }
  bool is(std::size_t i, std::string_view w) const { return i < t_.size() && t_[i].word == w; }
  bool in(std::size_t i, const WordSet& set) const {
    return i < t_.size() && contains(set, t_[i].word);
  }
  bool commaAt(std::size_t i) const { return i < t_.size() && t_[i].comma(); }
  bool pronounAt(std::size_t i) const { return in(i, kReferringPronouns); }
  void skipCommas() {
    while (commaAt(pos_)) ++pos_;
  }
  std::string joinTokens(std::size_t begin, std::size_t end) const {
    std::string out;
    for (std::size_t i = begin; i < end && i < t_.size(); ++i) {
      if (t_[i].comma()) continue;
      out += (out.empty() ? "" : " ") + t_[i].word + (t_[i].possessive ? "'s" : "");
    }
    return out;
  }

  // Longest phrase of `phrases` starting at i, as a token count (0: none).
  std::size_t matchPhrases(std::size_t i, const std::vector<std::vector<std::string_view>>& phrases) const {
    std::size_t best = 0;
    for (const auto& phrase : phrases) {
      if (phrase.size() <= best) continue;
      bool ok = true;
      for (std::size_t k = 0; k < phrase.size() && ok; ++k) ok = is(i + k, phrase[k]);
      if (ok) best = phrase.size();
    }
    return best;
  }

  // "find", "show me", "where is", "please", ... at the start.
  void skipLeading() {
    static const std::vector<std::vector<std::string_view>> kLeading = [] {
      std::vector<std::vector<std::string_view>> out;
      for (std::string_view p :
           {"please", "kindly", "can you", "could you", "would you", "will you", "can i",
            "help me", "i want you to", "i want to", "i would like to", "id like to", "i want",
            "i need", "i am looking for", "im looking for", "looking for", "find", "find me",
            "locate", "select", "choose", "pick", "pick out", "pick up", "show", "show me",
            "point to", "point at", "point out", "identify", "get", "get me", "give me", "grab",
            "fetch", "bring", "bring me", "go to", "navigate to", "move to", "walk to",
            "take me to", "look for", "search for", "where is", "where are", "which is",
            "which one is", "what is", "is there", "are there", "there is", "there are",
            "tell me", "tell me where", "detect", "highlight", "out"}) {
        std::vector<std::string_view> words;
        std::size_t start = 0;
        while (start < p.size()) {
          auto end = p.find(' ', start);
          if (end == std::string_view::npos) end = p.size();
          words.push_back(p.substr(start, end - start));
          start = end + 1;
        }
        out.push_back(std::move(words));
      }
      return out;
    }();
    static const WordSet kThis{"this", "it", "that", "here"};
    for (;;) {
      skipCommas();
      // "this is a brown chair", "it's the lamp …": only before an article, so that "it is
      // next to the bed" still says that 'it' names nothing.
      if (in(pos_, kThis) && is(pos_ + 1, "is") && in(pos_ + 2, kArticles)) {
        pos_ += 2;
        continue;
      }
      const std::size_t n = matchPhrases(pos_, kLeading);
      if (n == 0) return;
      pos_ += n;
    }
  }

  // "please", "thanks", "for me" at the end.
  void skipTrailing() {
    for (;;) {
      skipCommas();
      const std::size_t n = matchPhrases(pos_, kTrailingPhrases);
      if (n == 0) return;
      pos_ += n;
    }
  }

  // --- viewpoint ---
  // "facing", "when facing the front of", "if you are looking at", ...: tokens consumed.
  std::optional<std::size_t> matchFrameIntro(std::size_t i) const {
    static const WordSet kWhen{"if", "when", "while", "as", "assuming"};
    static const WordSet kSubject{"you", "one", "we", "i"};
    static const WordSet kBe{"are", "re", "were", "am", "is"};
    static const WordSet kStand{"standing", "stand", "sitting"};
    static const WordSet kFace{"facing", "face", "faces"};
    static const WordSet kToward{"towards", "toward"};
    static const WordSet kLook{"looking", "look", "looks"};
    static const WordSet kAtToward{"at", "towards", "toward"};
    std::size_t j = i;
    if (in(j, kWhen)) ++j;
    if (in(j, kSubject)) ++j;
    if (in(j, kBe)) ++j;
    if (in(j, kStand)) ++j;
    if (in(j, kFace)) {
      ++j;
      if (in(j, kToward)) ++j;
    } else if (in(j, kLook) && in(j + 1, kAtToward)) {
      j += 2;
    } else {
      return std::nullopt;
    }
    std::size_t k = j;
    if (in(k, kArticles)) ++k;
    if (is(k, "front") && is(k + 1, "of")) return k + 2 - i;
    if (is(k, "front") && is(k + 1, "side") && is(k + 2, "of")) return k + 3 - i;
    return j - i;
  }

  // The anchors of the first left/right/front/behind relation: the plan's own relation and
  // conditions, then those inside its anchors (the conditions' included); nullptr: none.
  static const std::vector<QueryPlan>* firstDirectional(const QueryPlan& plan) {
    if (plan.relation && isDirectional(*plan.relation)) return &plan.anchors;
    for (const auto& cond : plan.conditions)
      if (isDirectional(cond.relation)) return &cond.anchors;
    for (const auto& anchor : plan.anchors)
      if (const auto* found = firstDirectional(anchor)) return found;
    for (const auto& cond : plan.conditions)
      for (const auto& anchor : cond.anchors)
        if (const auto* found = firstDirectional(anchor)) return found;
    return nullptr;
  }

  static void attachViewpoint(QueryPlan& plan, const QueryPlan& viewpoint) {
    if (plan.target == kViewpointRef) {
      plan = viewpoint;
      return;
    }
    forEachSubPlan(plan, [&](QueryPlan& sub) { attachViewpoint(sub, viewpoint); });
    if (hasDirectional(plan)) plan.facing = viewpoint;
  }

  // --- relations ---
  // The end of a run of words from i that can only be an object's noun (no function word, part,
  // size or direction word, possessive or relation word): i when there is none. Looks at words
  // alone, so that the relation matchers that call it do not recurse.
  std::size_t plainNounEnd(std::size_t i) const {
    std::size_t k = i;
    while (k < i + 4 && !atEnd(k) && !commaAt(k) && !t_[k].possessive) {
      const std::string& w = t_[k].word;
      if (startsOtherPhrase(w) || contains(kNeverNounStart, w) || contains(kPartWords, w) ||
          contains(kEmptyNouns, w) || contains(kOrdinals, w) || contains(kCountTwo, w) ||
          contains(kSizeWords, w) || kSizeOrderWords.count(w))
        break;
      ++k;
    }
    return k;
  }

  // Does a phrase end before token i (the end, a comma, or a word that starts something else)?
  bool phraseBoundary(std::size_t i) const {
    return atEnd(i) || commaAt(i) || startsOtherPhrase(t_[i].word);
  }

  // A function word, relation word or the start of a viewpoint or trailing phrase.
  static bool startsOtherPhrase(const std::string& w) {
    return contains(kDeterminers, w) || contains(kClauseWords, w) || contains(kParticiples, w) ||
           contains(kIntensifiers, w) || contains(kOtherPrepositions, w) ||
           contains(kReferringPronouns, w) || contains(kNegations, w) ||
           contains(kStartsOtherPhrase, w) || patternIndex().count(w);
  }

  // left / right / front / back with their prefixes: "to the left of", "on its right side",
  // "in front of", "at the back of", "to the bed's left", "left".
  std::optional<RelationMatch> matchDirectional(std::size_t i) const {
    static const WordSet kPrefixes{"to", "on", "at", "in"};
    static const WordSet kDirections{"left", "right", "front", "back", "rear"};
    static const WordSet kPossessivePronouns{"its", "their"};
    std::size_t j = i;
    const bool prefix = in(j, kPrefixes);
    if (prefix) ++j;
    RelationMatch m;
    m.mode = AnchorMode::Explicit;
    if (in(j, kArticles)) {
      ++j;
    } else if (in(j, kPossessivePronouns)) {
      m.mode = AnchorMode::Pronoun;
      ++j;
    }
    if (prefix && m.mode == AnchorMode::Explicit && !in(j, kDirections)) {
      // "to the bed's left": a possessive noun phrase, then the direction.
      std::size_t k = j;
      while (k < t_.size() && !t_[k].comma() && !t_[k].possessive && k < j + 4) ++k;
      if (k < t_.size() && t_[k].possessive && in(k + 1, kDirections)) {
        m.mode = AnchorMode::Possessive;
        m.anchor_begin = j;
        m.anchor_end = k + 1;
        j = k + 1;
      }
    }
    if (!in(j, kDirections)) return std::nullopt;
    const std::string& dir = word(j);
    ++j;
    bool side = false;
    if ((dir == "left" || dir == "right") && is(j, "hand") && is(j + 1, "side")) {
      j += 2;
      side = true;
    } else if (is(j, "side")) {
      ++j;
      side = true;
    }
    bool of = false;
    if (m.mode == AnchorMode::Explicit && is(j, "of")) {
      ++j;
      of = true;
    }
    // "on the left nightstand", "in the right drawer (of the desk)": an adjective of the anchor
    // of "on" / "in"; not "on the left now", "on the left end of the table"
    if (prefix && !side && !of && m.mode == AnchorMode::Explicit && (is(i, "on") || is(i, "in")) &&
        (dir == "left" || dir == "right")) {
      const std::size_t end = plainNounEnd(j);
      if (end > j && (phraseBoundary(end) || is(end, "of"))) return std::nullopt;
    }
    if (dir == "front" || dir == "back" || dir == "rear") {
      if (!prefix && !of) return std::nullopt;
      // "in the back" alone is a bare direction; "in the back seat" is not a relation
      if (dir == "back" && is(i, "in") && !of &&
          !(atEnd(j) || commaAt(j) || matchFrameIntro(j)))
        return std::nullopt;
    }
    if (!prefix && !of && m.mode == AnchorMode::Explicit && !side) {
      // a bare "left" is a relation only at the end of its clause ("the lamp left")
      if (!(atEnd(j) || commaAt(j) || matchFrameIntro(j))) return std::nullopt;
    }
    if (m.mode == AnchorMode::Explicit && !of) m.mode = AnchorMode::Implied;
    if (dir == "left") m.relation = QueryRelation::Left;
    else if (dir == "right") m.relation = QueryRelation::Right;
    else if (dir == "front") m.relation = QueryRelation::Front;
    else m.relation = QueryRelation::Behind;
    m.length = j - i;
    m.phrase = joinTokens(i, j);
    return m;
  }

  // "in the corner (of the room)", "closest to the corner", "in the middle / center of the
  // room": a place in the room; the phrase must end there ("in the corner of the desk" names a
  // part of the desk, "in the middle of the bed and the door" is between).
  std::optional<RelationMatch> matchRoomPlace(std::size_t i) const {
    static const std::vector<std::vector<std::string_view>> kCornerLead{
        {"in"},     {"at"},         {"into"},       {"near"},    {"next", "to"},
        {"by"},     {"beside"},     {"close", "to"}, {"closest", "to"}, {"nearest", "to"},
        {"nearest"}, {"closest"},   {"closer", "to"}};
    static const std::vector<std::vector<std::string_view>> kMiddleLead{
        {"in"},      {"at"},       {"near"},      {"close", "to"}, {"closest", "to"},
        {"nearest", "to"}, {"nearest"}, {"toward"}, {"towards"}};
    static const WordSet kRoomWords{"room", "floor", "space", "area"};
    for (const bool corner : {true, false}) {
      const std::size_t lead = matchPhrases(i, corner ? kCornerLead : kMiddleLead);
      if (lead == 0) continue;
      std::size_t j = i + lead;
      if (!(is(j, "the") || (corner && is(j, "a")))) continue;
      ++j;
      if (corner ? !(is(j, "corner") && !t_[j].possessive) : !in(j, kMiddleWords)) continue;
      ++j;
      const bool of_room =
          is(j, "of") && (is(j + 1, "the") || is(j + 1, "this")) && in(j + 2, kRoomWords);
      if (of_room) j += 3;
      if (!corner && !of_room) continue;  // "the pillow in the middle": the middle one of them
      // "in the middle between the bed and the desk", "… of the room and the kitchen": between
      const bool second_anchor = !corner && is(j, "and") && (is(j + 1, "the") || is(j + 1, "a")) &&
                                 !is(j + 2, "one");
      if (is(j, "of") || is(j, "between") || second_anchor || !phraseBoundary(j)) continue;
      RelationMatch m;
      m.relation = corner ? QueryRelation::Corner : QueryRelation::Middle;
      m.length = j - i;
      m.mode = AnchorMode::Room;
      m.phrase = joinTokens(i, j);
      return m;
    }
    return std::nullopt;
  }

  std::optional<RelationMatch> matchCore(std::size_t i) const {
    if (auto room = matchRoomPlace(i)) return room;
    std::optional<RelationMatch> best = matchDirectional(i);
    if (atEnd(i) || commaAt(i)) return best;
    const auto& index = patternIndex();
    auto it = index.find(t_[i].word);
    if (it == index.end()) return best;
    for (const auto& pattern : it->second) {
      if (best && best->length >= pattern.words.size()) break;
      bool ok = true;
      for (std::size_t k = 0; k < pattern.words.size() && ok; ++k) {
        ok = is(i + k, pattern.words[k]) && !t_[i + k].possessive;
      }
      if (!ok) continue;
      RelationMatch m;
      m.relation = pattern.relation;
      m.length = pattern.words.size();
      m.phrase = joinTokens(i, i + m.length);
      return m;
    }
    // "at the desk" is beside it, when an object's noun follows: "at the (far) end of the
    // table", "at the top" name a part of an object, not a place beside it
    if (!best && is(i, "at")) {
      const std::size_t k = in(i + 1, kArticles) ? i + 2 : i + 1;
      const std::size_t end = plainNounEnd(k);
      if (end > k && phraseBoundary(end)) {
        best = RelationMatch{};
        best->relation = QueryRelation::Near;
        best->length = 1;
        best->phrase = "at";
      }
    }
    return best;
  }

  // A relation phrase at i, after an optional intensifier ("right next to").
  std::optional<RelationMatch> matchRelation(std::size_t i) const {
    if (in(i, kIntensifiers)) {
      if (auto m = matchCore(i + 1)) {
        m->length += 1;
        m->phrase = joinTokens(i, i + m->length);
        return m;
      }
    }
    return matchCore(i);
  }

  // Clause words and participles, then a relation: "that is placed on", ", which is next to".
  // A comma may only precede the relation of the utterance's target (or viewpoint): in an
  // anchor it would hide which object the relation describes.
  std::optional<RelationMatch> matchClauseRelation(std::size_t i, bool allow_comma = false) const {
    std::size_t j = i;
    // a participle that starts a relation ("hanging from") stays
    while ((allow_comma && commaAt(j)) || in(j, kClauseWords) ||
           (in(j, kParticiples) && !matchCore(j)))
      ++j;
    auto m = matchRelation(j);
    // "that is the one closest to the door": the clause's "(the) one" is the noun it describes
    if (!m && j > i) {
      const std::size_t one = is(j, "one") ? j + 1 : (is(j, "the") && is(j + 1, "one") ? j + 2 : j);
      if (one != j && (m = matchRelation(one))) j = one;
    }
    if (m) m->length += j - i;
    return m;
  }

  // --- noun phrases ---
  bool vocabularyPhraseAt(std::size_t i, std::size_t& length) const {
    if (vocabulary_max_words_ < 2) return false;
    for (std::size_t n = std::min(vocabulary_max_words_, t_.size() - i); n >= 2; --n) {
      std::string phrase;
      bool ok = true;
      for (std::size_t k = 0; k < n && ok; ++k) {
        const Token& tok = t_[i + k];
        ok = !tok.comma() && (!tok.possessive || k + 1 == n);
        phrase += (k ? " " : "") + tok.word;
      }
      if (!ok) continue;
      if (vocabulary_.count(phrase)) {
        length = n;
        return true;
      }
    }
    return false;
  }

  void rejectUnsupported(std::size_t i) const {
    const std::string& w = word(i);
    if (contains(kNegations, w)) throw Fail{"negation (" + quote(w) + ") is not supported"};
    if (contains(kOrdinals, w)) throw Fail{"ordinals (" + quote(w) + ") are not supported"};
    if (const auto s = kSizeOrderWords.find(w); s != kSizeOrderWords.end()) {
      if (is(i + 1, "than"))
        throw Fail{"comparisons with another object (" + quote(w + " than") +
                   ") are not supported: say 'the " + std::string(sizeOrderName(s->second)) + " X'"};
      throw Fail{"a size word describes a noun (" + quote(w) + "): say 'the " +
                 std::string(sizeOrderName(s->second)) + " X'"};
    }
    if (contains(kSizeWords, w)) {
      throw Fail{"size comparisons other than largest, smallest, tallest and shortest (" +
                 quote(w) + ") are not supported"};
    }
    if (w == "or") throw Fail{"'or' is not supported: name one object"};
  }

  // Does a noun phrase end before token i?
  bool nounEndsAt(std::size_t i, Role role) const {
    if (atEnd(i) || commaAt(i)) return true;
    const std::string& w = t_[i].word;
    if (w == "and" || w == "or" || contains(kDeterminers, w) || contains(kClauseWords, w) ||
        contains(kOtherPrepositions, w) || contains(kReferringPronouns, w) ||
        contains(kNegations, w))
      return true;
    if (role == Role::Viewpoint && contains(kVerbs, w)) return true;
    if (w == "please" || w == "thanks" || w == "having" || w == "now") return true;
    if (w == "thank" && is(i + 1, "you")) return true;
    if (matchFrameIntro(i)) return true;
    return matchClauseRelation(i).has_value();
  }

  NounPhrase parseNoun(Role role) {
    static const WordSet kOfSideHand{"of", "side", "hand"};
    NounPhrase np;
    while (in(pos_, kDeterminers) || in(pos_, kCountTwo)) {
      if (in(pos_, kCountTwo)) np.count_two = true;
      ++pos_;
    }
    if (is(pos_, "one") && is(pos_ + 1, "of")) {  // "one of the chairs"
      pos_ += 2;
      while (in(pos_, kDeterminers) || in(pos_, kCountTwo)) ++pos_;
    }
    if (pronounAt(pos_)) {
      np.pronoun = t_[pos_].word;
      ++pos_;
      return np;
    }
    while (!atEnd() && !commaAt(pos_)) {
      // "drawer of the dresser": an article after "of" stays inside the phrase
      if (!np.words.empty() && np.words.back() == "of" && in(pos_, kArticles)) {
        ++pos_;
        continue;
      }
      if (const auto s = kSizeOrderWords.find(word(pos_)); s != kSizeOrderWords.end()) {
        const std::string w = word(pos_);
        if (np.size) throw Fail{"two size words in one noun phrase (" + quote(w) + ")"};
        if (is(pos_ + 1, "than")) rejectUnsupported(pos_);  // "taller than the table"
        ++pos_;
        if (np.words.empty()) {
          // "the larger of the two chairs", "the biggest one of the chairs"
          if (is(pos_, "one") && is(pos_ + 1, "of")) ++pos_;
          if (is(pos_, "of")) ++pos_;
          while (in(pos_, kDeterminers) || in(pos_, kCountTwo)) ++pos_;
        } else if (nounEndsAt(pos_, role)) {
          throw Fail{"a size word goes before its noun (" + quote(w) + " after " +
                     quote(np.text()) + "): say 'the " + std::string(sizeOrderName(s->second)) + " " +
                     np.text() + "'"};
        }
        np.size = s->second;
        continue;
      }
      // "the bigger chair of the two", "the smallest pillow of them"
      if (np.size && !np.words.empty() && is(pos_, "of")) {
        std::size_t k = pos_ + 1;
        while (in(k, kArticles)) ++k;
        if ((in(k, kCountTwo) || is(k, "them") || is(k, "three") || is(k, "all")) &&
            nounEndsAt(k + 1, role)) {
          pos_ = k + 1;
          break;
        }
      }
      rejectUnsupported(pos_);
      std::size_t vocab_length = 0;
      if (vocabularyPhraseAt(pos_, vocab_length)) {
        for (std::size_t k = 0; k < vocab_length; ++k) np.words.push_back(t_[pos_ + k].word);
        pos_ += vocab_length;
        if (t_[pos_ - 1].possessive) break;
        continue;
      }
      if (np.words.empty()) {
        const bool adjective = in(pos_, kAdjectival) && !atEnd(pos_ + 1) &&
                               !commaAt(pos_ + 1) && !in(pos_ + 1, kOfSideHand) &&
                               !nounEndsAt(pos_ + 1, role) && !in(pos_ + 1, kParticiples);
        if (!adjective && (matchRelation(pos_) || nounEndsAt(pos_, role))) break;
      } else if (nounEndsAt(pos_, role)) {
        break;
      }
      np.words.push_back(t_[pos_].word);
      ++pos_;
      if (t_[pos_ - 1].possessive) break;
    }
    return np;
  }

  std::string nounTextOf(const QueryPlan& plan) const { return nounText(plan); }

  // The plan node of a noun phrase: class name, attributes, size, vocabulary lookup.
  QueryPlan makeNoun(const NounPhrase& np) const {
    QueryPlan plan = nounPlan(np);
    plan.size = np.size;
    return plan;
  }

  QueryPlan nounPlan(const NounPhrase& np) const {
    std::vector<std::string> words = np.words;
    if (words.back() == "of") throw Fail{"noun phrase " + quote(np.text()) + " ends in 'of'"};
    if (words.size() == 1 && contains(kEmptyNouns, words[0]))
      throw Fail{"empty target: " + quote(words[0]) + " names no object"};
    const std::size_t head = headIndex(words);
    std::vector<std::string> singular = words;
    singular[head] = singularize(words[head]);
    // "the far corner", "farthest from the corner", "the corner of the desk", "the pillow in
    // the middle": places, no objects
    if (singular[head] == "corner")
      throw Fail{quote(np.text()) + " is a place, not an object: say 'in the corner' or 'closest "
                 "to the corner' (of the room), or where it is beside an object"};
    if (contains(kMiddleWords, singular[head]))
      throw Fail{quote(np.text()) + " is a place, not an object: say 'in the middle of the room' "
                 "or 'between the Y and the Z'"};
    QueryPlan plan;
    if (!vocabulary_.empty()) {
      for (std::size_t begin = 0; begin < words.size(); ++begin) {
        for (const auto* form : {&words, &singular}) {
          std::string phrase;
          for (std::size_t k = begin; k < words.size(); ++k)
            phrase += (k > begin ? " " : "") + (*form)[k];
          auto it = vocabulary_.find(phrase);
          if (it == vocabulary_.end()) continue;
          plan.target = it->second;
          plan.attributes.assign(words.begin(), words.begin() + static_cast<long>(begin));
          return plan;
        }
      }
      plan.unknown = true;
    }
    for (const auto& w : singular) plan.target += (plan.target.empty() ? "" : " ") + w;
    return plan;
  }

  // The head noun of a non-empty phrase: the last word, or the word before "of" ("case of water
  // bottles").
  static std::size_t headIndex(const std::vector<std::string>& words) {
    for (std::size_t k = 1; k < words.size(); ++k)
      if (words[k] == "of") return k - 1;
    return words.empty() ? 0 : words.size() - 1;
  }

  // The head noun of a plan's target ("case" of "case of water bottles").
  static std::string headNoun(const std::string& target) {
    std::vector<std::string> words;
    std::istringstream in(target);
    for (std::string w; in >> w;) words.push_back(std::move(w));
    return words.empty() ? std::string() : words[headIndex(words)];
  }

  bool isPlural(const NounPhrase& np) const {
    if (np.words.empty()) return false;
    const std::string& head = np.words[headIndex(np.words)];
    return singularize(head) != head;
  }

  QueryPlan viewpointRef(const std::string& message) {
    viewpoint_refs_.push_back(message);
    return targetPlan(std::string(kViewpointRef));
  }

  std::string relationWords(const RelationMatch& m) const { return quote(m.phrase); }

  // --- chains ---
  // A noun phrase and, optionally, its relation to anchor(s), each anchor parsed the same way.
  QueryPlan parseChain(int depth, Role role) {
    while (in(pos_, kDeterminers)) ++pos_;
    // "the closest chair to the door", "the farthest lamp from the bed"
    if (in(pos_, kSuperlativeFirst) && !atEnd(pos_ + 1) && !nounEndsAt(pos_ + 1, role)) {
      const std::string superlative = t_[pos_].word;
      const QueryRelation relation = (superlative == "closest" || superlative == "nearest")
                                    ? QueryRelation::Closest
                                    : QueryRelation::Farthest;
      ++pos_;
      NounPhrase np = parseNoun(role);
      if (np.words.empty()) throw Fail{"empty target after " + quote(superlative)};
      checkDepth(depth);
      QueryPlan plan = makeNoun(np);
      plan.relation = relation;
      static const WordSet kToFrom{"to", "from"};
      if (!in(pos_, kToFrom)) {
        throw Fail{quote(superlative) + " needs an anchor ('the " + superlative + " " +
                   np.text() + " to' what?)"};
      }
      const std::string prep = t_[pos_].word;
      ++pos_;
      plan.anchors.push_back(parseAnchor(depth, quote(superlative + " " + np.text() + " " + prep)));
      return plan;
    }

    NounPhrase np = parseNoun(role);
    if (!np.pronoun.empty()) {
      if (role != Role::Anchor)
        throw Fail{"empty target: " + quote(np.pronoun) + " does not name an object"};
      return viewpointRef(quote(np.pronoun) + " has nothing to refer to: name the object or " +
                          "the viewpoint ('facing the Y, the X on its left')");
    }
    if (np.words.empty()) {
      if (role == Role::Anchor) return QueryPlan{};  // the caller names what is missing
      if (auto m = matchClauseRelation(pos_))
        throw Fail{"empty target before " + relationWords(*m)};
      if (atEnd()) throw Fail{"empty target"};
      throw Fail{"empty target before " + quote(word(pos_))};
    }
    QueryPlan plan = makeNoun(np);
    if (parseWithClause(plan, depth)) return plan;
    auto m = matchClauseRelation(pos_, role != Role::Anchor);
    if (!m) return plan;
    // "the lamp on the table is next to the bed": the verb's subject is the target
    if (role == Role::Anchor && in(pos_, kFiniteVerbs)) return plan;
    parseRelation(plan, *m, depth);
    return plan;
  }

  // The relation `m` (matched at pos_) of `plan` and its anchors.
  void parseRelation(QueryPlan& plan, const RelationMatch& m, int depth) {
    checkDepth(depth);
    const std::size_t relation_begin = pos_;
    pos_ += m.length;
    plan.relation = m.relation;
    const std::string phrase = quote(m.phrase);

    if (m.mode == AnchorMode::Room) return;  // the walls are the reference
    if (m.relation == QueryRelation::Between) {
      parseBetween(plan, depth, phrase);
      return;
    }
    if (m.mode == AnchorMode::Pronoun) {
      plan.anchors.push_back(viewpointRef(quote(joinTokens(relation_begin, pos_)) +
                                          ": 'its' has nothing to refer to; say 'facing the Y, ...'"));
      return;
    }
    if (m.mode == AnchorMode::Possessive) {
      const std::size_t after = pos_;
      pos_ = m.anchor_begin;
      NounPhrase owner = parseNoun(Role::Anchor);
      pos_ = after;
      if (owner.words.empty()) throw Fail{phrase + " needs an anchor"};
      plan.anchors.push_back(makeNoun(owner));
      return;
    }
    // Explicit: the anchor follows; a direction without one refers to the viewpoint.
    const std::size_t probe = pos_;
    if (m.mode == AnchorMode::Implied ||
        (isDirectional(m.relation) &&
         (atEnd(probe) || commaAt(probe) || matchFrameIntro(probe) || is(probe, "please")))) {
      plan.anchors.push_back(viewpointRef(phrase + " needs an anchor: say 'the X " +
                                          directionPhrase(m.relation, "the Y") +
                                          "' or 'facing the Y, the X " +
                                          directionPhrase(m.relation, "it") + "'"));
      return;
    }
    plan.anchors.push_back(parseAnchor(depth, phrase));
  }

  // A second sentence that places the target the first one named (ScanRefer-style):
  // "this is a brown chair. it is next to the table", "a lamp; the lamp sits on the desk".
  // Its subject is "it", "this", "that" or the target's head noun with a determiner; nothing
  // is consumed when no relation follows the subject.
  // Returns whether it consumed one.
  bool parseSecondSentence(QueryPlan& plan) {
    if (!commaAt(pos_)) return false;
    const std::size_t subject = pos_;
    const std::size_t j = secondSentenceSubjectEnd(plan, pos_);
    if (j == subject) return false;
    // A sentence after the first relation adds a condition ("it is next to the table. it is in
    // front of the window").
    const bool as_condition = plan.relation.has_value();
    QueryPlan condition = targetPlan(plan.target);
    QueryPlan& into = as_condition ? condition : plan;
    pos_ = j;
    if (auto m = matchClauseRelation(j)) {
      parseRelation(into, *m, 0);
    } else if (!((is(j, "has") || is(j, "have")) && parseWithClause(into, 0, true))) {
      pos_ = subject;  // "this is a table. it has a lamp on it" above
      return false;
    }
    takeSubjectSize(plan, subject, j);
    if (as_condition) addCondition(plan, std::move(condition));
    parseConditions(plan);
    return true;
  }

  // A size word in a second sentence's subject is the target's ("a chair. the biggest chair is
  // next to the desk"); one that contradicts the first sentence's fails.
  void takeSubjectSize(QueryPlan& plan, std::size_t begin, std::size_t end) const {
    for (std::size_t k = begin; k < end; ++k) {
      const auto s = kSizeOrderWords.find(word(k));
      if (s == kSizeOrderWords.end()) continue;
      if (plan.size && *plan.size != s->second)
        throw Fail{"two size words for " + quote(plan.target) + " (" +
                   quote(std::string(sizeOrderName(*plan.size))) + " and " +
                   quote(std::string(sizeOrderName(s->second))) + ")"};
      plan.size = s->second;
    }
  }

  // The end of a second sentence's subject that starts at or after the commas at i ("it",
  // "this", "that", "the [brown] chair"), or i when there is none.
  std::size_t secondSentenceSubjectEnd(const QueryPlan& plan, std::size_t i) const {
    std::size_t j = i;
    while (commaAt(j)) ++j;
    if (j == i) return i;
    if (in(j, kDeterminers)) {
      // "the [brown] chair" followed by what a clause starts with (not "the chair's back",
      // not "the desk lamp" after "a desk")
      const std::string head = headNoun(plan.target);
      for (std::size_t k = j + 1; k < j + 4 && !atEnd(k) && !commaAt(k); ++k) {
        if (t_[k].word != head) continue;
        const std::size_t n = k + 1;
        if (!t_[k].possessive && (in(n, kClauseWords) || in(n, kParticiples) || is(n, "has") ||
                                  is(n, "have") || matchRelation(n)))
          return n;
        break;
      }
    }
    // "this one is closer to the door"
    if ((is(j, "this") || is(j, "that") || is(j, "the")) && is(j + 1, "one")) return j + 2;
    if (is(j, "it") || is(j, "this") || is(j, "that")) return j + 1;
    return i;
  }

  // The target's relations after its first: conditions, then each further sentence's.
  void parseFurtherRelations(QueryPlan& plan) {
    parseConditions(plan);
    while (parseSecondSentence(plan)) {
    }
  }

  // Further relations of the target, each after "and", a comma or a finite verb: "the chair next
  // to the desk and closest to the window", "the pillow on the bed, nearest the lamp", "the lamp
  // on the table is next to the bed".
  void parseConditions(QueryPlan& plan) {
    if (!plan.relation) return;
    while (parseCondition(plan)) {
    }
  }

  // One further relation of the target at pos_; false, with nothing consumed, when none starts
  // there.
  bool parseCondition(QueryPlan& plan) {
    std::size_t j = pos_;
    const bool comma = commaAt(j);
    while (commaAt(j)) ++j;
    const bool joined = is(j, "and");
    if (joined) {
      ++j;
      // "and it is in front of the window", "and the one closest to the window"
      if ((is(j, "it") || is(j, "this")) && in(j + 1, kClauseWords)) ++j;
      if (is(j, "the") && is(j + 1, "one")) j += 2;
      else if (is(j, "one")) ++j;
      rejectUnsupported(j);  // "and not near the door"
    } else if (!comma && !in(j, kFiniteVerbs) && !endsWithRoomRelation(plan)) {
      // a relation right after an anchor describes the anchor; a room place has none
      return false;
    }
    QueryPlan condition = targetPlan(plan.target);
    const std::size_t before = pos_;
    pos_ = j;
    // "and with a pillow on it", "and that has a lamp on it", "in the corner with a lamp"
    if ((joined || endsWithRoomRelation(plan)) && parseWithClause(condition, 0, joined)) {
      addCondition(plan, std::move(condition));
      return true;
    }
    const auto m = matchClauseRelation(j);
    if (!m) {
      pos_ = before;
      return false;
    }
    // ", which is next to the bed" after an anchor may describe the anchor or the target
    if (comma && !joined && (is(j, "which") || is(j, "who")) && !endsWithRoomRelation(plan))
      throw Fail{quote(joinTokens(j, j + m->length)) + " after a comma may describe " +
                 quote(lastNoun(plan)) + " or " + quote(nounText(plan)) + ": say 'and " +
                 m->phrase + "' for " + quote(nounText(plan)) + ", or drop the comma for " +
                 quote(lastNoun(plan))};
    parseRelation(condition, *m, 0);
    addCondition(plan, std::move(condition));
    return true;
  }

  // Is the plan's last relation a place in the room ("the chair in the corner next to the
  // window": no anchor that "next to" could describe)?
  static bool endsWithRoomRelation(const QueryPlan& plan) {
    if (!plan.relation) return false;
    return isRoomRelation(plan.conditions.empty() ? *plan.relation : plan.conditions.back().relation);
  }

  // `condition`'s relation and anchors as a further condition of the target.
  void addCondition(QueryPlan& plan, QueryPlan condition) const {
    if (plan.conditions.size() >= static_cast<std::size_t>(kMaxConditions))
      throw Fail{"too many relations for " + quote(nounText(plan)) + " (at most " +
                 std::to_string(kMaxConditions + 1) + " per object)"};
    plan.conditions.push_back({*condition.relation, std::move(condition.anchors)});
  }

  // The relation of X to Y when Y is in `r` to X ("a tv on the cabinet" → the cabinet under it).
  static std::optional<QueryRelation> inverseRelation(QueryRelation r) {
    switch (r) {
      case QueryRelation::On: return QueryRelation::Under;
      case QueryRelation::Under: return QueryRelation::On;
      case QueryRelation::Above: return QueryRelation::Below;
      case QueryRelation::Below: return QueryRelation::Above;
      case QueryRelation::Inside: return QueryRelation::Contains;
      case QueryRelation::Contains: return QueryRelation::Inside;
      case QueryRelation::Near: return QueryRelation::Near;
      default: return std::nullopt;  // directions need a viewpoint; closest/between read otherwise
    }
  }

  // "the X with a Y on (top of) it", "the X that has a Y on top", "having a Y under it": X is in
  // the inverse relation to Y. Consumes the clause and returns true, or leaves pos_ unchanged.
  // bare_has: "has" / "have" with no clause word before it (a second sentence's "it has").
  bool parseWithClause(QueryPlan& plan, int depth, bool bare_has = false) {
    std::size_t j = pos_;
    if (is(j, "with") || is(j, "having")) {
      ++j;
    } else if (in(j, kClauseWords) && (is(j + 1, "has") || is(j + 1, "have"))) {
      j += 2;
    } else if (bare_has && (is(j, "has") || is(j, "have"))) {
      ++j;
    } else {
      return false;
    }
    const std::size_t begin = pos_;
    pos_ = j;
    NounPhrase y = parseNoun(Role::Anchor);
    const auto m = y.words.empty() ? std::nullopt : matchRelation(pos_);
    if (!m && !y.words.empty() && withClauseEndsAt(pos_)) {
      // "the table with a lamp", "the couch that has a pillow": Y stands on or next to X.
      // Not "the table with the most chairs" (counting), "the chair with four legs" (a part),
      // "the toilet with the lid open" (a state).
      const std::string said = y.text();
      if (contains(kQuantityWords, y.words.front()))
        throw Fail{"counting (" + quote(y.words.front()) + ") is not supported"};
      if (contains(kNumberWords, y.words.front()) && y.words.size() > 1)
        y.words.erase(y.words.begin());  // "with three chairs": chairs
      QueryPlan anchor = makeNoun(y);
      // a name of the vocabulary of several words is an object ("projector screen")
      const bool named = !vocabulary_.empty() && !anchor.unknown &&
                         anchor.target.find(' ') != std::string::npos;
      const std::string head = singularize(y.words.back());
      if ((!named && (contains(kComponentWords, head) || contains(kPartWords, head))) ||
          contains(kStateWords, y.words.back()))
        throw Fail{quote(said) + " is a part or a look of " + quote(nounText(plan)) +
                   ", not an object beside it: not supported (say where it is: 'next to the "
                   "Y', 'with a Y on it')"};
      checkDepth(depth);
      plan.relation = QueryRelation::Near;
      plan.anchors.push_back(std::move(anchor));
      return true;
    }
    const auto relation = m ? inverseRelation(m->relation) : std::nullopt;
    if (!relation) {
      pos_ = begin;
      return false;
    }
    pos_ += m->length;
    static const WordSet kBackReferences{"it", "them", "that", "this"};
    if (is(pos_, "of") && in(pos_ + 1, kBackReferences)) pos_ += 2;  // "on top of it"
    else if (in(pos_, kBackReferences)) ++pos_;                       // "on it", "under it"
    checkDepth(depth);
    plan.relation = *relation;
    plan.anchors.push_back(makeNoun(y));
    return true;
  }

  // Does a "with a Y" clause end before token i (the utterance, a sentence, a further relation)?
  bool withClauseEndsAt(std::size_t i) const {
    return atEnd(i) || commaAt(i) || is(i, "and") || in(i, kFiniteVerbs) ||
           matchPhrases(i, kTrailingPhrases) > 0;
  }

  static std::string directionPhrase(QueryRelation relation, const std::string& anchor) {
    switch (relation) {
      case QueryRelation::Left: return "left of " + anchor;
      case QueryRelation::Right: return "right of " + anchor;
      case QueryRelation::Front: return "in front of " + anchor;
      default: return "behind " + anchor;
    }
  }

  QueryPlan parseAnchor(int depth, const std::string& phrase) {
    QueryPlan anchor = parseChain(depth + 1, Role::Anchor);
    if (anchor.target.empty()) {
      if (atEnd()) throw Fail{phrase + " needs an anchor after it"};
      throw Fail{phrase + " needs an anchor, found " + quote(word(pos_))};
    }
    return anchor;
  }

  void parseBetween(QueryPlan& plan, int depth, const std::string& phrase) {
    NounPhrase first = parseNoun(Role::Anchor);
    if (first.empty()) {
      throw Fail{phrase + " needs two anchors ('between the Y and the Z')" +
                 (atEnd() ? std::string() : ", found " + quote(word(pos_)))};
    }
    QueryPlan a = first.pronoun.empty()
                      ? makeNoun(first)
                      : viewpointRef(quote(first.pronoun) + " has nothing to refer to");
    // "between the two beds and near the door": the "and" joins a further relation
    const bool and_anchor = is(pos_, "and") && !matchClauseRelation(pos_ + 1);
    if (!first.pronoun.empty() || !(first.count_two || isPlural(first)) || and_anchor) {
      if (!is(pos_, "and")) {
        if (matchClauseRelation(pos_)) {
          throw Fail{"the first anchor of " + phrase + " (" + quote(first.text()) +
                     ") cannot have a relation of its own"};
        }
        throw Fail{phrase + " needs two anchors joined by 'and', got only " +
                   quote(first.text())};
      }
      ++pos_;
      QueryPlan b = parseChain(depth + 1, Role::Anchor);
      if (b.target.empty()) throw Fail{phrase + " needs a second anchor after 'and'"};
      plan.anchors = {std::move(a), std::move(b)};
      return;
    }
    // "between the two beds", "between the chairs": two anchors of one class
    plan.anchors = {a, a};
  }

  void checkDepth(int depth) const {
    if (depth + 1 > max_depth_) {
      throw Fail{"too many nested relations (at most " + std::to_string(max_depth_) + ")"};
    }
  }

  // Why tokens are left after the plan.
  std::string leftoverReason(const QueryPlan& plan) {
    const std::string& w = word(pos_);
    const std::string last = lastNoun(plan);
    rejectUnsupported(pos_);
    if (w == "and") {
      rejectUnsupported(pos_ + 1);
      if (contains(kOtherPrepositions, word(pos_ + 1)))
        return "unsupported relation word " + quote(word(pos_ + 1)) + " after 'and'";
      if (matchClauseRelation(pos_ + 1))
        return "'and' joins a relation to another one: " + quote(last) +
               " has none before it ('the X on the Y and near the Z')";
      return "'and' can only join two relations of one object or the two anchors of 'between' "
             "(found after " + quote(last) + ")";
    }
    if (pos_ > 0 && commaAt(pos_ - 1)) {
      // A further sentence about the target: a second relation, or no relation at all.
      const std::size_t j = secondSentenceSubjectEnd(plan, pos_ - 1);
      if (j != pos_ - 1) {
        if (!matchClauseRelation(j)) {
          std::size_t end = j;
          while (!atEnd(end) && !commaAt(end)) rejectUnsupported(end++);
          return "the sentence " + quote(joinTokens(pos_, end)) + " gives " +
                 quote(nounText(plan)) + " no spatial relation: say where it is ('it is next " +
                 "to the Y')";
        }
      }
    }
    if (contains(kClauseWords, w)) {
      std::size_t j = pos_;
      while (in(j, kClauseWords) || in(j, kParticiples)) ++j;
      rejectUnsupported(j);
      return "expected a relation after " + quote(joinTokens(pos_, j)) + ", found " +
             (atEnd(j) ? std::string("the end") : quote(word(j)));
    }
    const auto relation_here = matchClauseRelation(pos_);
    if (w == "at" && !relation_here) {
      // "at the (far) end of the table": a part of an object
      std::size_t e = in(pos_ + 1, kArticles) ? pos_ + 2 : pos_ + 1;
      while (e < pos_ + 5 && !atEnd(e) && !commaAt(e) && !is(e, "of") && !in(e, kPartWords)) ++e;
      if (in(e, kPartWords)) {
        ++e;
        if (is(e, "of")) ++e;
        return quote(joinTokens(pos_, e)) + " names a part of an object: not supported (say " +
               "where " + quote(last) + " is: 'on', 'next to', 'above' … the object)";
      }
    }
    if (contains(kOtherPrepositions, w) && !relation_here) {
      return "unsupported relation word " + quote(w) + " after " + quote(last);
    }
    if (pronounAt(pos_)) return "unexpected " + quote(w) + " after " + quote(last);
    if (const auto& m = relation_here) {
      return "a second relation (" + quote(m->phrase) + ") after " + quote(last) +
             ": join the relations of one object with 'and' ('the X on the Y and " + m->phrase +
             (m->mode == AnchorMode::Room ? "" : " the Z") + "')";
    }
    // Another noun phrase: two objects with no relation between them.
    const std::size_t begin = pos_;
    NounPhrase next = parseNoun(Role::Anchor);
    if (!next.words.empty())
      return "no relation word found between " + quote(last) + " and " + quote(next.text());
    return "unexpected " + quote(joinTokens(begin, begin + 1)) + " after " + quote(last);
  }

  // The noun the utterance named last: the last anchor of the last relation, depth first.
  static std::string lastNoun(const QueryPlan& plan) {
    const auto& anchors = plan.conditions.empty() ? plan.anchors : plan.conditions.back().anchors;
    if (!anchors.empty() && anchors.back().target != kViewpointRef) return lastNoun(anchors.back());
    return nounText(plan);
  }

  std::vector<Token> t_;
  std::size_t pos_ = 0;
  const std::unordered_map<std::string, std::string>& vocabulary_;
  std::size_t vocabulary_max_words_ = 0;
  int max_depth_ = kMaxPlanDepth;
  std::vector<std::string> viewpoint_refs_;
};

}  // namespace

const QueryPlan& ParseResult::plan() const {
  if (!ok()) throw std::logic_error("ParseResult::plan() on a failed parse: " + failure().reason);
  return std::get<QueryPlan>(value_);
}

const ParseFailure& ParseResult::failure() const {
  if (ok()) throw std::logic_error("ParseResult::failure() on a successful parse");
  return std::get<ParseFailure>(value_);
}

std::string normalizeText(std::string_view text) {
  std::string out;
  for (const auto& token : tokenize(text)) {
    if (token.comma()) continue;
    out += (out.empty() ? "" : " ") + token.word;
  }
  return out;
}

std::string singularize(std::string_view word) {
  const std::string w(word);
  if (w.size() < 3 || contains(kNotPlural, w)) return w;
  for (const auto& entry : kIrregularWord) {
    if (w == entry.plural) return std::string(entry.singular);
  }
  for (const auto& entry : kIrregularSuffix) {
    if (w.ends_with(entry.plural))
      return w.substr(0, w.size() - entry.plural.size()) + std::string(entry.singular);
  }
  if (w.ends_with("ss") || w.ends_with("us") || w.ends_with("is")) return w;
  if (w.ends_with("ies") && w.size() > 4) return w.substr(0, w.size() - 3) + "y";
  if (w.ends_with("xes") || w.ends_with("ches") || w.ends_with("shes") || w.ends_with("sses") ||
      w.ends_with("zzes"))
    return w.substr(0, w.size() - 2);
  if (w.ends_with("s") && !w.ends_with("'s")) return w.substr(0, w.size() - 1);
  return w;
}

QueryParser::QueryParser(const std::vector<std::string>& vocabulary, ParserConfig config)
    : config_(config) {
  try {
    config_.validate();
  } catch (const ConfigError& e) {
    throw InputError(std::string("parser config: ") + e.what());
  }
  for (const auto& name : vocabulary) {
    const std::string normal = normalizeText(name);
    if (normal.empty()) continue;
    vocabulary_.emplace(normal, normal);
    // also reachable through its singular ("kitchen cabinets" from "kitchen cabinet")
    auto space = normal.rfind(' ');
    const std::string last = space == std::string::npos ? normal : normal.substr(space + 1);
    const std::string singular =
        (space == std::string::npos ? "" : normal.substr(0, space + 1)) + singularize(last);
    vocabulary_.emplace(singular, normal);
  }
  for (const auto& [name, canonical] : vocabulary_) {
    const auto words = static_cast<std::size_t>(std::count(name.begin(), name.end(), ' ')) + 1;
    vocabulary_max_words_ = std::max(vocabulary_max_words_, words);
  }
}

ParseResult QueryParser::parse(std::string_view utterance) const {
  try {
    Parse parse(tokenize(utterance), vocabulary_, vocabulary_max_words_, config_.max_depth);
    QueryPlan plan = parse.run();
    if (auto reason = validatePlan(plan, config_.max_depth)) return ParseFailure{*reason};
    return plan;
  } catch (const Fail& failure) {
    return ParseFailure{failure.reason};
  }
}

ParseResult parseQuery(std::string_view utterance) {
  static const QueryParser parser;
  return parser.parse(utterance);
}

}  // namespace og
