// ScanNet as exported by its SensReader, with the scene mesh and ScanNet's ground-truth files.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <set>
#include <sstream>
#include <unordered_map>

#include "dataset_common.hpp"
#include "og/core/config.hpp"

namespace og::detail {
namespace {

constexpr const char* kLabelsTsv = "scannetv2-labels.combined.tsv";
constexpr std::string_view kMeshSuffix = "_vh_clean_2.ply";

std::vector<std::string> splitTabs(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) break;
    start = tab + 1;
  }
  if (!out.empty() && !out.back().empty() && out.back().back() == '\r') out.back().pop_back();
  return out;
}

struct LabelTable {
  std::unordered_map<std::string, std::uint32_t> by_raw, by_category;
  std::unordered_map<std::uint32_t, std::string> names;  ///< id → category (first row)
  std::unordered_map<std::uint32_t, std::uint32_t> nyu40;  ///< id → nyu40id (when the column exists)
};

LabelTable readLabelTable(const fs::path& tsv) {
  std::istringstream in(readTextFile(tsv));
  std::string line;
  if (!std::getline(in, line)) throw InputError(tsv, "empty labels table");
  const auto header = splitTabs(line);
  auto column = [&](const char* name) -> std::size_t {
    auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw InputError(tsv, fmt::format("labels table has no '{}' column", name));
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_id = column("id"), c_raw = column("raw_category"), c_cat = column("category");
  const auto nyu40_column = std::find(header.begin(), header.end(), "nyu40id");
  const std::size_t c_nyu40 = static_cast<std::size_t>(nyu40_column - header.begin());
  LabelTable table;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line == "\r") continue;
    const auto cells = splitTabs(line);
    if (cells.size() <= std::max({c_id, c_raw, c_cat}))
      throw InputError(tsv, fmt::format("row {} has too few columns", row));
    std::uint32_t id = 0;
    try {
      std::size_t used = 0;
      const long long v = std::stoll(cells[c_id], &used);
      if (used != cells[c_id].size() || v <= 0 || v > 0xffffffffLL) throw std::invalid_argument("");
      id = static_cast<std::uint32_t>(v);
    } catch (const std::exception&) {
      throw InputError(tsv,
                       fmt::format("row {}: id '{}' is not a positive integer", row, cells[c_id]));
    }
    table.by_raw.emplace(cells[c_raw], id);
    table.by_category.emplace(cells[c_cat], id);
    table.names.emplace(id, cells[c_cat]);
    if (nyu40_column != header.end() && c_nyu40 < cells.size() && !cells[c_nyu40].empty()) {
      const std::string& cell = cells[c_nyu40];
      std::uint32_t nyu = 0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), nyu);
      if (ec != std::errc() || end != cell.data() + cell.size() || nyu > 40)
        throw InputError(tsv, fmt::format("row {}: nyu40id '{}' is not an NYU40 class id", row, cell));
      table.nyu40.emplace(id, nyu);
    }
  }
  return table;
}

std::int64_t jsonInt(const nlohmann::json& j, const fs::path& file, const std::string& what) {
  if (!j.is_number_integer()) throw InputError(file, what + " must be an integer");
  return j.get<std::int64_t>();
}

GroundTruth scannetGroundTruth(const fs::path& aggregation, const fs::path& segs,
                               const fs::path& tsv, std::size_t vertex_count) {
  const nlohmann::json sj = loadJsonFile(segs);
  if (!sj.is_object() || !sj.contains("segIndices") || !sj["segIndices"].is_array())
    throw InputError(segs, "no 'segIndices' array");
  const auto& seg_indices = sj["segIndices"];
  if (seg_indices.size() != vertex_count)
    throw InputError(segs, fmt::format("has {} segment indices but the scene mesh has {} vertices",
                                       seg_indices.size(), vertex_count));

  const nlohmann::json aj = loadJsonFile(aggregation);
  if (!aj.is_object() || !aj.contains("segGroups") || !aj["segGroups"].is_array())
    throw InputError(aggregation, "no 'segGroups' array");

  struct Group {
    std::uint32_t instance;
    std::string label;
  };
  std::vector<Group> groups;
  std::unordered_map<std::int64_t, std::size_t> segment_group;  // later groups win
  for (const auto& g : aj["segGroups"]) {
    const std::string where = fmt::format("segGroups[{}]", groups.size());
    if (!g.is_object()) throw InputError(aggregation, where + " must be an object");
    const auto id_it = g.contains("objectId") ? g.find("objectId") : g.find("id");
    if (id_it == g.end()) throw InputError(aggregation, where + " has no objectId");
    const std::int64_t object_id = jsonInt(*id_it, aggregation, where + ".objectId");
    if (object_id < 0 || object_id >= 0xffffffffLL)
      throw InputError(aggregation, where + ".objectId must be non-negative");
    if (!g.contains("segments") || !g["segments"].is_array())
      throw InputError(aggregation, where + " has no 'segments' array");
    std::string label;
    if (g.contains("label")) {
      if (!g["label"].is_string()) throw InputError(aggregation, where + ".label must be a string");
      label = g["label"].get<std::string>();
    }
    const std::size_t index = groups.size();
    groups.push_back({static_cast<std::uint32_t>(object_id + 1), label});
    for (const auto& s : g["segments"])
      segment_group[jsonInt(s, aggregation, where + ".segments")] = index;
  }

  // Class ids: the labels table's `id` (ScanNet200 ids) matched on raw_category, then category;
  // without a table, the sorted label names numbered 1..K.
  std::vector<std::uint32_t> group_class(groups.size(), 0);
  std::set<std::uint32_t> used;
  GroundTruth gt;
  std::unordered_map<std::uint32_t, std::uint32_t> nyu40_of_class;
  if (!tsv.empty()) {
    const LabelTable table = readLabelTable(tsv);
    nyu40_of_class = table.nyu40;
    for (std::size_t i = 0; i < groups.size(); ++i) {
      std::uint32_t id = 0;
      if (auto raw = table.by_raw.find(groups[i].label); raw != table.by_raw.end())
        id = raw->second;
      else if (auto cat = table.by_category.find(groups[i].label); cat != table.by_category.end())
        id = cat->second;
      if (id == 0) continue;
      group_class[i] = id;
      used.insert(id);
    }
    for (std::uint32_t id : used) gt.classes.push_back({id, table.names.at(id)});
  } else {
    std::set<std::string> names;
    for (const auto& g : groups)
      if (!g.label.empty()) names.insert(g.label);
    std::unordered_map<std::string, std::uint32_t> number;
    std::uint32_t next = 1;
    for (const auto& n : names) {
      number[n] = next;
      gt.classes.push_back({next, n});
      ++next;
    }
    for (std::size_t i = 0; i < groups.size(); ++i)
      if (!groups[i].label.empty()) group_class[i] = number.at(groups[i].label);
  }

  gt.instance.assign(vertex_count, 0);
  gt.semantic.assign(vertex_count, 0);
  if (!nyu40_of_class.empty()) gt.nyu40.assign(vertex_count, 0);
  for (std::size_t v = 0; v < vertex_count; ++v) {
    const auto& s = seg_indices[v];
    if (!s.is_number_integer()) throw InputError(segs, "segIndices must be integers");
    auto it = segment_group.find(s.get<std::int64_t>());
    if (it == segment_group.end()) continue;
    gt.instance[v] = groups[it->second].instance;
    gt.semantic[v] = group_class[it->second];
    if (!gt.nyu40.empty())
      if (auto n = nyu40_of_class.find(gt.semantic[v]); n != nyu40_of_class.end())
        gt.nyu40[v] = n->second;
  }
  return gt;
}

DatasetSpec readScanNet(const fs::path& folder, const DatasetOptions&) {
  DatasetSpec spec;
  spec.format = "scannet";
  spec.folder = folder;
  spec.depth_scale = 1000.0;

  const fs::path color_dir = folder / "color", depth_dir = folder / "depth";
  const auto colors =
      numberedFiles(color_dir, "", std::vector<std::string>{".jpg", ".jpeg", ".png"});
  const auto depths = numberedFiles(depth_dir, "", ".png");
  std::map<long long, fs::path> poses;
  std::string pose_what;
  if (fs::is_directory(folder / "pose")) {
    poses = numberedFiles(folder / "pose", "", ".txt");
    pose_what = "pose files in pose/";
  } else {
    poses = numberedFiles(folder / "poses", "", std::vector<std::string>{"-pose.txt", ".txt"});
    pose_what = "pose files in poses/";
  }
  requireSameNumbers(folder, "colour images in color/", colors, "depth images in depth/", depths);
  requireSameNumbers(folder, "colour images in color/", colors, pose_what, poses);

  fs::path intrinsic = firstExisting(folder / "intrinsic", {"intrinsic_depth.txt"});
  if (intrinsic.empty()) intrinsic = firstExisting(folder, {"intrinsic_depth.txt"});
  if (intrinsic.empty())
    throw InputError(folder / "intrinsic" / "intrinsic_depth.txt",
                     "no such file (depth intrinsics)");
  spec.K = readIntrinsicsMatrixFile(intrinsic);

  for (const auto& [number, color] : colors) {
    FrameFiles f;
    f.id = color.stem().string();
    f.color = color;
    f.depth = depths.at(number);
    const fs::path& pose_file = poses.at(number);
    f.pose = Pose::fromMatrix(
        matrixFromNumbers(parseNumbers(readTextFile(pose_file), pose_file), pose_file));
    spec.frames.push_back(std::move(f));
  }

  // Scene mesh: <scene>_vh_clean_2.ply; the scene is the mesh's prefix.
  const fs::path mesh = scanNetSceneMesh(folder);
  const std::string mesh_name = mesh.filename().string();
  const std::string scene = mesh_name.substr(0, mesh_name.size() - std::min(mesh_name.size(), kMeshSuffix.size()));
  if (!mesh.empty()) {
    spec.scene_cloud = mesh;
    fs::path aggregation = folder / (scene + ".aggregation.json");
    if (!fs::is_regular_file(aggregation))
      aggregation = folder / (scene + "_vh_clean.aggregation.json");
    const fs::path segs = folder / (scene + "_vh_clean_2.0.010000.segs.json");
    if (fs::is_regular_file(aggregation)) {
      fs::path tsv = firstExisting(folder, {kLabelsTsv});
      if (tsv.empty()) tsv = firstExisting(normalFolder(folder).parent_path(), {kLabelsTsv});
      spec.ground_truth = [aggregation, segs,
                           tsv](std::size_t count) -> std::optional<GroundTruth> {
        return scannetGroundTruth(aggregation, segs, tsv, count);
      };
    }
  }
  return spec;
}

bool detectScanNet(const fs::path& folder) {
  return fs::is_directory(folder / "depth") &&
         (fs::is_directory(folder / "pose") || fs::is_directory(folder / "poses"));
}

}  // namespace

Reader scannetReader() {
  return {"scannet", detectScanNet, readScanNet,
          "depth/ and pose/ (or poses/) folders, color/, intrinsic/intrinsic_depth.txt"};
}

}  // namespace og::detail

namespace og {

std::filesystem::path scanNetSceneMesh(const std::filesystem::path& folder) {
  namespace fs = std::filesystem;
  using detail::kMeshSuffix;
  const std::string scene = detail::normalFolder(folder).filename().string();
  if (const fs::path named = folder / (scene + std::string(kMeshSuffix)); fs::is_regular_file(named)) return named;
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.path().filename().string().ends_with(kMeshSuffix) && e.is_regular_file()) found.push_back(e.path());
  if (found.size() > 1)
    throw InputError(folder, fmt::format("{} *{} meshes and none is named after the folder ({}{})", found.size(),
                                         kMeshSuffix, scene, kMeshSuffix));
  return found.empty() ? fs::path{} : found.front();
}

}  // namespace og
