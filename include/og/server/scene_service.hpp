#pragma once
// What `octree-graph serve` answers, without HTTP: the graph, leaves, cloud, query and plan of
// one scene, as JSON values and bytes (docs/server.md).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "og/core/image.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/planning/planner_config.hpp"
#include "og/query/llm_config.hpp"
#include "og/query/retrieval.hpp"

namespace og {

/// A request the service refuses: the HTTP status (4xx/5xx) and the message for {"error": ...}.
class RequestError : public std::runtime_error {
 public:
  RequestError(int status, const std::string& message)
      : std::runtime_error(message), status_(status) {}
  int status() const noexcept { return status_; }

 private:
  int status_;
};

/// Limits of the cloud endpoint.
inline constexpr std::size_t kDefaultCloudPoints = 200'000;
inline constexpr std::size_t kMaxCloudPoints = 5'000'000;
/// Limits of the query endpoint.
inline constexpr std::size_t kMaxQueryChars = 500;
inline constexpr int kMaxTopK = 50;
/// Plan points may lie this far outside the graph bounds (metres).
inline constexpr double kPlanBoundsMargin = 1.0;

/// What a SceneService is built with.
struct SceneOptions {
  std::string name;                ///< "scene" of the graph JSON (default: the file stem)
  std::filesystem::path cloud;     ///< instances.ply (vertex "instance" = node id); empty: leaves
  bool enable_query = true;        ///< build the text encoder and retriever
  bool enable_plan = true;         ///< build the planner grid
  TextEncoderKind encoder = TextEncoderKind::Auto;
  std::filesystem::path data_dir;  ///< CLIP table folder for the encoder
  RetrievalConfig retrieval;
  PlannerConfig planner;
  std::optional<LlmConfig> llm;    ///< fallback for utterances the parser does not understand
};

/// The scene cloud as sent by GET /api/cloud: positions, colours and node ids (−1 = none).
struct SceneCloud {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Rgb8> colours;
  std::vector<std::int32_t> node_ids;
  std::size_t size() const noexcept { return positions.size(); }
};

/// One scene's API. Built once; every const member function is safe to call from several
/// threads (the planner is guarded by a mutex).
class SceneService {
 public:
  /// Throws InputError for a bad cloud file. A failing encoder or planner grid does not throw:
  /// the capability is off and its endpoint answers 503 with the reason.
  SceneService(OctreeGraph graph, SceneOptions options);
  /// Loads the .ogx (InputError naming the file when bad).
  static SceneService load(const std::filesystem::path& ogx, SceneOptions options);
  SceneService(SceneService&&) noexcept;
  SceneService& operator=(SceneService&&) noexcept;
  ~SceneService();

  const OctreeGraph& graph() const noexcept;
  bool canQuery() const noexcept;
  bool canPlan() const noexcept;
  /// Why query / plan is off ("" when on).
  const std::string& queryUnavailable() const noexcept;
  const std::string& planUnavailable() const noexcept;
  /// The text encoder queries use and why it was chosen ("" when query is off).
  const std::string& encoderName() const noexcept;
  const std::string& encoderReason() const noexcept;

  /// GET /api/graph.
  const nlohmann::json& graphJson() const noexcept;
  /// The same, serialised (cached).
  const std::string& graphBody() const noexcept;
  /// GET /api/nodes/{id}/leaves; nullopt for an unknown id.
  std::optional<nlohmann::json> leavesJson(std::uint32_t id) const;
  /// Flat leaf boxes of a node index (6 floats per leaf).
  std::vector<float> leafBoxes(std::uint32_t index) const;
  /// The full cloud (the PLY's, or sampled from the octree leaves).
  const SceneCloud& cloud() const noexcept;
  /// At most max_points of the cloud, evenly spread (deterministic).
  SceneCloud cloudSample(std::size_t max_points) const;
  /// GET /api/cloud: uint32 count, count×3 float32, count×3 uint8, count int32 (little-endian).
  std::string cloudBytes(std::size_t max_points) const;
  /// POST /api/query: request {"text", "top_k"}; RequestError for a bad request (400), an
  /// utterance that is not understood (422) or no encoder (503).
  nlohmann::json query(const nlohmann::json& request) const;
  /// POST /api/plan: request {"from", "to" | "to_query" | "to_node", "algorithm"}.
  nlohmann::json plan(const nlohmann::json& request) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Serialises a cloud in the GET /api/cloud layout.
std::string encodeCloud(const SceneCloud& cloud);
/// Parses that layout; InputError when the size does not match the count.
SceneCloud decodeCloud(const std::string& bytes);

/// The max_points query parameter: decimal digits, 1..kMaxCloudPoints (RequestError 400).
std::size_t parseMaxPoints(const std::string& text);

}  // namespace og
