#include "og/query/llm_planner.hpp"

#include <algorithm>
#include <unordered_map>

namespace og {
namespace {

std::string_view relationMeaning(QueryRelation relation) {
  switch (relation) {
    case QueryRelation::Closest:
      return "the target that is nearest to the anchor (\"closest to\", \"nearest\", \"close to\")";
    case QueryRelation::Farthest:
      return "the target that is farthest from the anchor (\"far from\", \"most distant\")";
    case QueryRelation::Between: return "in the middle of the two anchors; exactly 2 anchors";
    case QueryRelation::On: return "resting on or supported by the anchor (\"on top of\")";
    case QueryRelation::Under:
      return "beneath the anchor, touching or close; also \"the X supporting the Y\" = X under Y";
    case QueryRelation::Above: return "higher than the anchor and over it, contact not required";
    case QueryRelation::Below: return "lower than the anchor and beneath it, contact not required";
    case QueryRelation::Left: return "on the left side of the anchor";
    case QueryRelation::Right: return "on the right side of the anchor";
    case QueryRelation::Front: return "in front of the anchor";
    case QueryRelation::Behind: return "behind the anchor";
    case QueryRelation::Near: return "next to or beside the anchor";
    case QueryRelation::Inside: return "within the anchor's volume (\"in\", \"inside\")";
    case QueryRelation::Contains: return "holds the anchor inside it (the inverse of inside)";
    case QueryRelation::Corner:
      return "in a corner of the room (\"in the corner\", \"closest to the corner\"); no "
             "anchors: the room's walls are the reference";
    case QueryRelation::Middle:
      return "in the middle of the room (\"in the center of the room\"), farthest from every "
             "wall; no anchors";
  }
  return "";
}

struct Example {
  const char* utterance;
  QueryPlan plan;
};

std::vector<Example> examples() {
  QueryPlan facing = relationPlan("plant", QueryRelation::Left, {targetPlan("wardrobe")});
  facing.facing = targetPlan("wardrobe");
  QueryPlan pillow = relationPlan("pillow", QueryRelation::On, {targetPlan("couch")});
  pillow.attributes = {"red"};
  QueryPlan lamp = relationPlan("lamp", QueryRelation::On, {targetPlan("desk")});
  lamp.size = SizeOrder::Tallest;
  QueryPlan chair = relationPlan("chair", QueryRelation::Near, {targetPlan("desk")});
  chair.conditions.push_back({QueryRelation::Closest, {targetPlan("window")}});
  return {
      {"I'd like to see the sofa", targetPlan("sofa")},
      {"grab me that mug sitting on top of the coffee table",
       relationPlan("mug", QueryRelation::On, {targetPlan("coffee table")})},
      {"which lamp is on the nightstand that's closest to the bed?",
       relationPlan("lamp", QueryRelation::On,
                    {relationPlan("nightstand", QueryRelation::Closest, {targetPlan("bed")})})},
      {"the chair sitting between the desk and the bookshelf",
       relationPlan("chair", QueryRelation::Between,
                    {targetPlan("desk"), targetPlan("bookshelf")})},
      {"stand in front of the wardrobe, looking at it; the plant on your left", std::move(facing)},
      {"that red pillow lying on the couch", std::move(pillow)},
      {"the taller of the lamps on the desk", std::move(lamp)},
      {"the chair next to the desk, the one nearest the window", std::move(chair)},
      {"the armchair tucked into the corner of the room",
       relationPlan("armchair", QueryRelation::Corner, {})},
  };
}

std::string trim(std::string_view text) {
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string_view::npos) return {};
  const auto end = text.find_last_not_of(" \t\r\n");
  return std::string(text.substr(begin, end - begin + 1));
}

// The text without <think>...</think> reasoning blocks (an unopened "</think>" drops all
// text before it).
std::string withoutThinking(std::string_view reply) {
  std::string text(reply);
  for (;;) {
    const auto close = text.find("</think>");
    if (close == std::string::npos) break;
    const auto open = text.rfind("<think>", close);
    const auto from = open == std::string::npos ? 0 : open;
    text.erase(from, close + 8 - from);
  }
  return text;
}

// The end (one past '}') of the balanced object starting at text[begin] == '{', or npos.
std::size_t matchBrace(std::string_view text, std::size_t begin) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = begin; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"')
      in_string = true;
    else if (c == '{')
      ++depth;
    else if (c == '}' && --depth == 0)
      return i + 1;
  }
  return std::string_view::npos;
}

// Parses text as JSON; the parser's message on failure.
std::optional<nlohmann::json> tryParse(std::string_view text, std::string& error) {
  try {
    return nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {  // syntax errors, numbers out of range (1e999)
    error = e.what();
    return std::nullopt;
  }
}

// Adds json to objects unless an equal one is there.
void addDistinct(std::vector<nlohmann::json>& objects, nlohmann::json json) {
  if (std::find(objects.begin(), objects.end(), json) == objects.end())
    objects.push_back(std::move(json));
}

JsonExtraction fromCandidates(const std::vector<nlohmann::json>& objects) {
  if (objects.size() == 1) return {objects.front(), ""};
  return {std::nullopt, "the reply holds " + std::to_string(objects.size()) +
                            " different JSON objects; answer with exactly one"};
}

std::vector<std::string> fencedBlocks(std::string_view text) {
  std::vector<std::string> blocks;
  std::size_t at = 0;
  for (;;) {
    const auto open = text.find("```", at);
    if (open == std::string_view::npos) break;
    const auto line_end = text.find('\n', open + 3);
    if (line_end == std::string_view::npos) break;
    const auto close = text.find("```", line_end + 1);
    if (close == std::string_view::npos) break;
    blocks.push_back(trim(text.substr(line_end + 1, close - line_end - 1)));
    at = close + 3;
  }
  return blocks;
}

// normalized class name → the vocabulary's spelling, reachable from its singular too.
using VocabularyIndex = std::unordered_map<std::string, std::string>;

// The noun phrase with its head word (the last word, or the one before "of") made singular.
std::string singularHead(const std::string& normal) {
  std::vector<std::string> words;
  std::size_t at = 0;
  while (at < normal.size()) {
    const auto space = normal.find(' ', at);
    const auto end = space == std::string::npos ? normal.size() : space;
    words.push_back(normal.substr(at, end - at));
    at = end + 1;
  }
  if (words.empty()) return normal;
  std::size_t head = words.size() - 1;
  const auto of = std::find(words.begin(), words.end(), "of");
  if (of != words.end() && of != words.begin())
    head = static_cast<std::size_t>(of - words.begin()) - 1;
  words[head] = singularize(words[head]);
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

VocabularyIndex indexVocabulary(const std::vector<std::string>& vocabulary) {
  VocabularyIndex index;
  for (const auto& name : vocabulary) {
    const std::string normal = normalizeText(name);
    if (normal.empty()) continue;
    index.emplace(normal, normal);
    index.emplace(singularHead(normal), normal);
  }
  return index;
}

// The plan's nouns normalized like the parser's: lower case, singular head, the vocabulary's
// spelling when known, `unknown` set from the vocabulary (and cleared without one).
void normalizeNouns(QueryPlan& plan, const VocabularyIndex& vocabulary) {
  const std::string normal = normalizeText(plan.target);
  plan.unknown = false;
  if (vocabulary.empty()) {
    plan.target = singularHead(normal);
  } else if (auto it = vocabulary.find(normal); it != vocabulary.end()) {
    plan.target = it->second;
  } else if (auto it2 = vocabulary.find(singularHead(normal)); it2 != vocabulary.end()) {
    plan.target = it2->second;
  } else {
    plan.target = singularHead(normal);
    plan.unknown = true;
  }
  std::vector<std::string> attributes;
  for (const auto& a : plan.attributes) {
    std::string word = normalizeText(a);
    if (!word.empty()) attributes.push_back(std::move(word));
  }
  plan.attributes = std::move(attributes);
  forEachSubPlan(plan, [&](QueryPlan& sub) { normalizeNouns(sub, vocabulary); });
}

bool isBlank(std::string_view text) { return trim(text).empty(); }

}  // namespace

std::string llmSystemPrompt(const std::vector<std::string>& vocabulary, int max_depth) {
  std::string p;
  p += "You turn a person's request to find an object in a 3D scan of an indoor scene into a "
       "query plan for a retrieval engine. Reply with exactly one JSON object and nothing else: "
       "no prose, no code fences.\n\n";
  p += "The engine has two query functions:\n"
       "- Query(target): the object of that class, written {\"target\": \"<class>\"}.\n"
       "- Query(reference, relation, target): the target object that stands in `relation` to "
       "the reference object(s), written {\"target\": \"<class>\", \"relation\": \"<name>\", "
       "\"anchors\": [<reference>, ...]}.\n\n";
  p += "Plan object keys (no other keys are allowed, at any level):\n"
       "- \"target\" (string, required): the object class as a short noun phrase, singular, "
       "lower case, e.g. \"office chair\".\n"
       "- \"attributes\" (array of strings, optional): describing words that are not part of "
       "the class name, e.g. [\"red\"] for \"the red chair\".\n"
       "- \"relation\" (string, optional): one of the relation names below. Without it the plan "
       "is Query(target).\n"
       "- \"size\" (string, optional): \"largest\", \"smallest\", \"tallest\" or \"shortest\" for "
       "\"the biggest chair\", \"the shorter lamp\": among the target's candidates (those the "
       "relation holds for, when there is one), the one with the largest or smallest box volume "
       "or height.\n"
       "- \"anchors\" (array, required exactly when there is a relation other than "
       "\"corner\" and \"middle\", which take none): the reference objects, exactly 2 for "
       "\"between\" and exactly 1 for every other relation. An anchor is "
       "a class name string (short for {\"target\": \"<class>\"}) or a nested plan object, "
       "which is how chains are written.\n"
       "- \"and\" (array, optional, only with a relation): at most " +
           std::to_string(kMaxConditions) +
           " further relations the same target must satisfy too, each {\"relation\": "
           "\"<name>\", \"anchors\": [<reference>, ...]} (no anchors for corner and middle), "
           "for \"the chair next to the desk and closest to the window\".\n"
       "- \"frame\" (optional, only when the relation or a condition is left, right, front or "
       "behind): \"world\" (the default) "
       "or {\"facing\": <anchor>} when the request says the viewer faces the front of an "
       "object; left and right are then the viewer's.\n\n";
  p += "Relations:\n";
  for (QueryRelation r : allRelations()) {
    p += "- \"" + std::string(relationName(r)) + "\": " + std::string(relationMeaning(r)) + "\n";
  }
  p += "\nA plan nests at most " + std::to_string(max_depth) +
       " relation levels (a bare target has 0; each relation adds 1 to its deepest anchor). "
       "The target is the object the person wants; every other object mentioned is an anchor "
       "or inside one.\n";
  p += "If the request cannot be written with these functions (for example counting, "
       "negation, ordinals, sizes other than the four above, or no object to find), reply "
       "{\"understood\": false, \"reason\": \"<short reason>\"} instead of guessing.\n\n";
  p += "Examples (request => reply):\n";
  for (const auto& example : examples())
    p += std::string(example.utterance) + " => " + toJson(example.plan).dump() + "\n";
  p += "how many chairs are in the room? => "
       "{\"understood\":false,\"reason\":\"counting objects is not supported\"}\n";
  if (!vocabulary.empty()) {
    p += "\nObject classes known in this scene; use one of these names for a target or anchor "
         "when it fits, otherwise the noun from the request: ";
    const std::size_t shown = std::min(vocabulary.size(), kMaxPromptVocabulary);
    for (std::size_t i = 0; i < shown; ++i) p += (i ? ", " : "") + vocabulary[i];
    if (shown < vocabulary.size())
      p += " (and " + std::to_string(vocabulary.size() - shown) + " more)";
    p += ".\n";
  }
  return p;
}

JsonExtraction extractJsonObject(std::string_view reply) {
  const std::string text = trim(withoutThinking(reply));
  if (text.empty()) return {std::nullopt, "the reply is empty"};
  std::string error;
  if (auto whole = tryParse(text, error)) {
    if (whole->is_object()) return {std::move(*whole), ""};
    return {std::nullopt, "the reply is JSON but not an object"};
  }
  std::vector<nlohmann::json> objects;
  for (const auto& block : fencedBlocks(text)) {
    if (auto json = tryParse(block, error); json && json->is_object())
      addDistinct(objects, std::move(*json));
  }
  if (!objects.empty()) return fromCandidates(objects);

  std::size_t at = 0;
  bool unbalanced = false;
  for (;;) {
    const auto open = text.find('{', at);
    if (open == std::string::npos) break;
    const auto end = matchBrace(text, open);
    if (end == std::string::npos) {
      unbalanced = objects.empty();
      break;
    }
    if (auto json = tryParse(std::string_view(text).substr(open, end - open), error);
        json && json->is_object()) {
      addDistinct(objects, std::move(*json));
      at = end;
    } else {
      at = open + 1;
    }
  }
  if (!objects.empty()) return fromCandidates(objects);
  if (unbalanced)
    return {std::nullopt, "the JSON object in the reply is not closed ('{' without '}')"};
  if (text.find('{') != std::string::npos)
    return {std::nullopt, "the JSON in the reply does not parse: " + error};
  return {std::nullopt, "no JSON object found in the reply"};
}

LlmPlanner::LlmPlanner(LlmConfig config, std::vector<std::string> vocabulary, int max_depth)
    : client_(std::move(config)),
      vocabulary_(std::move(vocabulary)),
      max_depth_(max_depth),
      system_prompt_(llmSystemPrompt(vocabulary_, max_depth_)) {}

LlmPlanResult LlmPlanner::plan(std::string_view utterance) const {
  LlmPlanResult result;
  if (!configured()) {
    result.error = LlmError{LlmErrorKind::NotConfigured,
                            "no LLM endpoint configured (set OG_LLM_ENDPOINT and OG_LLM_MODEL)", 0};
    return result;
  }
  if (isBlank(utterance)) {
    result.error = LlmError{LlmErrorKind::Declined, "empty utterance: nothing to ask the LLM", 0};
    return result;
  }
  const VocabularyIndex vocabulary = indexVocabulary(vocabulary_);
  std::vector<ChatMessage> messages{{"system", system_prompt_}, {"user", std::string(utterance)}};
  const int tries = 1 + config().max_retries;
  LlmErrorKind last_kind = LlmErrorKind::MalformedReply;
  for (int attempt = 0; attempt < tries; ++attempt) {
    const ChatResult reply = client_.chat(messages);
    if (!reply.ok()) {
      result.attempts.push_back({"", reply.error().message});
      result.error = reply.error();
      return result;
    }
    const std::string& content = reply.content();
    std::string problem;
    JsonExtraction extracted = extractJsonObject(content);
    if (!extracted.json) {
      problem = extracted.problem;
      last_kind = LlmErrorKind::MalformedReply;
    } else if (auto understood = extracted.json->find("understood");
               understood != extracted.json->end() && *understood == false) {
      const auto reason = extracted.json->find("reason");
      const std::string why = reason != extracted.json->end() && reason->is_string()
                                  ? reason->get<std::string>()
                                  : std::string("no reason given");
      result.attempts.push_back({content, "declined: " + why});
      result.error = LlmError{LlmErrorKind::Declined, "the LLM did not understand: " + why, 0};
      return result;
    } else {
      try {
        QueryPlan plan = planFromJson(*extracted.json, max_depth_);
        normalizeNouns(plan, vocabulary);
        if (auto reason = validatePlan(plan, max_depth_)) throw InvalidPlan(*reason);
        result.attempts.push_back({content, ""});
        result.plan = std::move(plan);
        return result;
      } catch (const InvalidPlan& e) {
        problem = std::string("not a valid plan: ") + e.what();
        last_kind = LlmErrorKind::InvalidPlan;
      }
    }
    result.attempts.push_back({content, problem});
    messages.push_back({"assistant", content});
    messages.push_back({"user", "That reply cannot be used: " + problem +
                                    ". Reply again with only the corrected JSON plan object, or "
                                    "{\"understood\": false, \"reason\": \"...\"}."});
  }
  const std::string& last = result.attempts.back().problem;
  result.error = LlmError{last_kind,
                          "no valid plan from the LLM in " + std::to_string(tries) +
                              (tries == 1 ? " attempt" : " attempts") + "; last problem: " + last,
                          0};
  return result;
}

std::string_view planSourceName(PlanSource source) {
  return source == PlanSource::Llm ? "llm" : "parser";
}

std::string PlannedQuery::reason() const {
  if (ok()) return {};
  std::string out = "not understood: " + parser_reason;
  if (!llm_available) return out + " (no LLM configured)";
  if (!llm) return out;
  if (llm->error) return out + "; LLM planner: " + llm->error->message;
  return out;
}

PlannedQuery planQuery(std::string_view utterance, const QueryParser& parser,
                       const LlmPlanner* llm) {
  PlannedQuery out;
  const ParseResult parsed = parser.parse(utterance);
  if (parsed.ok()) {
    out.plan = parsed.plan();
    out.source = PlanSource::Parser;
    return out;
  }
  out.parser_reason = parsed.failure().reason;
  out.llm_available = llm && llm->configured();
  if (!out.llm_available || isBlank(utterance)) return out;
  out.llm = llm->plan(utterance);
  if (out.llm->plan) {
    out.plan = out.llm->plan;
    out.source = PlanSource::Llm;
  }
  return out;
}

}  // namespace og
