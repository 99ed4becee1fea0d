#include "build_pipeline.hpp"
#include "scan_output.hpp"

#include <fmt/format.h>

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
#include "og/io/npy.hpp"
#include "og/io/ply.hpp"
#include "og/mapping/instance_map_file.hpp"
#include "og/mapping/labeling.hpp"
#include "og/mapping/mapping.hpp"
#include "og/perception/default_text_encoder.hpp"
#include "og/perception/oracle.hpp"
#include "og/perception/perception_directory.hpp"
#include "og/perception/segmenter_perception.hpp"

namespace fs = std::filesystem;

namespace og::cli {
namespace {

/// The build config file's own keys (mapping and graph sections are read by their stages).
struct BuildSettings {
  int stride = 5;           ///< every stride-th frame (the official value)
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
    configCheck(stride >= 1, "stride must be >= 1");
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
  nlohmann::json j = r.config_file.empty() ? nlohmann::json::object() : loadJsonFile(r.config_file);
  const std::string where = r.config_file.empty() ? std::string("build options") : r.config_file;
  if (!j.is_object()) throw InputError(where, "the build config must be a JSON object");
  nlohmann::json mapping = j.contains("mapping") ? j["mapping"] : nlohmann::json::object();
  nlohmann::json graph = j.contains("graph") ? j["graph"] : nlohmann::json::object();
  nlohmann::json segmenter = j.contains("segmenter") ? j["segmenter"] : nlohmann::json::object();
  nlohmann::json floor_layer =
      j.contains("floor_layer") ? j["floor_layer"] : nlohmann::json::object();
  nlohmann::json volume_layer =
      j.contains("volume_layer") ? j["volume_layer"] : nlohmann::json::object();
  for (const char* section : {"mapping", "graph", "segmenter", "floor_layer", "volume_layer"}) j.erase(section);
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

/// Per-stage wall time and peak resident memory.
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
  double total() const {
    double t = 0;
    for (const auto& s : stages_) t += s["seconds"].get<double>();
    return t;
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

}  // namespace

BuildResult runBuild(const BuildRequest& r) {
  const auto t_start = std::chrono::steady_clock::now();
  const Settings s = loadSettings(r);
  const EvalProtocol protocol = evalProtocolFromName(s.build.protocol);
  const ProtocolRules rules = protocolRules(protocol);
  const VocabularyTable vocabulary_table = loadVocabulary(s.build.vocabulary);
  const bool own_semantic_vocabulary = s.build.semantic_vocabulary != s.build.vocabulary;
  const VocabularyTable semantic_table =
      own_semantic_vocabulary ? loadVocabulary(s.build.semantic_vocabulary) : vocabulary_table;
  if (r.out.empty()) throw InputError("build needs --out");
  const bool live_segmenter = isSegmenterSpec(r.perception);
  if (live_segmenter && r.clip.empty())
    throw InputError("--perception " + r.perception +
                     " needs --clip MODEL_DIR: the masks need CLIP features to be merged and "
                     "labelled (`octree-graph perceive` writes masks without features)");
  if (!r.clip.empty() && !s.build.encoder.empty())
    throw InputError("--clip encodes the vocabulary with the CLIP text tower: drop the encoder "
                     "setting ('" + s.build.encoder + "')");
  if (!live_segmenter && r.perception != "oracle") {  // before the slow steps
    const fs::path dir = r.perception.empty() ? r.dataset / "perception" : fs::path(r.perception);
    if (fs::is_directory(dir)) checkRecordedClip(dir, r.clip);
  }
  // CLIP towers load first: a missing or mismatched model fails before the slow steps.
  ClipRuntimeConfig clip_runtime;
  clip_runtime.threads = r.threads;
  std::unique_ptr<TextEncoder> clip_text;
  std::shared_ptr<const ClipImageEncoder> clip_image;
  if (!r.clip.empty()) loadClipModelInfo(r.clip);  // names a missing folder or clip.json
  if (!r.clip.empty()) clip_text = std::make_unique<TorchScriptTextEncoder>(r.clip, clip_runtime);
  if (live_segmenter) clip_image = std::make_shared<const ClipImageEncoder>(r.clip, clip_runtime);
  std::unique_ptr<Segmenter> segmenter =
      live_segmenter ? makeSegmenter(r.perception, s.segmenter, r.threads) : nullptr;
  StageClock clock;
  Progress progress(Progress::Options{.quiet = r.quiet});

  // Dataset and scene cloud.
  DatasetOptions dataset_options;
  dataset_options.stride = s.build.stride;
  dataset_options.width = s.build.width;
  dataset_options.height = s.build.height;
  std::unique_ptr<Dataset> dataset = clock.run("open", [&] { return openDataset(r.dataset, dataset_options); });
  if (dataset->frameCount() == 0) throw InputError(r.dataset, "the dataset has no frames");
  const PointCloud& scene = clock.run("scene_cloud", [&]() -> const PointCloud& {
    return dataset->sceneCloud(&progress);
  });
  if (scene.size() == 0) throw InputError(r.dataset, "the scene cloud is empty");

  // Perception and text encoder.
  const fs::path default_perception = r.dataset / "perception";
  const bool live_oracle = r.perception == "oracle";
  fs::path perception_dir = live_oracle || r.perception.empty() ? default_perception
                                                                 : fs::path(r.perception);
  if (live_segmenter) perception_dir.clear();
  if (!live_oracle && !live_segmenter && !fs::is_directory(perception_dir))
    throw InputError(perception_dir, r.perception.empty()
                                         ? "no perception folder in the dataset: give --perception "
                                           "DIR (precomputed .npz) or --perception oracle"
                                         : "perception folder not found");
  const nlohmann::json oracle_info = live_segmenter ? nlohmann::json() : oracleInfo(perception_dir);
  std::string encoder_name = s.build.encoder;
  std::unique_ptr<TextEncoder> encoder;
  std::string encoder_reason;  // said in the summary
  if (clip_text) {
    encoder = std::move(clip_text);
    encoder_reason = "the text tower of --clip";
  } else if (encoder_name.empty()) {
    const std::string recorded = recordedEncoder(oracle_info);
    encoder = recorded.empty() ? makeTextEncoder(TextEncoderKind::Auto, r.data_dir)
                               : makeTextEncoderNamed(recorded, r.data_dir);
    encoder_reason = recorded.empty()
                         ? textEncoderReason(TextEncoderKind::Auto, r.data_dir)
                         : "the one the perception was made with (" +
                               (perception_dir / "oracle.json").string() + ")";
  } else {
    encoder = makeTextEncoder(parseTextEncoderKind(encoder_name), r.data_dir);
    encoder_reason = "asked for";
  }
  std::unique_ptr<PerceptionSource> perception;
  if (live_segmenter) {
    perception = std::make_unique<SegmenterPerception>(std::move(segmenter), std::move(clip_image));
  } else if (live_oracle) {
    perception = std::make_unique<OraclePerception>(OraclePerception::fromScan(
        r.dataset, *encoder,
        oracleConfig(r.oracle_config, oracle_info, default_perception / "oracle.json")));
  } else {
    if (!r.oracle_config.empty())
      throw InputError("--oracle-config applies to --perception oracle only");
    perception = std::make_unique<PerceptionDirectory>(perception_dir);
  }

  // Mapping: lifting + CGSM, then IFA, then labels.
  DatasetFrames frames(*dataset);
  std::vector<std::uint32_t> instance_classes;  // class id of each instance prediction
  std::vector<double> instance_confidences;
  std::vector<std::int32_t> semantic_classes;   // class id of each instance in the semantic vocabulary
  MappingReport mapping_report;
  MergedScan merged = clock.run("lift_merge", [&] {
    return mergeScan(frames, scene, *perception, s.mapping, &progress, &mapping_report);
  });
  // The paper protocol scores class-agnostic AP on the merged instances, before IFA.
  std::vector<VertexSet> merged_instances;
  const std::vector<std::uint32_t> visibility = std::move(merged.visible_count);  // IFA reads none
  if (rules.agnostic_before_ifa)
    for (const Instance& inst : merged.instances) merged_instances.push_back(inst.vertices);
  InstanceMap map = clock.run("ifa", [&] {
    return aggregateInstances(std::move(merged), frames, scene, *perception, s.mapping, &progress,
                              &mapping_report);
  });
  clock.run("labels", [&] {
    const fs::path where = live_segmenter ? fs::path(perception->name()) : perception_dir;
    if (!map.instances.empty() && map.instances[0].feature.empty())
      throw InputError(where, "the perception has no features to label instances with (masks "
                              "written by `perceive` without --clip?): add CLIP features");
    if (!map.instances.empty() && map.instances[0].feature.size() != encoder->dim())
      throw InputError(where, fmt::format("the perception's features have dimension {} "
                                          "but the text encoder {} gives {}: pick the "
                                          "encoder that made them ({})",
                                          map.instances[0].feature.size(), encoder->name(),
                                          encoder->dim(), r.clip.empty() ? "--encoder" : "--clip"));
    const Vocabulary vocabulary = Vocabulary::fromEncoder(vocabulary_table.names, *encoder);
    labelInstances(map, vocabulary, s.mapping.labels);
    // Instance predictions: classes from the instance-evaluation IFA feature (paper) or the map's.
    const LabelFeature instance_feature =
        rules.instance_temperature ? LabelFeature::Instance : LabelFeature::Map;
    for (const MapInstance& inst : map.instances) {
      const LabelChoice c = chooseLabel(inst, vocabulary, s.mapping.labels, instance_feature);
      instance_classes.push_back(vocabulary_table.ids[static_cast<std::size_t>(c.label)]);
      instance_confidences.push_back(rules.unit_confidence ? 1.0 : c.confidence);
    }
    // Per-vertex labels: in the semantic vocabulary, from the map's feature.
    const Vocabulary semantic_vocabulary =
        own_semantic_vocabulary ? Vocabulary::fromEncoder(semantic_table.names, *encoder) : Vocabulary{};
    for (const MapInstance& inst : map.instances) {
      const int label = own_semantic_vocabulary
                            ? chooseLabel(inst, semantic_vocabulary, s.mapping.labels).label
                            : inst.label;
      semantic_classes.push_back(
          label >= 0 ? static_cast<std::int32_t>(semantic_table.ids[static_cast<std::size_t>(label)]) : 0);
    }
  });

  // The Octree-Graph.
  OctreeGraph graph = clock.run("graph", [&] {
    OctreeGraph g = buildOctreeGraph(map, scene, s.graph);
    // What the scan saw of its floor, for ground planning whatever the merge made of it.
    if (s.floor_layer.enabled) {
      std::vector<Eigen::Vector3d> cameras;
      for (std::size_t i = 0; i < dataset->frameCount(); ++i) {
        const Eigen::Vector3d c = dataset->pose(i).translation();
        if (c.allFinite()) cameras.push_back(c);
      }
      g.floor_layer = buildFloorLayer(scene.positions, cameras, s.floor_layer);
    }
    // … and where it saw surfaces and, along its depth rays, free space, for flying agents.
    if (s.volume_layer.enabled) {
      VolumeLayer v = buildVolumeLayer(scene.positions, s.volume_layer);
      for (std::size_t i = 0; s.volume_layer.carve && i < dataset->frameCount();
           i += static_cast<std::size_t>(s.volume_layer.frame_step)) {
        const Frame f = dataset->frame(i, FrameParts::depthOnly());
        const Intrinsics K = f.K.width == f.depth.width() ? f.K : f.K.scaledTo(f.depth.width(), f.depth.height());
        carveVolumeLayer(v, f.depth, K, f.pose, s.volume_layer.pixel_step, s.volume_layer.max_range);
      }
      g.volume_layer = std::move(v);
    }
    return g;
  });
  const std::string scene_name = sceneNameOf(fs::absolute(r.dataset));
  graph.metadata = nlohmann::json{{"scene", scene_name},
                                  {"dataset", fs::absolute(r.dataset).lexically_normal().string()},
                                  {"text_encoder", encoder->name()},
                                  {"text_dim", encoder->dim()},
                                  {"vocabulary", vocabulary_table.source},
                                  {"graph_config", toJson(s.graph)}}
                       .dump();

  // Outputs, all inside one folder that appears whole.
  AtomicDirectory out(r.out);
  const PaintOrder paint_order =
      rules.paint_in_map_order ? PaintOrder::MapOrder : PaintOrder::LargestFirst;
  const std::vector<std::int32_t> painted_instances = paintInstances(map, paint_order);
  clock.run("write", [&] {
    saveInstanceMap(map, out.path() / "instances.npz");
    // Labels follow the painted instances (painted once, for both arrays).
    std::vector<std::int32_t> vertex_class(painted_instances.size(), 0);
    std::vector<std::int32_t> vertex_instance(painted_instances.size(), 0);
    for (std::size_t v = 0; v < painted_instances.size(); ++v) {
      vertex_instance[v] = painted_instances[v] + 1;
      if (painted_instances[v] >= 0)
        vertex_class[v] = semantic_classes[static_cast<std::size_t>(painted_instances[v])];
    }
    writeNpy(out.path() / "vertex_labels.npy",
             NpyArray::from<std::int32_t>(vertex_class, {vertex_class.size()}));
    writeNpy(out.path() / "vertex_instances.npy",
             NpyArray::from<std::int32_t>(vertex_instance, {vertex_instance.size()}));
    writeNpy(out.path() / "vertex_visibility.npy",
             NpyArray::from<std::uint32_t>(visibility, {visibility.size()}));

    PlyMesh mesh;
    mesh.cloud.positions = scene.positions;
    mesh.cloud.colors.resize(scene.size(), Rgb8{80, 80, 80});
    for (std::size_t v = 0; v < painted_instances.size(); ++v)
      if (painted_instances[v] >= 0)
        mesh.cloud.colors[v] = nodeColour(static_cast<std::size_t>(painted_instances[v]));
    mesh.vertex_labels["instance"].assign(vertex_instance.begin(), vertex_instance.end());
    mesh.vertex_labels["label"].assign(vertex_class.begin(), vertex_class.end());
    writePly(out.path() / "instances.ply", mesh);

    std::vector<InstancePrediction> predictions;
    for (std::size_t i = 0; i < map.instances.size(); ++i)
      predictions.push_back({map.instances[i].vertices, instance_classes[i], instance_confidences[i]});
    writeInstancePredictions(out.path() / "pred", scene_name, predictions, scene.size());
    if (rules.agnostic_before_ifa) {
      predictions.clear();
      for (VertexSet& vertices : merged_instances) predictions.push_back({std::move(vertices), 0, 1.0});
    }
    writeInstancePredictions(out.path() / "pred_agnostic", scene_name, predictions, scene.size());
    saveOgx(graph, out.path() / "scene.ogx");
  });

  const OgxStorage storage = ogxStorage(graph);
  std::size_t merges = 0;
  for (const auto& h : mapping_report.heavy_merges)
    for (const MergeLoopReport* loop : {&h.loop_centred, &h.loop_rest, &h.loop_all})
      for (std::size_t m : loop->merged) merges += m;
  nlohmann::json report{
      {"scene", scene_name},
      {"dataset", {{"path", r.dataset.string()},
                   {"format", dataset->format()},
                   {"frames", dataset->frameCount()},
                   {"stride", s.build.stride},
                   {"vertices", scene.size()},
                   {"scene_cloud", dataset->hasSceneCloud() ? "given" : "fused from depth"}}},
      {"perception", live_oracle      ? "oracle (live, re-extracts features)"
                     : live_segmenter ? perception->name() + " (live, re-extracts features)"
                                      : perception->name()},
      {"text_encoder", {{"name", encoder->name()}, {"dim", encoder->dim()}}},
      {"vocabulary", {{"source", vocabulary_table.source}, {"classes", vocabulary_table.names.size()}}},
      {"semantic_vocabulary",
       {{"source", semantic_table.source}, {"classes", semantic_table.names.size()}}},
      {"protocol", evalProtocolName(protocol)},
      {"stages", clock.json()},
      {"per_stage_peaks", clock.perStagePeaks()},
      {"peak_rss_bytes", peakResidentBytes()},
      {"mapping", mapping_report.toJson()},
      {"counts", {{"segments", mapping_report.lift.segments},
                  {"instances", map.instances.size()},
                  {"heavy_merge_boundaries", mapping_report.heavy_merges.size()},
                  {"loop_merges", merges},
                  {"graph_nodes", graph.nodes.size()},
                  {"floor_layer_cells",
                   graph.floor_layer
                       ? nlohmann::json{{"observed", graph.floor_layer->count(FloorCell::Observed)},
                                        {"traversed", graph.floor_layer->count(FloorCell::Traversed)},
                                        {"unknown", graph.floor_layer->count(FloorCell::Unknown)}}
                       : nlohmann::json()},
                  {"volume_layer_voxels",
                   graph.volume_layer ? nlohmann::json{{"occupied", graph.volume_layer->count()},
                                                       {"observed_free", graph.volume_layer->freeCount()}}
                                      : nlohmann::json()},
                  {"graph_edges", graph.edges.size()}}},
      {"storage_bytes", {{"ogx", storage.total()}, {"octrees", storage.octrees}}},
      {"config", {{"build", toJson(s.build)},
                  {"mapping", toJson(s.mapping)},
                  {"graph", toJson(s.graph)},
                  {"floor_layer", toJson(s.floor_layer)},
                  {"volume_layer", toJson(s.volume_layer)},
                  {"segmenter",
                   r.perception == "builtin" ? toJson(s.segmenter) : nlohmann::json()}}},
      {"outputs", {"instances.npz", "vertex_labels.npy", "vertex_instances.npy",
                   "vertex_visibility.npy", "instances.ply",
                   "pred/" + scene_name + ".txt", "pred_agnostic/" + scene_name + ".txt",
                   "scene.ogx", "report.json"}}};
  report["seconds_total"] = since(t_start);
  writeFileAtomic(out.path() / "report.json",
                  [&](std::ostream& o) { o << report.dump(2) << "\n"; });
  out.commit();

  BuildResult result;
  result.report = report;
  std::string stages;
  for (const auto& st : report["stages"])
    stages += fmt::format("  {:<12} {:7.2f} s  peak {:6.0f} MB\n", st["stage"].get<std::string>(),
                          st["seconds"].get<double>(),
                          st["peak_rss_bytes"].get<double>() / (1024.0 * 1024.0));
  result.summary = fmt::format(
      "{}: {} frames (stride {}), {} vertices, perception {}\n"
      "{} segments → {} instances ({} merges in {} heavy-merge boundaries), labelled against {} "
      "({} classes, text encoder {}: {})\n"
      "Octree-Graph: {} nodes, {} edges, {} bytes\n{}"
      "wrote {}: instances.npz, vertex_labels.npy, vertex_instances.npy, vertex_visibility.npy, "
      "instances.ply, pred/, "
      "pred_agnostic/, scene.ogx, report.json ({} protocol)\n",
      scene_name, dataset->frameCount(), s.build.stride, scene.size(),
      live_oracle      ? std::string("oracle (live)")
      : live_segmenter ? perception->name() + " (live)"
                       : perception_dir.string(),
      mapping_report.lift.segments,
      map.instances.size(), merges, mapping_report.heavy_merges.size(), vocabulary_table.source,
      vocabulary_table.names.size(), encoder->name(), encoder_reason, graph.nodes.size(), graph.edges.size(),
      storage.total(), stages, r.out.string(), evalProtocolName(protocol));
  return result;
}

}  // namespace og::cli
