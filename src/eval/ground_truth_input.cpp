#include "og/eval/ground_truth_input.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "og/core/error.hpp"
#include "og/io/file_bytes.hpp"
#include "og/io/npy.hpp"
#include "og/io/ply.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {

const char* const kInstanceSuffix = "_ins_label_all.npy";
const char* const kSemanticSuffix = "_sem_label_all.npy";
const char* const kVertexSuffix = "_vert_all.npy";

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string lowerExtension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool isIntegerType(DType t) {
  switch (t) {
    case DType::Bool:
    case DType::Int8:
    case DType::UInt8:
    case DType::Int16:
    case DType::UInt16:
    case DType::Int32:
    case DType::UInt32:
    case DType::Int64:
    case DType::UInt64:
      return true;
    default:
      return false;
  }
}

}  // namespace

std::vector<std::int64_t> readIntegerLines(const fs::path& file) {
  const std::string text = readTextFile(file);
  std::vector<std::int64_t> values;
  std::size_t line = 0;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    const char* eol = std::find(p, end, '\n');
    ++line;
    const char* a = p;
    const char* b = eol;
    while (a < b && (*a == ' ' || *a == '\t')) ++a;
    while (b > a && (b[-1] == ' ' || b[-1] == '\t' || b[-1] == '\r')) --b;
    if (a != b) {
      std::int64_t v = 0;
      auto [ptr, ec] = std::from_chars(a, b, v);
      if (ec != std::errc() || ptr != b)
        throw InputError(file, "line " + std::to_string(line) + ": not an integer");
      values.push_back(v);
    } else if (eol != end) {
      throw InputError(file, "line " + std::to_string(line) + " is empty");
    }
    p = eol == end ? end : eol + 1;
  }
  return values;
}

namespace {

std::vector<std::uint32_t> toIds(const std::vector<std::int64_t>& values, const fs::path& file) {
  std::vector<std::uint32_t> ids(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] > static_cast<std::int64_t>(UINT32_MAX))
      throw InputError(file, "id " + std::to_string(values[i]) + " is too large");
    ids[i] = values[i] < 0 ? 0u : static_cast<std::uint32_t>(values[i]);
  }
  return ids;
}

void checkSameLength(const SceneGroundTruth& gt) {
  const std::size_t n = gt.vertexCount();
  const auto check = [&](std::size_t size, const char* what) {
    if (size != 0 && size != n)
      throw InputError(gt.source, std::string(what) + " has " + std::to_string(size) +
                                      " vertices but the ground truth has " + std::to_string(n));
  };
  check(gt.positions.size(), "positions");
  check(gt.instance.size(), "instance ids");
  check(gt.semantic.size(), "semantic ids");
}

std::string pickScene(const fs::path& folder, const std::string& scene) {
  const auto scenes = groundTruthScenes(folder);
  if (!scene.empty()) {
    if (std::find(scenes.begin(), scenes.end(), scene) == scenes.end())
      throw InputError(folder, "no ground truth for scene '" + scene + "' (expected " + scene +
                                   kInstanceSuffix + ", " + scene + kSemanticSuffix + " or " +
                                   scene + ".txt)");
    return scene;
  }
  if (scenes.size() != 1)
    throw InputError(folder, std::to_string(scenes.size()) +
                                 " scenes in the ground-truth folder; name one with --scene");
  return scenes.front();
}

SceneGroundTruth fromBenchmarkFile(const fs::path& file, const std::string& scene) {
  SceneGroundTruth gt;
  gt.scene = scene;
  gt.source = file.string();
  const auto values = readIntegerLines(file);
  gt.instance = toIds(values, file);
  gt.semantic.resize(gt.instance.size());
  for (std::size_t i = 0; i < gt.instance.size(); ++i) gt.semantic[i] = gt.instance[i] / 1000u;
  return gt;
}

}  // namespace

std::vector<std::uint32_t> readPerVertexIds(const fs::path& file) { return toIds(readPerVertexValues(file), file); }

std::size_t SceneGroundTruth::vertexCount() const {
  if (!instance.empty()) return instance.size();
  if (!semantic.empty()) return semantic.size();
  return positions.size();
}

std::vector<std::int64_t> readPerVertexValues(const fs::path& file) {
  const std::string ext = lowerExtension(file);
  if (ext == ".txt") return readIntegerLines(file);
  if (ext != ".npy")
    throw InputError(file, "per-vertex values must be a .npy or .txt file");
  const NpyArray a = readNpy(file);
  if (a.dtype == DType::Unicode) throw InputError(file, "expected integers, found strings");
  if (!(a.shape.size() == 1 || (a.shape.size() == 2 && a.shape[1] == 1)))
    throw InputError(file, "expected a 1-d array (one value per vertex)");
  if (isIntegerType(a.dtype)) return a.as<std::int64_t>();
  const auto d = a.as<double>();
  std::vector<std::int64_t> values(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!std::isfinite(d[i]) || d[i] != std::floor(d[i]))
      throw InputError(file, "value " + std::to_string(i) + " is not an integer");
    values[i] = static_cast<std::int64_t>(d[i]);
  }
  return values;
}

std::vector<Eigen::Vector3f> readVertexPositions(const fs::path& file) {
  const std::string ext = lowerExtension(file);
  std::vector<Eigen::Vector3f> positions;
  if (ext == ".ply") {
    positions = readPly(file).cloud.positions;
  } else if (ext == ".npy") {
    const NpyArray a = readNpy(file);
    if (a.dtype == DType::Unicode || a.shape.size() != 2 || a.shape[1] < 3)
      throw InputError(file, "expected an (N, ≥3) array of coordinates");
    const auto d = a.as<double>();
    const std::size_t cols = a.shape[1];
    positions.resize(a.shape[0]);
    for (std::size_t i = 0; i < a.shape[0]; ++i)
      positions[i] = Eigen::Vector3f(static_cast<float>(d[i * cols]),
                                     static_cast<float>(d[i * cols + 1]),
                                     static_cast<float>(d[i * cols + 2]));
  } else {
    throw InputError(file, "positions must be a .npy or .ply file");
  }
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (!positions[i].allFinite())
      throw InputError(file, "vertex " + std::to_string(i) + " is not finite");
  return positions;
}

std::vector<std::string> groundTruthScenes(const fs::path& folder) {
  std::set<std::string> scenes;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string f = entry.path().filename().string();
    for (const char* suffix : {kInstanceSuffix, kSemanticSuffix})
      if (endsWith(f, suffix)) scenes.insert(f.substr(0, f.size() - std::string(suffix).size()));
  }
  if (scenes.empty()) {
    for (const auto& entry : fs::directory_iterator(folder, ec))
      if (entry.is_regular_file() && entry.path().extension() == ".txt")
        scenes.insert(entry.path().stem().string());
  }
  return {scenes.begin(), scenes.end()};
}

SceneGroundTruth loadSceneGroundTruth(const fs::path& path, const std::string& scene) {
  if (!fs::exists(path)) throw InputError(path, "ground truth not found");
  if (fs::is_regular_file(path)) {
    if (lowerExtension(path) != ".txt")
      throw InputError(path, "a ground-truth file must be a benchmark <scene>.txt; give .npy "
                             "arrays with --gt-instance / --gt-semantic");
    return fromBenchmarkFile(path, scene.empty() ? path.stem().string() : scene);
  }

  // A folder of ScanNet-style arrays.
  bool has_arrays = false;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(path, ec)) {
    const std::string f = entry.path().filename().string();
    if (endsWith(f, kInstanceSuffix) || endsWith(f, kSemanticSuffix)) has_arrays = true;
  }
  if (has_arrays) {
    SceneGroundTruth gt;
    gt.scene = pickScene(path, scene);
    gt.source = (path / gt.scene).string() + "_*_all.npy";
    const fs::path ins = path / (gt.scene + kInstanceSuffix);
    const fs::path sem = path / (gt.scene + kSemanticSuffix);
    const fs::path vert = path / (gt.scene + kVertexSuffix);
    if (fs::exists(ins)) gt.instance = toIds(readPerVertexValues(ins), ins);
    if (fs::exists(sem)) gt.semantic = toIds(readPerVertexValues(sem), sem);
    if (fs::exists(vert)) gt.positions = readVertexPositions(vert);
    checkSameLength(gt);
    return gt;
  }

  // A dataset folder.
  if (!detectDatasetFormat(path).empty()) {
    const auto dataset = openDataset(path);
    SceneGroundTruth gt;
    gt.scene = fs::path(dataset->path()).filename().string();
    if (gt.scene.empty()) gt.scene = fs::absolute(path).lexically_normal().filename().string();
    gt.source = path.string();
    auto truth = dataset->groundTruth();
    if (!truth)
      throw InputError(path, "the " + dataset->format() + " dataset has no ground truth");
    if (!dataset->hasSceneCloud())
      throw InputError(path, "the dataset has no scene cloud the ground truth refers to");
    gt.positions = dataset->sceneCloud().positions;
    gt.instance = std::move(truth->instance);
    gt.semantic = std::move(truth->semantic);
    gt.classes = std::move(truth->classes);
    gt.nyu40 = std::move(truth->nyu40);
    checkSameLength(gt);
    return gt;
  }

  // A folder of benchmark files.
  const auto scenes = groundTruthScenes(path);
  if (!scenes.empty()) {
    const std::string s = pickScene(path, scene);
    return fromBenchmarkFile(path / (s + ".txt"), s);
  }
  throw InputError(path, "no ground truth found: expected <scene>_ins_label_all.npy / "
                         "<scene>_sem_label_all.npy arrays, benchmark <scene>.txt files, or a "
                         "dataset folder with ground truth");
}

}  // namespace og
