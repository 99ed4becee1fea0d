#include "og/server/scene_service.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <mutex>
#include <set>
#include <unordered_map>

#include "og/core/error.hpp"
#include "og/graph/export.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/ply.hpp"
#include "og/planning/planner.hpp"
#include "og/query/ask.hpp"
#include "og/query/graph_encoder.hpp"
#include "og/query/llm_planner.hpp"
#include "og/session/scene_session.hpp"

namespace og {

using nlohmann::json;

namespace {

static_assert(std::endian::native == std::endian::little, "the cloud layout is little-endian");

/// Points per leaf edge are chosen so that a leaf-sampled cloud stays near this size.
constexpr double kLeafCloudTarget = 1'000'000;

/// A float as the shortest decimal that reads back to it.
double num(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  double d = 0;
  std::from_chars(buf, r.ptr, d);
  return d;
}
json vec3(const Eigen::Vector3f& v) { return json::array({num(v.x()), num(v.y()), num(v.z())}); }
json boxJson(const Box3f& b) { return {{"min", vec3(b.min())}, {"max", vec3(b.max())}}; }

[[noreturn]] void bad(const std::string& message) { throw RequestError(400, message); }

void requireObject(const json& request) {
  if (!request.is_object()) bad("the request body must be a JSON object");
}
void checkKeys(const json& request, const std::set<std::string>& allowed) {
  for (const auto& [key, value] : request.items())
    if (!allowed.count(key)) bad(fmt::format("unknown field \"{}\"", key));
}

std::size_t utf8Length(const std::string& s) {
  return static_cast<std::size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

std::string textField(const json& request, const char* field) {
  const json& v = request.at(field);
  if (!v.is_string()) bad(fmt::format("{} must be a string", field));
  const std::string text = v.get<std::string>();
  const std::size_t n = utf8Length(text);
  if (text.find_first_not_of(" \t\r\n") == std::string::npos)
    bad(fmt::format("{} must not be empty", field));
  if (n > kMaxQueryChars) bad(fmt::format("{} must be at most {} characters (got {})", field, kMaxQueryChars, n));
  return text;
}

/// An integer field in [lo, hi].
std::int64_t intField(const json& request, const char* field, std::int64_t lo, std::int64_t hi) {
  const json& v = request.at(field);
  const std::string range = fmt::format("{} must be an integer in {}..{}", field, lo, hi);
  if (!v.is_number_integer()) bad(range);
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) bad(range);
  const std::int64_t x = v.get<std::int64_t>();
  if (x < lo || x > hi) bad(range);
  return x;
}

}  // namespace

struct SceneService::Impl {
  std::unique_ptr<SceneSession> session;  ///< the graph, queries and plans
  SceneOptions options;
  const OctreeGraph& g() const { return session->graph(); }
  json graph_json;
  std::string graph_body;
  SceneCloud cloud;
  Box3f plan_bounds;

  void setUpCloud() {
    if (!options.cloud.empty()) {
      const PlyMesh mesh = readPly(options.cloud);
      if (mesh.cloud.empty()) throw InputError(options.cloud, "the cloud has no vertices");
      if (!mesh.cloud.isConsistent()) throw InputError(options.cloud, "the cloud has non-finite vertices");
      const auto instances = mesh.vertex_labels.find("instance");
      const std::size_t n = mesh.cloud.size();
      cloud.positions = mesh.cloud.positions;
      cloud.colours.assign(n, Rgb8{128, 128, 128});
      cloud.node_ids.assign(n, -1);
      std::unordered_map<std::uint32_t, std::size_t> index_of;  // node id → node index
      for (std::size_t k = 0; k < g().nodes.size(); ++k) index_of.emplace(g().nodes[k].id, k);
      for (std::size_t v = 0; v < n; ++v) {
        if (mesh.cloud.hasColors()) cloud.colours[v] = mesh.cloud.colors[v];
        if (instances == mesh.vertex_labels.end()) continue;
        const std::int64_t id = instances->second[v];
        if (id <= 0 || id > std::numeric_limits<std::uint32_t>::max()) continue;
        if (const auto it = index_of.find(static_cast<std::uint32_t>(id)); it != index_of.end()) {
          cloud.node_ids[v] = static_cast<std::int32_t>(id);
          cloud.colours[v] = nodeColour(it->second);
        }
      }
      return;
    }
    // Without a cloud: an m×m×m lattice of points inside every occupied leaf.
    std::size_t leaves = 0;
    for (const auto& node : g().nodes) leaves += node.octree.leafCount();
    if (leaves == 0) return;
    const int m = std::clamp(static_cast<int>(std::cbrt(kLeafCloudTarget / double(leaves))), 1, 4);
    for (std::size_t k = 0; k < g().nodes.size(); ++k) {
      const GraphNode& node = g().nodes[k];
      const Rgb8 colour = nodeColour(k);
      for (std::size_t l = 0; l < node.octree.leafCount(); ++l) {
        const Box3f box = node.octree.leafBox(l);
        const Eigen::Vector3f step = box.sizes() / float(m);
        for (int z = 0; z < m; ++z)
          for (int y = 0; y < m; ++y)
            for (int x = 0; x < m; ++x) {
              cloud.positions.push_back(box.min() + step.cwiseProduct(Eigen::Vector3f(x + 0.5f, y + 0.5f, z + 0.5f)));
              cloud.colours.push_back(colour);
              cloud.node_ids.push_back(static_cast<std::int32_t>(node.id));
            }
      }
    }
  }

  void setUpGraphJson() {
    json nodes = json::array();
    for (const GraphNode& n : g().nodes)
      nodes.push_back({{"id", n.id},
                       {"label", n.label},
                       {"caption", n.caption},
                       {"score", num(n.confidence)},
                       {"centre", vec3(n.centre)},
                       {"bbox", boxJson(n.bbox)},
                       {"leaves", n.octree.leafCount()},
                       {"points", n.vertex_count}});
    json edges = json::array();
    for (const GraphEdge& e : g().edges)
      edges.push_back({{"a", g().nodes[e.i].id},
                       {"b", g().nodes[e.j].id},
                       {"distance", num(e.distance)},
                       {"relations", e.relation.words()}});
    std::string encoder_field = session->encoderName();
    if (encoder_field.empty()) encoder_field = recordedEncoderName(g());
    graph_json = {{"scene", options.name},
                  {"encoder", encoder_field},
                  {"bounds", boxJson(g().nodes.empty() ? Box3f(Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero())
                                                         : g().bounds())},
                  {"nodes", std::move(nodes)},
                  {"edges", std::move(edges)},
                  {"capabilities", {{"query", session->canQuery()}, {"plan", session->canPlan()}}}};
    graph_body = graph_json.dump();
  }

  Eigen::Vector3d point(const json& request, const char* field) const {
    const json& v = request.at(field);
    const std::string shape = fmt::format("{} must be [x, y, z] in metres", field);
    if (!v.is_array() || v.size() != 3) bad(shape);
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) {
      if (!v[k].is_number()) bad(shape);
      p[k] = v[k].get<double>();
      if (!std::isfinite(p[k])) bad(shape);
    }
    const Eigen::Vector3f lo = plan_bounds.min(), hi = plan_bounds.max();
    if (!plan_bounds.cast<double>().contains(p))
      bad(fmt::format("{} ({:.3f}, {:.3f}, {:.3f}) is outside the map: ({:.2f}, {:.2f}, {:.2f}) – ({:.2f}, {:.2f}, "
                      "{:.2f}) including a {} m margin",
                      field, p.x(), p.y(), p.z(), lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), kPlanBoundsMargin));
    return p;
  }

  /// Parser, then the LLM planner (og::ask); the answer of an understood utterance (422 otherwise).
  Answer answer(const std::string& text, std::string* source) const {
    AskResult asked;
    try {
      asked = session->ask(text);
    } catch (const InputError& e) {
      throw RequestError(422, e.what());
    }
    if (!asked.understood) throw RequestError(422, notUnderstoodText(asked.reason));
    if (source) *source = std::string(planSourceName(asked.source));
    return std::move(asked.answer);
  }
};

SceneService::SceneService(OctreeGraph graph, SceneOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  SessionOptions session;
  session.enable_query = s.options.enable_query;
  session.enable_plan = s.options.enable_plan;
  session.strict_capabilities = true;
  session.encoder = s.options.encoder;
  session.data_dir = s.options.data_dir;
  session.retrieval = s.options.retrieval;
  session.planner = s.options.planner;
  session.llm = s.options.llm;
  s.session = std::make_unique<SceneSession>(std::move(graph), std::move(session));
  s.session->buildPlanner();  // at start-up: plans answer at once, a failing grid turns planning off
  if (!s.g().nodes.empty()) {
    const Box3f b = s.g().bounds();
    const Eigen::Vector3f margin = Eigen::Vector3f::Constant(float(kPlanBoundsMargin));
    s.plan_bounds = Box3f(b.min() - margin, b.max() + margin);
  }
  s.setUpCloud();
  s.setUpGraphJson();
}

SceneService SceneService::load(const std::filesystem::path& ogx, SceneOptions options) {
  if (options.name.empty()) options.name = ogx.stem().string();
  return SceneService(loadOgx(ogx), std::move(options));
}

SceneService::SceneService(SceneService&&) noexcept = default;
SceneService& SceneService::operator=(SceneService&&) noexcept = default;
SceneService::~SceneService() = default;

const OctreeGraph& SceneService::graph() const noexcept { return impl_->g(); }
bool SceneService::canQuery() const noexcept { return impl_->session->canQuery(); }
bool SceneService::canPlan() const noexcept { return impl_->session->canPlan(); }
const std::string& SceneService::queryUnavailable() const noexcept { return impl_->session->queryUnavailable(); }
const std::string& SceneService::planUnavailable() const noexcept { return impl_->session->planUnavailable(); }
const std::string& SceneService::encoderName() const noexcept { return impl_->session->encoderName(); }
const std::string& SceneService::encoderReason() const noexcept { return impl_->session->encoderReason(); }
const json& SceneService::graphJson() const noexcept { return impl_->graph_json; }
const std::string& SceneService::graphBody() const noexcept { return impl_->graph_body; }
const SceneCloud& SceneService::cloud() const noexcept { return impl_->cloud; }

std::vector<float> SceneService::leafBoxes(std::uint32_t index) const {
  const Octree& octree = impl_->g().nodes.at(index).octree;
  std::vector<float> boxes;
  boxes.reserve(octree.leafCount() * 6);
  for (std::size_t l = 0; l < octree.leafCount(); ++l) {
    const Box3f b = octree.leafBox(l);
    boxes.insert(boxes.end(), {b.min().x(), b.min().y(), b.min().z(), b.max().x(), b.max().y(), b.max().z()});
  }
  return boxes;
}

std::optional<json> SceneService::leavesJson(std::uint32_t id) const {
  const auto index = impl_->g().findNode(id);
  if (!index) return std::nullopt;
  json boxes = json::array();
  for (float v : leafBoxes(*index)) boxes.push_back(num(v));
  return json{{"id", id}, {"boxes", std::move(boxes)}};
}

SceneCloud SceneService::cloudSample(std::size_t max_points) const {
  const SceneCloud& full = impl_->cloud;
  if (full.size() <= max_points) return full;
  SceneCloud out;
  out.positions.reserve(max_points);
  out.colours.reserve(max_points);
  out.node_ids.reserve(max_points);
  for (std::size_t k = 0; k < max_points; ++k) {
    const std::size_t i = static_cast<std::size_t>((std::uint64_t(k) * full.size()) / max_points);
    out.positions.push_back(full.positions[i]);
    out.colours.push_back(full.colours[i]);
    out.node_ids.push_back(full.node_ids[i]);
  }
  return out;
}

std::string SceneService::cloudBytes(std::size_t max_points) const { return encodeCloud(cloudSample(max_points)); }

std::string encodeCloud(const SceneCloud& cloud) {
  const std::size_t n = cloud.size();
  std::string out(4 + n * (12 + 3 + 4), '\0');
  const auto count = static_cast<std::uint32_t>(n);
  char* p = out.data();
  std::memcpy(p, &count, 4);
  p += 4;
  for (const auto& v : cloud.positions) {
    std::memcpy(p, v.data(), 12);
    p += 12;
  }
  for (const Rgb8& c : cloud.colours) {
    *p++ = static_cast<char>(c.r);
    *p++ = static_cast<char>(c.g);
    *p++ = static_cast<char>(c.b);
  }
  if (n) std::memcpy(p, cloud.node_ids.data(), n * 4);
  return out;
}

SceneCloud decodeCloud(const std::string& bytes) {
  if (bytes.size() < 4) throw InputError("cloud: shorter than its 4-byte count");
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data(), 4);
  if (bytes.size() != 4 + std::size_t(count) * 19)
    throw InputError(fmt::format("cloud: {} bytes do not hold {} points", bytes.size(), count));
  SceneCloud c;
  c.positions.resize(count);
  c.colours.resize(count);
  c.node_ids.resize(count);
  const char* p = bytes.data() + 4;
  for (auto& v : c.positions) {
    std::memcpy(v.data(), p, 12);
    p += 12;
  }
  for (Rgb8& col : c.colours) {
    col = {static_cast<std::uint8_t>(p[0]), static_cast<std::uint8_t>(p[1]), static_cast<std::uint8_t>(p[2])};
    p += 3;
  }
  if (count) std::memcpy(c.node_ids.data(), p, std::size_t(count) * 4);
  return c;
}

std::size_t parseMaxPoints(const std::string& text) {
  const std::string range = fmt::format("max_points must be an integer in 1..{}", kMaxCloudPoints);
  if (text.empty() || text.size() > 10 || text.find_first_not_of("0123456789") != std::string::npos) bad(range);
  std::size_t n = 0;
  std::from_chars(text.data(), text.data() + text.size(), n);
  if (n < 1 || n > kMaxCloudPoints) bad(range);
  return n;
}

json SceneService::query(const json& request) const {
  const Impl& s = *impl_;
  requireObject(request);
  checkKeys(request, {"text", "top_k"});
  if (!request.contains("text")) bad("text is required");
  const std::string text = textField(request, "text");
  const int top_k = request.contains("top_k") ? static_cast<int>(intField(request, "top_k", 1, kMaxTopK)) : 5;
  if (!s.session->canQuery())
    throw RequestError(503, "queries are unavailable: " + s.session->queryUnavailable());
  std::string source;
  const Answer a = s.answer(text, &source);
  return s.session->answerJson(text, a, source, static_cast<std::size_t>(top_k));
}

json SceneService::plan(const json& request) const {
  const Impl& s = *impl_;
  requireObject(request);
  checkKeys(request, {"from", "to", "to_query", "to_node", "algorithm"});
  if (!request.contains("from")) bad("from is required");
  const int goals = int(request.contains("to")) + int(request.contains("to_query")) + int(request.contains("to_node"));
  if (goals != 1) bad("give exactly one goal: to, to_query or to_node");
  std::string algorithm = s.options.planner.algorithm;
  if (request.contains("algorithm")) {
    const json& v = request["algorithm"];
    if (!v.is_string() || !searchAlgorithmNamed(v.get<std::string>()))
      bad(std::string("algorithm must be ") + kAlgorithmNames);
    algorithm = v.get<std::string>();
  }
  SceneSession& session = *s.session;
  if (!session.canPlan()) throw RequestError(503, "planning is unavailable: " + session.planUnavailable());
  const Eigen::Vector3d from = s.point(request, "from");
  PlanGoal goal;
  if (request.contains("to")) {
    goal.point = s.point(request, "to");
  } else if (request.contains("to_node")) {
    goal.node_id = static_cast<std::uint32_t>(intField(request, "to_node", 0, std::numeric_limits<std::uint32_t>::max()));
  } else {
    goal.text = textField(request, "to_query");
  }
  ResolvedGoal resolved;
  try {
    resolved = session.resolveGoal(goal);
  } catch (const InputError& e) {
    throw RequestError(422, e.what());
  }
  using F = ResolvedGoal::Failure;
  if (resolved.failure == F::QueryUnavailable) throw RequestError(503, "queries are unavailable: " + resolved.message);
  if (resolved.failure == F::UnknownNode) throw RequestError(404, resolved.message);
  if (resolved.failure == F::NotUnderstood) throw RequestError(422, resolved.message);
  PlanResult r;
  r.algorithm = algorithm;
  r.start = from;
  if (resolved.failure == F::NoAnswer) {  // not an error: nothing found
    r.reason = resolved.message;
    return session.planJson(r, resolved);
  }
  const SearchAlgorithm search = searchAlgorithmNamed(algorithm).value_or(SearchAlgorithm::AStar);
  r = session.plan(from, resolved, search);
  if (r.algorithm.empty()) r.algorithm = algorithm;
  return session.planJson(r, resolved);
}

}  // namespace og
