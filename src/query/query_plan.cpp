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

constexpr std::array<RelationInfo, 14> kRelations{{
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
         !plan.facing && !plan.unknown;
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
    if (plan.facing) return at(path, "a facing frame given without a relation");
  } else {
    const QueryRelation relation = *plan.relation;
    const std::string name(relationName(relation));
    const int need = anchorCount(relation);
    if (static_cast<int>(plan.anchors.size()) != need) {
      return at(path, "'" + name + "' needs " + std::to_string(need) +
                          (need == 1 ? " anchor" : " anchors") + ", got " +
                          std::to_string(plan.anchors.size()));
    }
    if (plan.facing && !isDirectional(relation)) {
      return at(path, "a facing frame applies only to left/right/front/behind, not '" + name +
                          "'");
    }
  }
  for (std::size_t i = 0; i < plan.anchors.size(); ++i) {
    const std::string sub = (path.empty() ? "" : path + ".") + "anchors[" + std::to_string(i) + "]";
    if (auto reason = validateNode(plan.anchors[i], sub)) return reason;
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

QueryPlan nodeFromJson(const nlohmann::json& json, const std::string& path) {
  static const std::array<std::string_view, 7> kKeys{"target", "attributes", "relation", "size",
                                                       "anchors", "frame", "unknown"};
  if (!json.is_object()) throw InvalidPlan(at(path, "a plan must be a JSON object"));
  for (auto it = json.begin(); it != json.end(); ++it) {
    if (std::find(kKeys.begin(), kKeys.end(), it.key()) == kKeys.end()) {
      throw InvalidPlan(at(path, "unknown key '" + it.key() +
                                     "' (known: target, attributes, relation, size, anchors, "
                                     "frame, unknown)"));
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
  if (auto rel = json.find("relation"); rel != json.end()) {
    if (!rel->is_string()) throw InvalidPlan(at(join(path, "relation"), "must be a string"));
    const auto name = rel->get<std::string>();
    plan.relation = relationFromName(name);
    if (!plan.relation) {
      throw InvalidPlan(at(join(path, "relation"), "unknown relation '" + name +
                                                       "' (known: " + knownRelationNames() +
                                                       ")"));
    }
  }
  if (auto anchors = json.find("anchors"); anchors != json.end()) {
    if (!anchors->is_array())
      throw InvalidPlan(at(join(path, "anchors"), "must be an array of anchors"));
    for (std::size_t i = 0; i < anchors->size(); ++i) {
      plan.anchors.push_back(
          anchorFromJson((*anchors)[i], join(path, "anchors[" + std::to_string(i) + "]")));
    }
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
  for (const auto& anchor : plan.anchors) collectUnknown(anchor, out);
  if (plan.facing) collectUnknown(*plan.facing, out);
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
  out += pad + "  relation: " + std::string(relationName(*plan.relation));
  out += plan.facing ? "  (facing the front of " + sizedNounText(*plan.facing) + ")\n"
                     : (isDirectional(*plan.relation) ? "  (world frame)\n" : "\n");
  for (std::size_t i = 0; i < plan.anchors.size(); ++i) {
    const std::string name =
        plan.anchors.size() == 1 ? "anchor" : "anchor " + std::to_string(i + 1);
    describe(plan.anchors[i], name, indent + 1, out);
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

int anchorCount(QueryRelation relation) { return relation == QueryRelation::Between ? 2 : 1; }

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

int planDepth(const QueryPlan& plan) {
  if (!plan.relation) return 0;
  int deepest = 0;
  for (const auto& anchor : plan.anchors) deepest = std::max(deepest, planDepth(anchor));
  if (plan.facing) deepest = std::max(deepest, planDepth(*plan.facing));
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
  if (!plan.anchors.empty()) {
    nlohmann::json anchors = nlohmann::json::array();
    for (const auto& anchor : plan.anchors) anchors.push_back(anchorJson(anchor));
    json["anchors"] = std::move(anchors);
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

std::string formatPlan(const QueryPlan& plan) {
  const std::string target =
      quoted(nounText(plan)) + (plan.size ? ", size=" + std::string(sizeOrderName(*plan.size)) : "");
  if (!plan.relation) return "Query(" + target + ")";
  std::string reference;
  if (plan.anchors.size() == 1) {
    reference = formatPlan(plan.anchors[0]);
  } else {
    reference = "[";
    for (std::size_t i = 0; i < plan.anchors.size(); ++i)
      reference += (i ? ", " : "") + formatPlan(plan.anchors[i]);
    reference += "]";
  }
  std::string out = "Query(" + reference + ", " + std::string(relationName(*plan.relation)) +
                    ", " + target;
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
