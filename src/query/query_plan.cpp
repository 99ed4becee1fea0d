#include "og/query/query_plan.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include "og/core/config.hpp"
#include "og/core/error.hpp"

namespace og {
namespace {

struct RelationInfo {
  QueryRelation relation;
  std::string_view name;
};

constexpr std::array<RelationInfo, 16> kRelations{{
    {QueryRelation::Closest, "closest"},
    {QueryRelation::Farthest, "farthest"},
    {QueryRelation::Between, "between"},
    {QueryRelation::On, "on"},
    {QueryRelation::Under, "under"},
    {QueryRelation::Above, "above"},
    {QueryRelation::Below, "below"},
    {QueryRelation::Left, "left"},
    {QueryRelation::Right, "right"},
    {QueryRelation::Front, "front"},
    {QueryRelation::Behind, "behind"},
    {QueryRelation::Near, "near"},
    {QueryRelation::Inside, "inside"},
    {QueryRelation::Contains, "contains"},
    {QueryRelation::Corner, "corner"},
    {QueryRelation::Middle, "middle"},
}};

constexpr std::array<std::pair<SizeOrder, std::string_view>, 4> kSizeOrders{{
    {SizeOrder::Largest, "largest"},
    {SizeOrder::Smallest, "smallest"},
    {SizeOrder::Tallest, "tallest"},
    {SizeOrder::Shortest, "shortest"},
}};

std::string knownRelationNames() {
  std::string out;
  for (const auto& info : kRelations) {
    if (!out.empty()) out += ", ";
    out += info.name;
  }
  return out;
}

bool isBlank(const std::string& text) {
  return std::all_of(text.begin(), text.end(),
                     [](unsigned char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; });
}

std::string at(const std::string& path, const std::string& problem) {
  return path.empty() ? problem : path + ": " + problem;
}

bool isBare(const QueryPlan& plan) {
  return plan.attributes.empty() && !plan.relation && !plan.size && plan.anchors.empty() &&
         plan.conditions.empty() && !plan.facing && !plan.unknown;
}

std::optional<std::string> validateNode(const QueryPlan& plan, const std::string& path);

// A relation's anchors: as many as it takes, each a valid plan.
std::optional<std::string> validateAnchors(QueryRelation relation,
                                           const std::vector<QueryPlan>& anchors,
                                           const std::string& path) {
  const int need = anchorCount(relation);
  if (static_cast<int>(anchors.size()) != need) {
    const std::string name = "'" + std::string(relationName(relation)) + "'";
    if (need == 0)
      return at(path, name + " is a place in the room and takes no anchors, got " +
                          std::to_string(anchors.size()));
    return at(path, name + " needs " + std::to_string(need) +
                        (need == 1 ? " anchor" : " anchors") + ", got " +
                        std::to_string(anchors.size()));
  }
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    const std::string sub = (path.empty() ? "" : path + ".") + "anchors[" + std::to_string(i) + "]";
    if (auto reason = validateNode(anchors[i], sub)) return reason;
  }
  return std::nullopt;
}

std::optional<std::string> validateNode(const QueryPlan& plan, const std::string& path) {
  if (isBlank(plan.target)) return at(path, "empty target noun");
  for (std::size_t i = 0; i < plan.attributes.size(); ++i) {
    if (isBlank(plan.attributes[i]))
      return at(path, "attributes[" + std::to_string(i) + "] is empty");
  }
  if (!plan.relation) {
    if (!plan.anchors.empty())
      return at(path, std::to_string(plan.anchors.size()) +
                          " anchor(s) given without a relation");
    if (!plan.conditions.empty()) return at(path, "'and' conditions given without a relation");
    if (plan.facing) return at(path, "a facing frame given without a relation");
  } else {
    if (auto reason = validateAnchors(*plan.relation, plan.anchors, path)) return reason;
    if (plan.conditions.size() > static_cast<std::size_t>(kMaxConditions)) {
      return at((path.empty() ? "" : path + ".") + "and",
                std::to_string(plan.conditions.size()) + " conditions, at most " +
                    std::to_string(kMaxConditions) + " are allowed");
    }
    for (std::size_t c = 0; c < plan.conditions.size(); ++c) {
      const QueryCondition& cond = plan.conditions[c];
      const std::string where = (path.empty() ? "" : path + ".") + "and[" + std::to_string(c) + "]";
      if (auto reason = validateAnchors(cond.relation, cond.anchors, where)) return reason;
    }
    if (plan.facing && !hasDirectional(plan)) {
      std::string names = "'" + std::string(relationName(*plan.relation)) + "'";
      for (const QueryCondition& cond : plan.conditions)
        names += ", '" + std::string(relationName(cond.relation)) + "'";
      return at(path, "a facing frame applies only to left/right/front/behind, not " + names);
    }
  }
  if (plan.facing) {
    const std::string sub = (path.empty() ? "" : path + ".") + "frame.facing";
    if (auto reason = validateNode(*plan.facing, sub)) return reason;
  }
  return std::nullopt;
}

nlohmann::json anchorJson(const QueryPlan& plan) {
  if (isBare(plan)) return plan.target;
  return toJson(plan);
}

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

QueryPlan nodeFromJson(const nlohmann::json& json, const std::string& path);

QueryPlan anchorFromJson(const nlohmann::json& json, const std::string& path) {
  if (json.is_string()) return targetPlan(json.get<std::string>());
  if (json.is_object()) return nodeFromJson(json, path);
  throw InvalidPlan(at(path, "an anchor must be a string or a plan object"));
}

std::vector<QueryPlan> anchorsFromJson(const nlohmann::json& json, const std::string& path) {
  if (!json.is_array()) throw InvalidPlan(at(path, "must be an array of anchors"));
  std::vector<QueryPlan> out;
  for (std::size_t i = 0; i < json.size(); ++i)
    out.push_back(anchorFromJson(json[i], path + "[" + std::to_string(i) + "]"));
  return out;
}

QueryRelation relationFromJson(const nlohmann::json& json, const std::string& path) {
  if (!json.is_string()) throw InvalidPlan(at(path, "must be a string"));
  const auto name = json.get<std::string>();
  const auto relation = relationFromName(name);
  if (!relation) {
    throw InvalidPlan(
        at(path, "unknown relation '" + name + "' (known: " + knownRelationNames() + ")"));
  }
  return *relation;
}

QueryCondition conditionFromJson(const nlohmann::json& json, const std::string& path) {
  if (!json.is_object()) throw InvalidPlan(at(path, "a condition must be a JSON object"));
  for (auto it = json.begin(); it != json.end(); ++it) {
    if (it.key() != "relation" && it.key() != "anchors")
      throw InvalidPlan(at(path, "unknown key '" + it.key() + "' (known: relation, anchors)"));
  }
  auto rel = json.find("relation");
  if (rel == json.end()) throw InvalidPlan(at(path, "missing 'relation'"));
  QueryCondition cond;
  cond.relation = relationFromJson(*rel, join(path, "relation"));
  if (auto anchors = json.find("anchors"); anchors != json.end())
    cond.anchors = anchorsFromJson(*anchors, join(path, "anchors"));
  return cond;
}

QueryPlan nodeFromJson(const nlohmann::json& json, const std::string& path) {
  static const std::array<std::string_view, 8> kKeys{"target", "attributes", "relation", "size",
                                                       "anchors", "and",  "frame", "unknown"};
  if (!json.is_object()) throw InvalidPlan(at(path, "a plan must be a JSON object"));
  for (auto it = json.begin(); it != json.end(); ++it) {
    if (std::find(kKeys.begin(), kKeys.end(), it.key()) == kKeys.end()) {
      throw InvalidPlan(at(path, "unknown key '" + it.key() +
                                     "' (known: target, attributes, relation, size, anchors, "
                                     "and, frame, unknown)"));
    }
  }
  QueryPlan plan;
  auto target = json.find("target");
  if (target == json.end()) throw InvalidPlan(at(path, "missing 'target'"));
  if (!target->is_string()) throw InvalidPlan(at(join(path, "target"), "must be a string"));
  plan.target = target->get<std::string>();

  if (auto attrs = json.find("attributes"); attrs != json.end()) {
    if (!attrs->is_array())
      throw InvalidPlan(at(join(path, "attributes"), "must be an array of strings"));
    for (std::size_t i = 0; i < attrs->size(); ++i) {
      if (!(*attrs)[i].is_string()) {
        throw InvalidPlan(
            at(join(path, "attributes[" + std::to_string(i) + "]"), "must be a string"));
      }
      plan.attributes.push_back((*attrs)[i].get<std::string>());
    }
  }
  if (auto rel = json.find("relation"); rel != json.end())
    plan.relation = relationFromJson(*rel, join(path, "relation"));
  if (auto anchors = json.find("anchors"); anchors != json.end())
    plan.anchors = anchorsFromJson(*anchors, join(path, "anchors"));
  if (auto more = json.find("and"); more != json.end()) {
    const std::string where = join(path, "and");
    if (!more->is_array())
      throw InvalidPlan(at(where, "must be an array of {\"relation\", \"anchors\"} objects"));
    for (std::size_t c = 0; c < more->size(); ++c)
      plan.conditions.push_back(
          conditionFromJson((*more)[c], where + "[" + std::to_string(c) + "]"));
  }
  if (auto frame = json.find("frame"); frame != json.end()) {
    const std::string where = join(path, "frame");
    const std::string expected = "must be \"world\" or {\"facing\": anchor}";
    if (frame->is_string()) {
      if (frame->get<std::string>() != "world") throw InvalidPlan(at(where, expected));
    } else if (frame->is_object()) {
      if (frame->size() != 1 || !frame->contains("facing")) throw InvalidPlan(at(where, expected));
      plan.facing = anchorFromJson(frame->at("facing"), join(where, "facing"));
    } else {
      throw InvalidPlan(at(where, expected));
    }
  }
  if (auto size = json.find("size"); size != json.end()) {
    const std::string expected =
        "must be \"largest\", \"smallest\", \"tallest\" or \"shortest\"";
    if (!size->is_string()) throw InvalidPlan(at(join(path, "size"), expected));
    plan.size = sizeOrderFromName(size->get<std::string>());
    if (!plan.size) throw InvalidPlan(at(join(path, "size"), expected));
  }
  if (auto unknown = json.find("unknown"); unknown != json.end()) {
    if (!unknown->is_boolean())
      throw InvalidPlan(at(join(path, "unknown"), "must be true or false"));
    plan.unknown = unknown->get<bool>();
  }
  return plan;
}

void collectUnknown(const QueryPlan& plan, std::vector<std::string>& out) {
  if (plan.unknown && std::find(out.begin(), out.end(), plan.target) == out.end())
    out.push_back(plan.target);
  forEachSubPlan(plan, [&](const QueryPlan& sub) { collectUnknown(sub, out); });
}

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// "largest bed": the noun with its size word, for a facing anchor's one-line mention.
std::string sizedNounText(const QueryPlan& plan) {
  return plan.size ? std::string(sizeOrderName(*plan.size)) + " " + nounText(plan) : nounText(plan);
}

void describe(const QueryPlan& plan, const std::string& label, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent) * 2, ' ');
  out += pad + label + ": " + plan.target;
  if (plan.unknown) out += "  (not in the vocabulary)";
  out += "\n";
  if (!plan.attributes.empty()) {
    out += pad + "  attributes:";
    for (const auto& a : plan.attributes) out += " " + a;
    out += "\n";
  }
  if (plan.size) out += pad + "  size: " + std::string(sizeOrderName(*plan.size)) + "\n";
  if (!plan.relation) return;
  // the viewpoint of a direction
  auto frameNote = [&](QueryRelation relation) -> std::string {
    if (!isDirectional(relation)) return "\n";
    return plan.facing ? "  (facing the front of " + sizedNounText(*plan.facing) + ")\n"
                       : "  (world frame)\n";
  };
  out += pad + "  relation: " + std::string(relationName(*plan.relation)) +
         frameNote(*plan.relation);
  auto anchors = [&](const std::vector<QueryPlan>& list) {
    for (std::size_t i = 0; i < list.size(); ++i)
      describe(list[i], list.size() == 1 ? "anchor" : "anchor " + std::to_string(i + 1),
               indent + 1, out);
  };
  anchors(plan.anchors);
  for (const QueryCondition& cond : plan.conditions) {
    out += pad + "  and: " + std::string(relationName(cond.relation)) + frameNote(cond.relation);
    anchors(cond.anchors);
  }
  if (plan.facing && !isBare(*plan.facing)) describe(*plan.facing, "facing", indent + 1, out);
}

}  // namespace

const std::vector<QueryRelation>& allRelations() {
  static const std::vector<QueryRelation> relations = [] {
    std::vector<QueryRelation> out;
    for (const auto& info : kRelations) out.push_back(info.relation);
    return out;
  }();
  return relations;
}

std::string_view relationName(QueryRelation relation) {
  for (const auto& info : kRelations) {
    if (info.relation == relation) return info.name;
  }
  return "?";
}

std::optional<QueryRelation> relationFromName(std::string_view name) {
  for (const auto& info : kRelations) {
    if (info.name == name) return info.relation;
  }
  return std::nullopt;
}

std::string_view sizeOrderName(SizeOrder order) {
  for (const auto& [o, name] : kSizeOrders)
    if (o == order) return name;
  return "?";
}

std::optional<SizeOrder> sizeOrderFromName(std::string_view name) {
  for (const auto& [o, n] : kSizeOrders)
    if (n == name) return o;
  return std::nullopt;
}

bool isDirectional(QueryRelation relation) {
  return relation == QueryRelation::Left || relation == QueryRelation::Right ||
         relation == QueryRelation::Front || relation == QueryRelation::Behind;
}

bool isRoomRelation(QueryRelation relation) {
  return relation == QueryRelation::Corner || relation == QueryRelation::Middle;
}

int anchorCount(QueryRelation relation) {
  if (relation == QueryRelation::Between) return 2;
  return isRoomRelation(relation) ? 0 : 1;
}

QueryPlan targetPlan(std::string target) {
  QueryPlan plan;
  plan.target = std::move(target);
  return plan;
}

QueryPlan relationPlan(std::string target, QueryRelation relation, std::vector<QueryPlan> anchors) {
  QueryPlan plan;
  plan.target = std::move(target);
  plan.relation = relation;
  plan.anchors = std::move(anchors);
  return plan;
}

bool hasDirectional(const QueryPlan& plan) {
  if (plan.relation && isDirectional(*plan.relation)) return true;
  return std::any_of(plan.conditions.begin(), plan.conditions.end(),
                     [](const QueryCondition& c) { return isDirectional(c.relation); });
}

int planDepth(const QueryPlan& plan) {
  if (!plan.relation) return 0;
  int deepest = 0;
  forEachSubPlan(plan, [&](const QueryPlan& sub) { deepest = std::max(deepest, planDepth(sub)); });
  return 1 + deepest;
}

std::string nounText(const QueryPlan& plan) {
  std::string out;
  for (const auto& a : plan.attributes) out += a + " ";
  return out + plan.target;
}

std::vector<std::string> unknownNouns(const QueryPlan& plan) {
  std::vector<std::string> out;
  collectUnknown(plan, out);
  return out;
}

std::optional<std::string> validatePlan(const QueryPlan& plan, int max_depth) {
  if (auto reason = validateNode(plan, "")) return reason;
  const int depth = planDepth(plan);
  if (depth > max_depth) {
    return "the plan nests " + std::to_string(depth) + " relation levels, at most " +
           std::to_string(max_depth) + " are allowed";
  }
  return std::nullopt;
}

nlohmann::json toJson(const QueryPlan& plan) {
  nlohmann::json json = nlohmann::json::object();
  json["target"] = plan.target;
  if (!plan.attributes.empty()) json["attributes"] = plan.attributes;
  if (plan.relation) json["relation"] = std::string(relationName(*plan.relation));
  if (plan.size) json["size"] = std::string(sizeOrderName(*plan.size));
  auto anchors = [](const std::vector<QueryPlan>& list) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& anchor : list) out.push_back(anchorJson(anchor));
    return out;
  };
  if (!plan.anchors.empty()) json["anchors"] = anchors(plan.anchors);
  if (!plan.conditions.empty()) {
    nlohmann::json more = nlohmann::json::array();
    for (const auto& cond : plan.conditions) {
      nlohmann::json one = {{"relation", std::string(relationName(cond.relation))}};
      if (!cond.anchors.empty()) one["anchors"] = anchors(cond.anchors);
      more.push_back(std::move(one));
    }
    json["and"] = std::move(more);
  }
  if (plan.facing) json["frame"] = {{"facing", anchorJson(*plan.facing)}};
  if (plan.unknown) json["unknown"] = true;
  return json;
}

QueryPlan planFromJson(const nlohmann::json& json, int max_depth) {
  QueryPlan plan = nodeFromJson(json, "");
  if (auto reason = validatePlan(plan, max_depth)) throw InvalidPlan(*reason);
  return plan;
}

std::optional<std::string> validatePlanJson(const nlohmann::json& json, int max_depth) {
  try {
    planFromJson(json, max_depth);
  } catch (const InvalidPlan& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

std::string relationList(const QueryPlan& plan, bool quoted) {
  if (!plan.relation) return {};
  const auto one = [&](QueryRelation relation) {
    const std::string name(relationName(relation));
    return quoted ? "'" + name + "'" : name;
  };
  std::string out = one(*plan.relation);
  for (const QueryCondition& cond : plan.conditions) out += " and " + one(cond.relation);
  return out;
}

std::string formatPlan(const QueryPlan& plan) {
  const std::string target =
      quoted(nounText(plan)) + (plan.size ? ", size=" + std::string(sizeOrderName(*plan.size)) : "");
  if (!plan.relation) return "Query(" + target + ")";
  auto reference = [](const std::vector<QueryPlan>& anchors) {
    if (anchors.empty()) return std::string("Room");  // corner, middle
    if (anchors.size() == 1) return formatPlan(anchors[0]);
    std::string out = "[";
    for (std::size_t i = 0; i < anchors.size(); ++i)
      out += (i ? ", " : "") + formatPlan(anchors[i]);
    return out + "]";
  };
  std::string out = "Query(" + reference(plan.anchors) + ", " +
                    std::string(relationName(*plan.relation)) + ", " + target;
  for (const QueryCondition& cond : plan.conditions) {
    out += ", and " + std::string(relationName(cond.relation));
    if (!cond.anchors.empty()) out += " " + reference(cond.anchors);
  }
  if (plan.facing) out += ", facing=" + formatPlan(*plan.facing);
  return out + ")";
}

QueryPlan loadQueryPlan(const std::filesystem::path& file, int max_depth) {
  const nlohmann::json json = loadJsonFile(file);
  try {
    return planFromJson(json, max_depth);
  } catch (const InvalidPlan& e) {
    throw InputError(file.string(), e.what());
  }
}

std::string describePlan(const QueryPlan& plan) {
  std::string out;
  describe(plan, "target", 0, out);
  return out;
}

std::string parsedPlanText(const QueryPlan& plan) {
  std::string out = formatPlan(plan) + "\n" + describePlan(plan);
  const auto unknown = unknownNouns(plan);
  if (unknown.empty()) return out;
  out += "not in the vocabulary:";
  for (const auto& noun : unknown) out += " '" + noun + "'";
  return out + "\n";
}

}  // namespace og
