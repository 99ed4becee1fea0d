#include "og/pipeline/build_scene.hpp"
#include "og/pipeline/evaluate_scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/core/resources.hpp"
#include "og/eval/class_table.hpp"
#include "og/eval/prediction_layout.hpp"
#include "og/eval/protocol.hpp"
#include "og/graph/export.hpp"
#include "og/pipeline/graph_from_instances.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/class_names.hpp"
#include "og/io/dataset.hpp"
#include "og/io/frame_stride.hpp"
#include "og/io/npy.hpp"
#include "og/io/ply.hpp"
#include "og/mapping/instance_map_file.hpp"
#include "og/mapping/labeling.hpp"
#include "og/mapping/mapping.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/oracle.hpp"
#include "og/perception/perception_sources.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

/// The build config file's own keys (mapping and graph sections are read by their stages).
struct BuildSettings {
  int stride = kAutoStride;  ///< every stride-th frame; kAutoStride = from the camera path
  int width = 0;            ///< image size the frames are read at; 0 = the dataset's own
  int height = 0;
  std::string vocabulary;   ///< see BuildRequest::vocabulary
  std::string semantic_vocabulary;  ///< see BuildRequest::semantic_vocabulary
  std::string protocol = "paper";   ///< see BuildRequest::protocol
  std::string encoder;      ///< see BuildRequest::encoder

  template <class V>
  void fields(V& v) {
    v("stride", stride);
    v("width", width);
    v("height", height);
    v("vocabulary", vocabulary);
    v("semantic_vocabulary", semantic_vocabulary);
    v("protocol", protocol);
    v("encoder", encoder);
  }
  void validate() const {
    configCheck(stride >= 1 || stride == kAutoStride, "stride must be >= 1 or \"auto\"");
    configCheck(protocol == "paper" || protocol == "benchmark",
                "protocol must be \"paper\" or \"benchmark\"");
    configCheck(width >= 0 && height >= 0 && (width == 0) == (height == 0),
                "width and height must both be 0 or both be positive");
  }
};

struct Settings {
  BuildSettings build;
  MappingConfig mapping;
  GraphConfig graph;
  FloorLayerConfig floor_layer;   ///< the config's "floor_layer" section
  VolumeLayerConfig volume_layer;  ///< the config's "volume_layer" section
  RgbdSegmenterConfig segmenter;  ///< the config's "segmenter" section (--perception builtin)
};

Settings loadSettings(const BuildRequest& r) {
  Settings s;
  nlohmann::json j = r.config_file.empty() ? r.config : loadJsonFile(r.config_file);
  const std::string where = !r.config_file.empty() ? r.config_file
                            : r.config.empty()      ? std::string("build options")
                                                    : std::string("build config");
  if (!j.is_object()) throw InputError(where, "the build config must be a JSON object");
  nlohmann::json mapping = j.contains("mapping") ? j["mapping"] : nlohmann::json::object();
  nlohmann::json graph = j.contains("graph") ? j["graph"] : nlohmann::json::object();
  nlohmann::json segmenter = j.contains("segmenter") ? j["segmenter"] : nlohmann::json::object();
  nlohmann::json floor_layer =
      j.contains("floor_layer") ? j["floor_layer"] : nlohmann::json::object();
  nlohmann::json volume_layer =
      j.contains("volume_layer") ? j["volume_layer"] : nlohmann::json::object();
  for (const char* section : {"mapping", "graph", "segmenter", "floor_layer", "volume_layer"}) j.erase(section);
  const bool config_stride = j.contains("stride");
  if (config_stride) {
    const nlohmann::json& v = j["stride"];
    if (v == "auto") j["stride"] = kAutoStride;
    else if (!v.is_number_integer() || v.get<long long>() < 1)
      throw InputError(where, "stride must be a positive integer or \"auto\"");
  }
  s.build = loadConfig<BuildSettings>(j, where);
  if (!mapping.is_object()) throw InputError(where, "'mapping' must be an object");
  // `build` merges with `improved` unless told otherwise; the library's default stays the
  // authors' merge (presets::scannet()).
  if (!r.preset.empty())
    mapping["preset"] = r.preset;
  else if (!mapping.contains("preset"))
    mapping["preset"] = "improved";
  s.mapping = mappingConfigFromJson(mapping, where + ": mapping");
  s.graph = loadConfig<GraphConfig>(graph, where + ": graph");
  s.segmenter = loadConfig<RgbdSegmenterConfig>(segmenter, where + ": segmenter");
  s.floor_layer = loadConfig<FloorLayerConfig>(floor_layer, where + ": floor_layer");
  s.volume_layer = loadConfig<VolumeLayerConfig>(volume_layer, where + ": volume_layer");
  if (r.stride) s.build.stride = *r.stride;
  else if (!config_stride && s.mapping.preset != "improved") s.build.stride = 5;  // the authors' value
  if (!r.vocabulary.empty()) s.build.vocabulary = r.vocabulary;
  if (!r.encoder.empty()) s.build.encoder = r.encoder;
  if (!r.protocol.empty()) s.build.protocol = r.protocol;
  if (!r.semantic_vocabulary.empty()) s.build.semantic_vocabulary = r.semantic_vocabulary;
  if (s.build.vocabulary.empty())
    s.build.vocabulary = s.mapping.preset == "replica" ? "replica" : "scannet200";
  if (s.build.semantic_vocabulary.empty())
    s.build.semantic_vocabulary = s.build.protocol == "paper" && s.build.vocabulary == "scannet200"
                                      ? "scannet20"
                                      : s.build.vocabulary;
  try {
    s.build.validate();
  } catch (const ConfigError& e) {
    throw InputError(where, e.what());
  }
  return s;
}

/// Class names and ids of the vocabulary.
struct VocabularyTable {
  std::string source;
  std::vector<std::string> names;
  std::vector<std::uint32_t> ids;  ///< class id of each name (prediction files, eval)
};

VocabularyTable loadVocabulary(const std::string& spec) {
  VocabularyTable v;
  v.source = spec;
  if (fs::path(spec).extension() == ".txt") {
    v.names = readClassNames(spec);
    for (std::size_t i = 0; i < v.names.size(); ++i) v.ids.push_back(static_cast<std::uint32_t>(i + 1));
  } else {
    const ClassTable table = classTableFromSpec(spec);
    for (const ClassInfo& c : table.classes()) {
      v.names.push_back(c.name);
      v.ids.push_back(c.id);
    }
  }
  if (v.names.empty()) throw InputError(spec, "the vocabulary has no class names");
  return v;
}

/// perception/oracle.json of a folder the oracle wrote (null when there is none).
nlohmann::json oracleInfo(const fs::path& perception_dir) {
  const fs::path info = perception_dir / "oracle.json";
  return fs::is_regular_file(info) ? loadJsonFile(info) : nlohmann::json();
}

/// The encoder the oracle recorded, if any.
std::string recordedEncoder(const nlohmann::json& info) {
  if (info.contains("encoder") && info["encoder"].is_string()) return info["encoder"].get<std::string>();
  return {};
}

OracleConfig oracleConfig(const std::string& spec, const nlohmann::json& info,
                          const fs::path& info_file) {
  if (spec == "perfect") return OracleConfig::perfect();
  if (!spec.empty()) return loadConfig<OracleConfig>(loadJsonFile(spec), spec);
  if (info.contains("config")) return loadConfig<OracleConfig>(info["config"], info_file.string());
  return OracleConfig{};
}

bool writtenByPerceive(const nlohmann::json& info) {
  return info.contains("source") && info["source"].is_string() &&
         info["source"].get<std::string>().rfind("segmenter:", 0) == 0;
}

/// A folder `perceive --clip` wrote records its CLIP model: the build must use the same one.
void checkRecordedClip(const fs::path& perception_dir, const fs::path& clip) {
  const fs::path file = perception_dir / "perception.json";
  if (!fs::is_regular_file(file)) return;
  const nlohmann::json info = loadJsonFile(file);
  const bool featureless = info.contains("dim") && info["dim"] == 0;
  if (featureless && writtenByPerceive(info))
    throw InputError(file, "the perception has no features to label instances with (written by "
                           "`perceive` without --clip): run perceive with --clip MODEL_DIR");
  if (!info.contains("clip") || !info["clip"].is_string()) return;
  const std::string recorded = info["clip"].get<std::string>();
  if (clip.empty())
    throw InputError(file, "the features come from CLIP model '" + recorded +
                               "': give --clip MODEL_DIR so that its text tower encodes the "
                               "vocabulary");
  const ClipModelInfo given = loadClipModelInfo(clip);
  if (given.name != recorded)
    throw InputError(file, "the features come from CLIP model '" + recorded + "' but --clip " +
                               clip.string() + " is '" + given.name + "'");
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Per-stage wall time and peak resident memory, as report.json's "stages" entries.
class StageClock {
 public:
  StageClock() { peak_windows_ = resetPeakResident(); }
  template <class F>
  auto run(const std::string& name, F&& work) {
    resetPeakResident();
    const auto t0 = std::chrono::steady_clock::now();
    if constexpr (std::is_void_v<decltype(work())>) {
      work();
      record(name, since(t0));
    } else {
      auto result = work();
      record(name, since(t0));
      return result;
    }
  }
  nlohmann::json json() const {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& s : stages_) j.push_back(s);
    return j;
  }
  bool perStagePeaks() const { return peak_windows_; }

 private:
  void record(const std::string& name, double seconds) {
    stages_.push_back({{"stage", name},
                       {"seconds", seconds},
                       {"peak_rss_bytes", peakResidentBytes()},
                       {"rss_bytes_after", residentBytes()}});
  }
  std::vector<nlohmann::json> stages_;
  bool peak_windows_ = false;
};

/// A registered live source ("oracle", a program's own), not a folder.
bool isLiveSource(const std::string& spec) {
  return !spec.empty() && spec.rfind("folder:", 0) != 0 && perceptionSources().contains(spec);
}

/// The folder a folder spec names ("DIR" or "folder:DIR"; empty = DATASET/perception).
fs::path perceptionFolder(const BuildRequest& r) {
  if (r.perception.empty()) return r.dataset / "perception";
  if (r.perception.rfind("folder:", 0) == 0) return r.perception.substr(7);
  return r.perception;
}

/// The CLIP towers and the live segmenter, loaded first: a missing or mismatched model fails
/// before the slow steps.
struct Models {
  std::unique_ptr<TextEncoder> clip_text;
  std::shared_ptr<const ClipImageEncoder> clip_image;
  std::unique_ptr<Segmenter> segmenter;
};

Models loadModels(const BuildRequest& r, const Settings& s, bool live_segmenter) {
  if (live_segmenter && r.clip.empty())
    throw InputError("--perception " + r.perception +
                     " needs --clip MODEL_DIR: the masks need CLIP features to be merged and "
                     "labelled (`octree-graph perceive` writes masks without features)");
  if (!r.clip.empty() && !s.build.encoder.empty())
    throw InputError("--clip encodes the vocabulary with the CLIP text tower: drop the encoder "
                     "setting ('" + s.build.encoder + "')");
  if (!r.dataset.empty() && !live_segmenter && !isLiveSource(r.perception)) {
    const fs::path dir = perceptionFolder(r);
    if (fs::is_directory(dir)) checkRecordedClip(dir, r.clip);
  }
  ClipRuntimeConfig clip_runtime;
  clip_runtime.threads = r.threads;
  Models m;
  if (!r.clip.empty()) loadClipModelInfo(r.clip);  // names a missing folder or clip.json
  if (!r.clip.empty()) m.clip_text = std::make_unique<TorchScriptTextEncoder>(r.clip, clip_runtime);
  if (live_segmenter) m.clip_image = std::make_shared<const ClipImageEncoder>(r.clip, clip_runtime);
  if (live_segmenter) m.segmenter = makeSegmenter(r.perception, s.segmenter, r.threads);
  return m;
}

/// The text encoder of the vocabulary and why it was chosen.
struct ChosenEncoder {
  std::unique_ptr<TextEncoder> encoder;
  std::string reason;
};

ChosenEncoder chooseEncoder(const BuildRequest& r, const Settings& s, Models& models,
                            const nlohmann::json& oracle_info, const fs::path& perception_dir) {
  if (models.clip_text) return {std::move(models.clip_text), "the text tower of --clip"};
  if (!s.build.encoder.empty())
    return {makeTextEncoder(parseTextEncoderKind(s.build.encoder), r.data_dir), "asked for"};
  const std::string recorded = recordedEncoder(oracle_info);
  if (recorded.empty())
    return {makeTextEncoder(TextEncoderKind::Auto, r.data_dir),
            textEncoderReason(TextEncoderKind::Auto, r.data_dir)};
  return {makeTextEncoderNamed(recorded, r.data_dir),
          "the one the perception was made with (" + (perception_dir / "oracle.json").string() + ")"};
}

/// Where the masks come from: a folder, a live source (the oracle or one a program registered,
/// perceptionSources()) or a live segmenter.
struct PerceptionChoice {
  bool live_source = false, live_segmenter = false;
  fs::path dir;                ///< the folder read (or the dataset's, for a live source)
  nlohmann::json oracle_info;  ///< dir/oracle.json, null when there is none
  bool liveOracle(const BuildRequest& r) const { return live_source && r.perception == "oracle"; }
};

PerceptionChoice findPerception(const BuildRequest& r, bool live_segmenter) {
  PerceptionChoice p;
  p.live_segmenter = live_segmenter;
  if (live_segmenter) return p;
  p.live_source = isLiveSource(r.perception);
  p.dir = p.live_source ? r.dataset / "perception" : perceptionFolder(r);
  if (!p.live_source && !fs::is_directory(p.dir))
    throw InputError(p.dir, r.perception.empty()
                                ? "no perception folder in the dataset: give --perception DIR "
                                  "(precomputed .npz) or --perception oracle"
                                : "perception folder not found");
  p.oracle_info = oracleInfo(p.dir);
  return p;
}

std::unique_ptr<PerceptionSource> makePerception(const BuildRequest& r, const PerceptionChoice& p,
                                                 Models& models, const TextEncoder& encoder) {
  // The segmenter was loaded before the slow steps (loadModels).
  if (p.live_segmenter)
    return std::make_unique<SegmenterPerception>(std::move(models.segmenter),
                                                 std::move(models.clip_image));
  if (!p.liveOracle(r) && !r.oracle_config.empty())
    throw InputError("--oracle-config applies to --perception oracle only");
  PerceptionContext context;
  context.dataset = r.dataset;
  context.encoder = &encoder;
  if (p.liveOracle(r))
    context.oracle = oracleConfig(r.oracle_config, p.oracle_info, r.dataset / "perception" / "oracle.json");
  return makePerceptionSource(p.live_source ? r.perception : "folder:" + p.dir.string(), context);
}

/// Labels the map's instances and fills the build's per-instance classes: predictions from the
/// instance-evaluation IFA feature (paper) or the map's, vertex labels in the semantic vocabulary.
void labelScene(SceneBuild& b, const Settings& s, const ProtocolRules& rules,
                const VocabularyTable& labels, const VocabularyTable& semantic, bool own_semantic,
                const TextEncoder& encoder, const fs::path& where, bool from_clip) {
  InstanceMap& map = b.map;
  if (!map.instances.empty() && map.instances[0].feature.empty())
    throw InputError(where, "the perception has no features to label instances with (masks "
                            "written by `perceive` without --clip?): add CLIP features");
  if (!map.instances.empty() && map.instances[0].feature.size() != encoder.dim())
    throw InputError(where, fmt::format("the perception's features have dimension {} "
                                        "but the text encoder {} gives {}: pick the "
                                        "encoder that made them ({})",
                                        map.instances[0].feature.size(), encoder.name(),
                                        encoder.dim(), from_clip ? "--clip" : "--encoder"));
  const Vocabulary vocabulary = Vocabulary::fromEncoder(labels.names, encoder);
  labelInstances(map, vocabulary, s.mapping.labels);
  const LabelFeature instance_feature =
      rules.instance_temperature ? LabelFeature::Instance : LabelFeature::Map;
  for (const MapInstance& inst : map.instances) {
    const LabelChoice c = chooseLabel(inst, vocabulary, s.mapping.labels, instance_feature);
    b.instance_classes.push_back(labels.ids[static_cast<std::size_t>(c.label)]);
    b.instance_confidences.push_back(rules.unit_confidence ? 1.0 : c.confidence);
  }
  const Vocabulary semantic_vocabulary =
      own_semantic ? Vocabulary::fromEncoder(semantic.names, encoder) : Vocabulary{};
  for (const MapInstance& inst : map.instances) {
    const int label =
        own_semantic ? chooseLabel(inst, semantic_vocabulary, s.mapping.labels).label : inst.label;
    b.semantic_classes.push_back(
        label >= 0 ? static_cast<std::int32_t>(semantic.ids[static_cast<std::size_t>(label)]) : 0);
  }
}

/// The Octree-Graph with what the scan saw of its floor (ground planning whatever the merge
/// made of it) and, along its depth rays, of free space (flying agents).
OctreeGraph buildGraph(const InstanceMap& map, const PointCloud& scene, const Dataset& dataset,
                       const Settings& s) {
  OctreeGraph g = buildOctreeGraph(map, scene, s.graph);
  if (s.floor_layer.enabled) {
    std::vector<Eigen::Vector3d> cameras;
    for (std::size_t i = 0; i < dataset.frameCount(); ++i) {
      const Eigen::Vector3d c = dataset.pose(i).translation();
      if (c.allFinite()) cameras.push_back(c);
    }
    g.floor_layer = buildFloorLayer(scene.positions, cameras, s.floor_layer);
  }
  if (s.volume_layer.enabled) g.volume_layer = buildVolumeLayer(scene.positions, s.volume_layer);
  // One pass over the depth frames serves both layers: floor seen, free space crossed.
  const std::size_t floor_step = g.floor_layer && s.floor_layer.depth_floor
                                     ? static_cast<std::size_t>(s.floor_layer.depth_frame_step) : 0;
  const std::size_t carve_step = g.volume_layer && s.volume_layer.carve
                                     ? static_cast<std::size_t>(s.volume_layer.frame_step) : 0;
  for (std::size_t i = 0; (floor_step || carve_step) && i < dataset.frameCount(); ++i) {
    const bool floor = floor_step && i % floor_step == 0, carve = carve_step && i % carve_step == 0;
    if (!floor && !carve) continue;
    const Frame f = dataset.frame(i, FrameParts::depthOnly());
    const Intrinsics K = f.K.width == f.depth.width() ? f.K : f.K.scaledTo(f.depth.width(), f.depth.height());
    if (floor) observeFloorInDepth(*g.floor_layer, f.depth, K, f.pose, s.floor_layer);
    if (carve)
      carveVolumeLayer(*g.volume_layer, f.depth, K, f.pose, s.volume_layer.pixel_step, s.volume_layer.max_range);
  }
  return g;
}

std::size_t loopMerges(const MappingReport& report) {
  std::size_t merges = 0;
  for (const auto& h : report.heavy_merges)
    for (const MergeLoopReport* loop : {&h.loop_centred, &h.loop_rest, &h.loop_all})
      for (std::size_t m : loop->merged) merges += m;
  return merges;
}

nlohmann::json layerCounts(const OctreeGraph& graph) {
  nlohmann::json floor, volume;
  if (graph.floor_layer)
    floor = {{"observed", graph.floor_layer->count(FloorCell::Observed)},
             {"traversed", graph.floor_layer->count(FloorCell::Traversed)},
             {"unknown", graph.floor_layer->count(FloorCell::Unknown)}};
  if (graph.volume_layer)
    volume = {{"occupied", graph.volume_layer->count()},
              {"observed_free", graph.volume_layer->freeCount()}};
  return {{"floor_layer_cells", floor}, {"volume_layer_voxels", volume}};
}

}  // namespace

namespace {

/// The report's record of an automatic stride; null when the stride was given.
nlohmann::json autoStrideJson(const std::optional<StrideChoice>& c) {
  if (!c) return nullptr;
  return {{"per_frame", toJson(c->per_frame)}, {"between_used_frames", toJson(c->spacing)}};
}

/// What every build decides before it reads a frame: settings, protocol, vocabularies.
struct BuildPlan {
  Settings s;
  EvalProtocol protocol;
  ProtocolRules rules;
  VocabularyTable labels, semantic;
  bool own_semantic = false;
  std::optional<StrideChoice> auto_stride;  ///< how an automatic stride was chosen
};

BuildPlan planBuild(const BuildRequest& r) {
  BuildPlan p{loadSettings(r), {}, {}, {}, {}, false, {}};
  p.protocol = evalProtocolFromName(p.s.build.protocol);
  p.rules = protocolRules(p.protocol);
  p.labels = loadVocabulary(p.s.build.vocabulary);
  p.own_semantic = p.s.build.semantic_vocabulary != p.s.build.vocabulary;
  p.semantic = p.own_semantic ? loadVocabulary(p.s.build.semantic_vocabulary) : p.labels;
  return p;
}

/// Where the inputs came from, for the metadata, the report and the summary.
struct Provenance {
  std::string dataset;            ///< the folder (absolute) or the arrays' name
  std::string dataset_path;       ///< as given, for the report
  std::string perception_label;   ///< the summary's
  std::string perception_report;  ///< the report's
  fs::path label_errors_at;       ///< what a feature error names
  bool from_clip = false;
};

/// The stages from the scene cloud on: lift + merge, IFA, labels, graph, and the report.
SceneBuild runStages(SceneBuild b, const BuildPlan& plan, const BuildRequest& r, const Dataset& dataset,
                     const PointCloud& scene, PerceptionSource& perception, ChosenEncoder chosen,
                     const Provenance& from, StageClock& clock, Progress& progress) {
  const Settings& s = plan.s;
  const TextEncoder& encoder = *chosen.encoder;
  DatasetFrames frames(dataset);
  MappingReport mapping_report;
  MergedScan merged = clock.run("lift_merge", [&] {
    return mergeScan(frames, scene, perception, s.mapping, &progress, &mapping_report);
  });
  b.vertex_visibility = std::move(merged.visible_count);  // IFA reads none
  // The paper protocol scores class-agnostic AP on the merged instances, before IFA.
  if (plan.rules.agnostic_before_ifa)
    for (const Instance& inst : merged.instances) b.agnostic_instances.push_back(inst.vertices);
  b.map = clock.run("ifa", [&] {
    return aggregateInstances(std::move(merged), frames, scene, perception, s.mapping, &progress,
                              &mapping_report);
  });
  clock.run("labels", [&] {
    labelScene(b, s, plan.rules, plan.labels, plan.semantic, plan.own_semantic, encoder,
               from.label_errors_at, from.from_clip);
  });

  b.graph = clock.run("graph", [&] { return buildGraph(b.map, scene, dataset, s); });
  b.scene_name = sceneNameOf(from.dataset);
  b.graph.metadata = nlohmann::json{{"scene", b.scene_name},
                                    {"dataset", from.dataset},
                                    {"text_encoder", encoder.name()},
                                    {"text_dim", encoder.dim()},
                                    {"vocabulary", plan.labels.source},
                                    {"graph_config", toJson(s.graph)}}
                         .dump();
  b.paint_in_map_order = plan.rules.paint_in_map_order;
  b.agnostic_before_ifa = plan.rules.agnostic_before_ifa;
  b.perception_label = from.perception_label;
  b.encoder_reason = chosen.reason;

  nlohmann::json counts{{"segments", mapping_report.lift.segments},
                        {"instances", b.map.instances.size()},
                        {"heavy_merge_boundaries", mapping_report.heavy_merges.size()},
                        {"loop_merges", loopMerges(mapping_report)},
                        {"graph_nodes", b.graph.nodes.size()},
                        {"graph_edges", b.graph.edges.size()}};
  counts.update(layerCounts(b.graph));
  const OgxStorage storage = ogxStorage(b.graph);
  b.report = {
      {"scene", b.scene_name},
      {"dataset", {{"path", from.dataset_path},
                   {"format", dataset.format()},
                   {"frames", dataset.frameCount()},
                   {"stride", s.build.stride},
                   {"stride_auto", autoStrideJson(plan.auto_stride)},
                   {"vertices", scene.size()},
                   {"scene_cloud", dataset.hasSceneCloud() ? "given" : "fused from depth"}}},
      {"perception", from.perception_report},
      {"text_encoder", {{"name", encoder.name()}, {"dim", encoder.dim()}}},
      {"vocabulary", {{"source", plan.labels.source}, {"classes", plan.labels.names.size()}}},
      {"semantic_vocabulary", {{"source", plan.semantic.source}, {"classes", plan.semantic.names.size()}}},
      {"protocol", evalProtocolName(plan.protocol)},
      {"stages", clock.json()},
      {"per_stage_peaks", clock.perStagePeaks()},
      {"mapping", mapping_report.toJson()},
      {"counts", counts},
      {"storage_bytes", {{"ogx", storage.total()}, {"octrees", storage.octrees}}},
      {"config", {{"build", toJson(s.build)},
                  {"mapping", toJson(s.mapping)},
                  {"graph", toJson(s.graph)},
                  {"floor_layer", toJson(s.floor_layer)},
                  {"volume_layer", toJson(s.volume_layer)},
                  {"segmenter",
                   r.perception == "builtin" ? toJson(s.segmenter) : nlohmann::json()}}}};
  b.text_encoder = std::move(chosen.encoder);
  b.scene = scene;
  return b;
}

}  // namespace

SceneBuild buildScene(const BuildRequest& r) {
  SceneBuild b;
  b.started = std::chrono::steady_clock::now();
  BuildPlan plan = planBuild(r);
  const Settings& s = plan.s;
  const bool live_segmenter = isSegmenterSpec(r.perception);
  Models models = loadModels(r, s, live_segmenter);
  StageClock clock;
  Progress progress(Progress::Options{.quiet = r.quiet, .callback = r.progress});

  // Dataset (its stride from the camera path when asked) and scene cloud.
  DatasetOptions dataset_options;
  dataset_options.stride = s.build.stride == kAutoStride ? 1 : s.build.stride;
  dataset_options.width = s.build.width;
  dataset_options.height = s.build.height;
  std::unique_ptr<Dataset> dataset = clock.run("open", [&] {
    std::unique_ptr<Dataset> d = openDataset(r.dataset, dataset_options);
    if (s.build.stride != kAutoStride) return d;
    plan.auto_stride = chooseFrameStride(*d);
    plan.s.build.stride = plan.auto_stride->stride;
    if (plan.s.build.stride == 1) return d;
    dataset_options.stride = plan.s.build.stride;
    return openDataset(r.dataset, dataset_options);
  });
  if (dataset->frameCount() == 0) throw InputError(r.dataset, "the dataset has no frames");
  const PointCloud& scene = clock.run("scene_cloud", [&]() -> const PointCloud& {
    return dataset->sceneCloud(&progress);
  });
  if (scene.size() == 0) throw InputError(r.dataset, "the scene cloud is empty");

  // Perception and text encoder.
  const PerceptionChoice choice = findPerception(r, live_segmenter);
  ChosenEncoder chosen = chooseEncoder(r, s, models, choice.oracle_info, choice.dir);
  std::unique_ptr<PerceptionSource> perception = makePerception(r, choice, models, *chosen.encoder);
  const bool live = choice.live_source || choice.live_segmenter;
  Provenance from;
  from.dataset = fs::absolute(r.dataset).lexically_normal().string();
  from.dataset_path = r.dataset.string();
  from.perception_label = live ? perception->name() + " (live)" : choice.dir.string();
  from.perception_report = live ? perception->name() + " (live, re-extracts features)" : perception->name();
  from.label_errors_at = live_segmenter ? fs::path(perception->name()) : choice.dir;
  from.from_clip = !r.clip.empty();
  return runStages(std::move(b), plan, r, *dataset, scene, *perception, std::move(chosen), from, clock,
                   progress);
}

SceneBuild buildScene(const Dataset& dataset, PerceptionSource& perception, const BuildRequest& r) {
  SceneBuild b;
  b.started = std::chrono::steady_clock::now();
  BuildPlan plan = planBuild(r);
  if (plan.s.build.stride == kAutoStride) plan.s.build.stride = 1;  // the frames as given
  Models models = loadModels(r, plan.s, false);
  StageClock clock;
  Progress progress(Progress::Options{.quiet = r.quiet, .callback = r.progress});
  const std::string name = dataset.path().string();
  if (dataset.frameCount() == 0) throw InputError(name, "the dataset has no frames");
  const PointCloud& scene = clock.run("scene_cloud", [&]() -> const PointCloud& {
    return dataset.sceneCloud(&progress);
  });
  if (scene.size() == 0) throw InputError(name, "the scene cloud is empty");
  ChosenEncoder chosen = chooseEncoder(r, plan.s, models, nlohmann::json(), {});
  Provenance from;
  from.dataset = name;
  from.dataset_path = name;
  from.perception_label = from.perception_report = perception.name();
  from.label_errors_at = perception.name();
  from.from_clip = !r.clip.empty();
  return runStages(std::move(b), plan, r, dataset, scene, perception, std::move(chosen), from, clock,
                   progress);
}

nlohmann::json writeSceneOutputs(const SceneBuild& b, const fs::path& out_dir) {
  if (out_dir.empty()) throw InputError("build needs --out");
  const std::size_t n = b.scene.size();
  if (b.instance_classes.size() != b.map.instances.size() ||
      b.semantic_classes.size() != b.map.instances.size() || b.vertex_visibility.size() != n)
    throw InputError(out_dir, "the build's per-instance or per-vertex arrays do not fit its map");
  AtomicDirectory out(out_dir);
  nlohmann::json report = b.report;
  const auto t0 = std::chrono::steady_clock::now();
  resetPeakResident();
  saveInstanceMap(b.map, out.path() / "instances.npz");
  const VertexLabels labels = vertexLabels(b);  // painted once, for both arrays
  const std::vector<std::int32_t>& vertex_class = labels.classes;
  const std::vector<std::int32_t>& vertex_instance = labels.instances;
  writeNpy(out.path() / "vertex_labels.npy",
           NpyArray::from<std::int32_t>(vertex_class, {vertex_class.size()}));
  writeNpy(out.path() / "vertex_instances.npy",
           NpyArray::from<std::int32_t>(vertex_instance, {vertex_instance.size()}));
  writeNpy(out.path() / "vertex_visibility.npy",
           NpyArray::from<std::uint32_t>(b.vertex_visibility, {b.vertex_visibility.size()}));

  PlyMesh mesh;
  mesh.cloud.positions = b.scene.positions;
  mesh.cloud.colors.resize(n, Rgb8{80, 80, 80});
  for (std::size_t v = 0; v < n; ++v)
    if (vertex_instance[v] > 0) mesh.cloud.colors[v] = nodeColour(static_cast<std::size_t>(vertex_instance[v] - 1));
  mesh.vertex_labels["instance"].assign(vertex_instance.begin(), vertex_instance.end());
  mesh.vertex_labels["label"].assign(vertex_class.begin(), vertex_class.end());
  writePly(out.path() / "instances.ply", mesh);

  std::vector<InstancePrediction> predictions;
  for (std::size_t i = 0; i < b.map.instances.size(); ++i)
    predictions.push_back({b.map.instances[i].vertices, b.instance_classes[i], b.instance_confidences[i]});
  writeInstancePredictions(out.path() / "pred", b.scene_name, predictions, n);
  if (b.agnostic_before_ifa) {
    predictions.clear();
    for (const VertexSet& vertices : b.agnostic_instances) predictions.push_back({vertices, 0, 1.0});
  }
  writeInstancePredictions(out.path() / "pred_agnostic", b.scene_name, predictions, n);
  saveOgx(b.graph, out.path() / "scene.ogx");

  report["stages"].push_back({{"stage", "write"},
                              {"seconds", since(t0)},
                              {"peak_rss_bytes", peakResidentBytes()},
                              {"rss_bytes_after", residentBytes()}});
  // The build's peak: the largest stage window (each stage starts a new one where it can).
  std::size_t peak = 0;
  for (const auto& st : report["stages"]) peak = std::max(peak, st["peak_rss_bytes"].get<std::size_t>());
  report["peak_rss_bytes"] = peak;
  report["outputs"] = {"instances.npz", "vertex_labels.npy", "vertex_instances.npy",
                       "vertex_visibility.npy", "instances.ply",
                       "pred/" + b.scene_name + ".txt", "pred_agnostic/" + b.scene_name + ".txt",
                       "scene.ogx", "report.json"};
  report["seconds_total"] = since(b.started);
  writeFileAtomic(out.path() / "report.json", [&](std::ostream& o) { o << report.dump(2) << "\n"; });
  out.commit();
  return report;
}

namespace {
/// ", auto: consecutive frames 9.0 cm and 6.6° apart" for an automatic stride.
std::string autoStrideText(const nlohmann::json& dataset) {
  const auto it = dataset.find("stride_auto");
  if (it == dataset.end() || it->is_null()) return "";
  const nlohmann::json& f = (*it)["per_frame"];
  if (f["pairs"].get<std::size_t>() == 0) return ", auto: no camera motion to measure";
  return fmt::format(", auto: consecutive frames {:.1f} cm and {:.1f}° apart",
                     100.0 * f["translation_m"].get<double>(), f["rotation_deg"].get<double>());
}
}  // namespace

int parseStride(const std::string& text, const std::string& where) {
  if (text == "auto") return kAutoStride;
  std::size_t used = 0;
  int n = 0;
  try {
    n = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || n < 1)
    throw InputError(where, "stride must be a positive integer or \"auto\" (got '" + text + "')");
  return n;
}

std::string describeSceneBuild(const SceneBuild& b, const nlohmann::json& report,
                               const fs::path& out) {
  std::string stages;
  for (const auto& st : report["stages"])
    stages += fmt::format("  {:<12} {:7.2f} s  peak {:6.0f} MB\n", st["stage"].get<std::string>(),
                          st["seconds"].get<double>(),
                          st["peak_rss_bytes"].get<double>() / (1024.0 * 1024.0));
  const nlohmann::json& d = report["dataset"];
  const nlohmann::json& c = report["counts"];
  return fmt::format(
      "{}: {} frames (stride {}{}), {} vertices, perception {}\n"
      "{} segments → {} instances ({} merges in {} heavy-merge boundaries), labelled against {} "
      "({} classes, text encoder {}: {})\n"
      "Octree-Graph: {} nodes, {} edges, {} bytes\n{}"
      "wrote {}: instances.npz, vertex_labels.npy, vertex_instances.npy, vertex_visibility.npy, "
      "instances.ply, pred/, "
      "pred_agnostic/, scene.ogx, report.json ({} protocol)\n",
      b.scene_name, d["frames"].get<std::size_t>(), d["stride"].get<int>(), autoStrideText(d),
      d["vertices"].get<std::size_t>(), b.perception_label, c["segments"].get<std::size_t>(),
      c["instances"].get<std::size_t>(), c["loop_merges"].get<std::size_t>(),
      c["heavy_merge_boundaries"].get<std::size_t>(), report["vocabulary"]["source"].get<std::string>(),
      report["vocabulary"]["classes"].get<std::size_t>(), report["text_encoder"]["name"].get<std::string>(),
      b.encoder_reason, c["graph_nodes"].get<std::size_t>(), c["graph_edges"].get<std::size_t>(),
      report["storage_bytes"]["ogx"].get<std::size_t>(), stages, out.string(),
      report["protocol"].get<std::string>());
}

}  // namespace og
