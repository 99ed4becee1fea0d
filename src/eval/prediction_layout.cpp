#include "og/eval/prediction_layout.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <ostream>
#include <sstream>

#include "og/core/error.hpp"
#include "og/eval/ground_truth_input.hpp"
#include "og/io/atomic_output.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {

std::string readText(const fs::path& file, const std::string& what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file, fs::exists(file) ? "cannot open " + what : what + " not found");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

// A mask file: one integer per line; non-zero = member.
VertexSet readMask(const fs::path& file, std::size_t expected, std::size_t& count) {
  if (!fs::exists(file)) throw InputError(file, "mask file not found");
  const std::vector<std::int64_t> values = readIntegerLines(file);
  count = values.size();
  std::vector<VertexId> ids;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (values[i] != 0) ids.push_back(static_cast<VertexId>(i));
  if (expected != 0 && count != expected)
    throw InputError(file, "mask has " + std::to_string(count) + " lines but the scene has " +
                               std::to_string(expected) + " vertices");
  return VertexSet::fromSorted(std::move(ids));
}

bool insideFolder(const fs::path& file, const fs::path& folder) {
  const fs::path f = fs::weakly_canonical(file), d = fs::weakly_canonical(folder);
  auto fi = f.begin();
  for (auto di = d.begin(); di != d.end(); ++di, ++fi) {
    if (di->empty()) continue;  // trailing separator
    if (fi == f.end() || *fi != *di) return false;
  }
  return true;
}

}  // namespace

void writeInstancePredictions(const fs::path& dir, const std::string& scene,
                              std::span<const InstancePrediction> predictions,
                              std::size_t vertex_count) {
  if (scene.empty() || scene.find_first_of("/ \t\n") != std::string::npos)
    throw InputError(dir, "bad scene name '" + scene + "' (no spaces or slashes)");
  for (std::size_t k = 0; k < predictions.size(); ++k) {
    const auto& v = predictions[k].vertices;
    if (!v.empty() && v[v.size() - 1] >= vertex_count)
      throw InputError(dir, "prediction " + std::to_string(k) + " has vertex " +
                                std::to_string(v[v.size() - 1]) + " but the scene has " +
                                std::to_string(vertex_count) + " vertices");
    if (!std::isfinite(predictions[k].confidence))
      throw InputError(dir, "prediction " + std::to_string(k) + " has a non-finite confidence");
  }
  const fs::path mask_dir = dir / "pred_mask";
  std::error_code ec;
  fs::create_directories(mask_dir, ec);
  if (ec) throw InputError(mask_dir, "cannot create folder: " + ec.message());

  std::string index;
  std::string mask(2 * vertex_count, '\n');
  for (std::size_t k = 0; k < predictions.size(); ++k) {
    for (std::size_t v = 0; v < vertex_count; ++v) mask[2 * v] = '0';
    for (VertexId v : predictions[k].vertices) mask[2 * static_cast<std::size_t>(v)] = '1';
    const std::string name = fmt::format("{}_{}.txt", scene, k);
    writeFileAtomic(mask_dir / name, [&](std::ostream& out) { out << mask; });
    index += fmt::format("pred_mask/{} {} {}\n", name, predictions[k].class_id,
                         predictions[k].confidence);
  }
  writeFileAtomic(dir / (scene + ".txt"), [&](std::ostream& out) { out << index; });

  // Masks of this scene beyond the new count belong to an older write.
  const std::string prefix = scene + "_";
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(mask_dir, ec)) {
    const std::string f = entry.path().filename().string();
    if (f.size() <= prefix.size() + 4 || f.compare(0, prefix.size(), prefix) != 0 ||
        f.compare(f.size() - 4, 4, ".txt") != 0)
      continue;
    const std::string_view digits(f.data() + prefix.size(), f.size() - prefix.size() - 4);
    std::size_t k = 0;
    auto [ptr, perr] = std::from_chars(digits.data(), digits.data() + digits.size(), k);
    if (perr == std::errc() && ptr == digits.data() + digits.size() && k >= predictions.size())
      stale.push_back(entry.path());
  }
  for (const auto& f : stale) fs::remove(f, ec);
}

std::vector<InstancePrediction> readInstancePredictions(const fs::path& index_file,
                                                        std::size_t vertex_count) {
  const std::string text = readText(index_file, "prediction file");
  const fs::path folder = index_file.parent_path().empty() ? fs::path(".") : index_file.parent_path();
  std::vector<InstancePrediction> predictions;
  std::istringstream lines(text);
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(lines, line)) {
    ++line_no;
    const auto parts = tokens(line);
    if (parts.empty()) continue;
    const std::string where = "line " + std::to_string(line_no) + ": ";
    if (parts.size() != 3)
      throw InputError(index_file, where + "expected '<relative mask path> <class id> "
                                           "<confidence>'");
    const fs::path rel{std::string(parts[0])};
    if (rel.is_absolute())
      throw InputError(index_file, where + "mask path must be relative to the prediction folder");
    const fs::path mask_file = folder / rel;
    if (!insideFolder(mask_file, folder))
      throw InputError(index_file, where + "mask path points outside the prediction folder");
    InstancePrediction p;
    double class_value = 0.0;
    try {
      std::size_t used = 0;
      const std::string c(parts[1]);
      class_value = std::stod(c, &used);
      if (used != c.size()) throw std::invalid_argument("trailing");
      const std::string s(parts[2]);
      p.confidence = std::stod(s, &used);
      if (used != s.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError(index_file, where + "class id and confidence must be numbers");
    }
    if (!std::isfinite(p.confidence))
      throw InputError(index_file, where + "confidence is not finite");
    if (!(class_value >= 0.0) || class_value > 4294967295.0)
      throw InputError(index_file, where + "class id must be a non-negative integer");
    p.class_id = static_cast<std::uint32_t>(class_value);  // int(float(x)) as the evaluator reads it
    std::size_t count = 0;
    p.vertices = readMask(mask_file, vertex_count, count);
    if (vertex_count == 0) vertex_count = count;  // the first mask fixes the length
    predictions.push_back(std::move(p));
  }
  return predictions;
}

std::vector<std::string> predictionScenes(const fs::path& dir) {
  if (!fs::is_directory(dir))
    throw InputError(dir, fs::exists(dir) ? "not a folder" : "prediction folder not found");
  std::vector<std::string> scenes;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().extension() == ".txt")
      scenes.push_back(entry.path().stem().string());
  std::sort(scenes.begin(), scenes.end());
  return scenes;
}

std::vector<std::int64_t> paintPredictions(std::span<const InstancePrediction> predictions,
                                           std::size_t vertex_count) {
  std::vector<std::int64_t> labels(vertex_count, 0);
  for (const auto& p : predictions)
    for (VertexId v : p.vertices)
      if (v < vertex_count) labels[v] = p.class_id;
  return labels;
}

}  // namespace og
