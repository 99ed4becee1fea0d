// Ground-truth objects for the retrieval benchmark: synthetic scans and ScanNet arrays.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "og/core/error.hpp"
#include "og/graph/octree_graph.hpp"
#include "og/io/ground_truth.hpp"
#include "og/io/npy.hpp"
#include "og/eval/retrieval_benchmark.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {

Eigen::Vector3f vec3(const nlohmann::json& j, const fs::path& file, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    throw InputError(file, where + " must be an array of 3 numbers");
  Eigen::Vector3f v(j[0].get<float>(), j[1].get<float>(), j[2].get<float>());
  if (!v.allFinite()) throw InputError(file, where + " is not finite");
  return v;
}

// id → name from a TSV with a header naming "id" and "name" columns.
std::map<std::uint32_t, std::string> readClassTable(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "cannot open the class table");
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::stringstream ss(s);
    std::string cell;
    while (std::getline(ss, cell, '\t')) {
      while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
      cells.push_back(cell);
    }
    return cells;
  };
  const auto header = split(line);
  const auto col = [&](const char* name) -> std::ptrdiff_t {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : it - header.begin();
  };
  const auto id_col = col("id"), name_col = col("name");
  if (id_col < 0 || name_col < 0) throw InputError(file, "expected a header with 'id' and 'name' columns");
  std::map<std::uint32_t, std::string> out;
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line == "\r") continue;
    const auto cells = split(line);
    if (static_cast<std::ptrdiff_t>(cells.size()) <= std::max(id_col, name_col))
      throw InputError(file, fmt::format("row {} has too few columns", row));
    try {
      out[static_cast<std::uint32_t>(std::stoul(cells[id_col]))] = cells[name_col];
    } catch (const std::exception&) {
      throw InputError(file, fmt::format("row {}: id '{}' is not a number", row, cells[id_col]));
    }
  }
  return out;
}

}  // namespace

GroundTruthScene readObjectsJson(const fs::path& path) {
  const fs::path file = fs::is_directory(path) ? path / "gt" / "objects.json" : path;
  const nlohmann::json j = loadJsonFile(file);
  if (!j.is_object() || !j.contains("objects") || !j["objects"].is_array())
    throw InputError(file, "expected an object with an \"objects\" array");
  GroundTruthScene scene;
  scene.source = file.string();
  scene.name = j.contains("scene") && j["scene"].is_string()
                   ? j["scene"].get<std::string>()
                   : (fs::is_directory(path) ? path.filename().string() : file.stem().string());
  std::map<std::uint32_t, bool> ids;
  for (std::size_t k = 0; k < j["objects"].size(); ++k) {
    const auto& o = j["objects"][k];
    const std::string where = fmt::format("objects[{}]", k);
    if (!o.is_object()) throw InputError(file, where + " is not an object");
    if (!o.contains("id") || !o["id"].is_number_unsigned())
      throw InputError(file, where + ": missing non-negative integer \"id\"");
    if (!o.contains("label") || !o["label"].is_string())
      throw InputError(file, where + ": missing string \"label\"");
    if (!o.contains("bbox_min") || !o.contains("bbox_max"))
      throw InputError(file, where + ": missing \"bbox_min\" / \"bbox_max\"");
    GroundTruthObject obj;
    obj.id = o["id"].get<std::uint32_t>();
    if (!ids.emplace(obj.id, true).second)
      throw InputError(file, fmt::format("{}: id {} appears twice", where, obj.id));
    if (o.contains("vertices") && !o["vertices"].is_number_unsigned())
      throw InputError(file, where + ".vertices must be a non-negative integer");
    // An object the scan holds no point of (a ceiling light no frame looked up at) is not in
    // the scan's annotation, as in ScanNet's: no query names it.
    if (o.contains("vertices") && o["vertices"].get<std::uint64_t>() == 0) {
      ++scene.unobserved;
      continue;
    }
    obj.label = o["label"].get<std::string>();
    const Eigen::Vector3f lo = vec3(o["bbox_min"], file, where + ".bbox_min");
    const Eigen::Vector3f hi = vec3(o["bbox_max"], file, where + ".bbox_max");
    if ((hi.array() < lo.array()).any()) throw InputError(file, where + ": bbox_max < bbox_min");
    obj.bbox = Box3f(lo, hi);
    if (o.contains("supported_by")) {
      if (!o["supported_by"].is_number_unsigned())
        throw InputError(file, where + ".supported_by must be a non-negative integer");
      obj.supported_by = o["supported_by"].get<std::uint32_t>();
      if (obj.supported_by) scene.has_support = true;
    }
    scene.objects.push_back(std::move(obj));
  }
  return scene;
}

std::vector<GroundTruthObject> objectsFromGroundTruth(std::span<const Eigen::Vector3f> positions,
                                                      const GroundTruth& gt) {
  if (gt.instance.size() != positions.size())
    throw InputError(fmt::format("ground truth has {} instance labels for {} vertices",
                                 gt.instance.size(), positions.size()));
  if (!gt.semantic.empty() && gt.semantic.size() != positions.size())
    throw InputError(fmt::format("ground truth has {} class labels for {} vertices",
                                 gt.semantic.size(), positions.size()));
  std::map<std::uint32_t, std::string> names;
  for (const ClassInfo& c : gt.classes) names[c.id] = c.name;
  // Without semantic ids every object is class 0.
  const auto classes = gt.semantic.empty() ? std::map<std::uint32_t, std::uint32_t>{}
                                           : majorityClassPerInstance(gt.instance, gt.semantic);
  std::map<std::uint32_t, GroundTruthObject> objects;
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const std::uint32_t id = gt.instance[v];
    if (id == 0) continue;
    GroundTruthObject& o = objects[id];
    o.id = id;
    if (o.bbox.isEmpty())
      o.bbox = Box3f(positions[v], positions[v]);
    else
      o.bbox.extend(positions[v]);
  }
  std::vector<GroundTruthObject> out;
  for (auto& [id, o] : objects) {
    const auto c = classes.find(id);
    const std::uint32_t cls = c != classes.end() ? c->second : 0;
    const auto it = names.find(cls);
    o.label = it != names.end() ? it->second : fmt::format("class {}", cls);
    out.push_back(std::move(o));
  }
  return out;
}

GroundTruthScene readScanNetArrays(const fs::path& folder, const std::string& scene_name,
                                   const fs::path& classes_tsv) {
  std::string scene = scene_name;
  const std::string suffix = "_ins_label_all.npy";
  if (scene.empty()) {
    std::vector<std::string> found;
    if (fs::is_directory(folder))
      for (const auto& e : fs::directory_iterator(folder)) {
        const std::string f = e.path().filename().string();
        if (f.size() > suffix.size() && f.substr(f.size() - suffix.size()) == suffix)
          found.push_back(f.substr(0, f.size() - suffix.size()));
      }
    std::sort(found.begin(), found.end());
    if (found.size() != 1)
      throw InputError(folder, fmt::format("expected one <scene>{} file, found {}: name the scene",
                                           suffix, found.size()));
    scene = found.front();
  }
  const fs::path vert_file = folder / (scene + "_vert_all.npy");
  const NpyArray verts = readNpy(vert_file);
  if (verts.shape.size() != 2 || verts.shape[1] < 3)
    throw InputError(vert_file, "expected an (N, >=3) array");
  const auto xyz = verts.as<float>();
  const std::size_t n = verts.shape[0], stride = verts.shape[1];
  std::vector<Eigen::Vector3f> positions(n);
  for (std::size_t v = 0; v < n; ++v) {
    positions[v] = Eigen::Vector3f(xyz[v * stride], xyz[v * stride + 1], xyz[v * stride + 2]);
    if (!positions[v].allFinite()) throw InputError(vert_file, fmt::format("vertex {} is not finite", v));
  }
  GroundTruth gt;
  const fs::path ins_file = folder / (scene + suffix);
  const fs::path sem_file = folder / (scene + "_sem_label_all.npy");
  gt.instance = readNpy(ins_file).as<std::uint32_t>();
  gt.semantic = readNpy(sem_file).as<std::uint32_t>();
  if (gt.instance.size() != n) throw InputError(ins_file, fmt::format("{} labels for {} vertices", gt.instance.size(), n));
  if (gt.semantic.size() != n) throw InputError(sem_file, fmt::format("{} labels for {} vertices", gt.semantic.size(), n));
  for (const auto& [id, name] : readClassTable(classes_tsv)) gt.classes.push_back({id, name});
  GroundTruthScene out;
  out.name = scene;
  out.source = folder.string();
  out.objects = objectsFromGroundTruth(positions, gt);
  return out;
}

OctreeGraph groundTruthGraph(const GroundTruthScene& scene, const TextEncoder& encoder,
                             float spacing) {
  if (!(spacing > 0)) throw std::invalid_argument("groundTruthGraph: spacing must be > 0");
  std::map<std::string, std::vector<float>> features;
  std::vector<NodeInput> inputs;
  for (const GroundTruthObject& o : scene.objects) {
    if (o.bbox.isEmpty() || o.label.empty()) continue;
    NodeInput in;
    in.id = o.id;
    in.label = o.label;
    in.confidence = 1;
    in.caption = o.label;
    auto it = features.find(o.label);
    if (it == features.end()) {
      std::vector<float> f(encoder.dim(), 0.0f);
      try {
        const FeatureMatrix m = encoder.encode({o.label});
        f.assign(m.row(0).begin(), m.row(0).end());
      } catch (const InputError&) {
      }
      it = features.emplace(o.label, std::move(f)).first;
    }
    in.visual_feature = it->second;
    in.caption_feature = it->second;
    in.points = boxSurfacePoints(o.bbox, spacing);
    inputs.push_back(std::move(in));
  }
  OctreeGraph graph = buildOctreeGraph(std::move(inputs));
  nlohmann::json meta = nlohmann::json::parse(graph.metadata, nullptr, false);
  if (!meta.is_object()) meta = nlohmann::json::object();
  meta["encoder"] = encoder.name();
  meta["source"] = "ground truth of " + scene.source;
  graph.metadata = meta.dump();
  return graph;
}

GroundTruthScene loadBenchmarkScene(const fs::path& path, const std::string& scene,
                                    const fs::path& classes_tsv) {
  if (fs::is_regular_file(path)) return readObjectsJson(path);
  if (fs::is_regular_file(path / "gt" / "objects.json")) return readObjectsJson(path);
  if (fs::is_directory(path)) {
    fs::path classes = classes_tsv;
    if (classes.empty()) {
      fs::path folder = path;
      if (folder.filename().empty()) folder = folder.parent_path();
      classes = folder.parent_path() / "scannet-meta" / "nyu40_classes.tsv";
    }
    bool arrays = false;
    for (const auto& e : fs::directory_iterator(path)) {
      const std::string f = e.path().filename().string();
      if (f.size() > 18 && f.substr(f.size() - 18) == "_ins_label_all.npy") arrays = true;
    }
    if (arrays) return readScanNetArrays(path, scene, classes);
  }
  throw InputError(path, "no ground truth: expected a scan folder with gt/objects.json, an "
                         "objects.json file or a folder of <scene>_ins_label_all.npy arrays");
}

}  // namespace og
