#include "og/mapping/instance_map_file.hpp"

#include <algorithm>
#include <cstdint>
#include <string>

#include "og/core/error.hpp"
#include "og/io/npz.hpp"

namespace og {
namespace {

constexpr const char* kFormat = "octree-graph instance map";
constexpr std::int32_t kVersion = 1;

template <class T>
NpyArray vectorArray(const std::vector<T>& values) {
  return NpyArray::from<T>(std::span<const T>(values), {values.size()});
}

/// Rows as a (K, D) float32 array, D = the longest row; empty rows are written as zeros (which
/// labelling treats like no feature), rows of another non-zero length are an error.
NpyArray rowsArray(const InstanceMap& map, const std::vector<float> MapInstance::*member,
                   const std::filesystem::path& file, const char* what) {
  const std::size_t k = map.instances.size();
  std::size_t d = 0;
  for (const MapInstance& inst : map.instances) d = std::max(d, (inst.*member).size());
  std::vector<float> values;
  values.reserve(k * d);
  for (const MapInstance& inst : map.instances) {
    const auto& row = inst.*member;
    if (row.empty()) {
      values.insert(values.end(), d, 0.0f);
      continue;
    }
    if (row.size() != d)
      throw InputError(file, std::string(what) + " rows differ in length (" +
                                 std::to_string(row.size()) + " vs " + std::to_string(d) + ")");
    values.insert(values.end(), row.begin(), row.end());
  }
  return NpyArray::from<float>(std::span<const float>(values), {k, d});
}

/// CSR offsets + values of one list member of every instance.
template <class Get>
void writeLists(NpzArchive& npz, const std::string& name, const InstanceMap& map, Get get) {
  std::vector<std::uint64_t> offsets{0};
  std::vector<std::uint32_t> values;
  for (const MapInstance& inst : map.instances) {
    const auto& list = get(inst);
    values.insert(values.end(), list.begin(), list.end());
    offsets.push_back(values.size());
  }
  npz[name + "_offsets"] = vectorArray(offsets);
  npz[name] = vectorArray(values);
}

class Reader {
 public:
  Reader(const std::filesystem::path& file) : file_(file), npz_(readNpz(file)) {}

  const NpyArray& member(const std::string& name) const {
    const auto it = npz_.find(name);
    if (it == npz_.end()) throw InputError(file_, "member '" + name + "' is missing");
    return it->second;
  }
  bool has(const std::string& name) const { return npz_.count(name) != 0; }

  template <class T>
  std::vector<T> values(const std::string& name, std::size_t expected) const {
    const NpyArray& a = member(name);
    if (a.dtype == DType::Unicode) throw InputError(file_, "member '" + name + "' is not numeric");
    if (a.count() != expected)
      throw InputError(file_, "member '" + name + "' has " + std::to_string(a.count()) +
                                  " values, expected " + std::to_string(expected));
    return a.as<T>();
  }
  std::vector<std::string> strings(const std::string& name, std::size_t expected) const {
    const NpyArray& a = member(name);
    if (a.dtype != DType::Unicode) throw InputError(file_, "member '" + name + "' is not text");
    if (a.count() != expected)
      throw InputError(file_, "member '" + name + "' has " + std::to_string(a.count()) +
                                  " strings, expected " + std::to_string(expected));
    return a.asStrings();
  }
  /// A (K, D) float member: D and the values.
  std::vector<float> rows(const std::string& name, std::size_t k, std::size_t& dim) const {
    const NpyArray& a = member(name);
    if (a.shape.size() != 2 || a.shape[0] != k)
      throw InputError(file_, "member '" + name + "' must have shape (" + std::to_string(k) +
                                  ", D)");
    dim = a.shape[1];
    return values<float>(name, k * dim);
  }
  /// CSR lists: offsets must start at 0, never decrease and end at the values' count.
  std::vector<std::vector<std::uint32_t>> lists(const std::string& name, std::size_t k) const {
    const auto offsets = values<std::uint64_t>(name + "_offsets", k + 1);
    const NpyArray& v = member(name);
    const auto all = v.as<std::uint32_t>();
    if (offsets.front() != 0 || offsets.back() != all.size() ||
        !std::is_sorted(offsets.begin(), offsets.end()))
      throw InputError(file_, "member '" + name + "_offsets' does not index '" + name + "'");
    std::vector<std::vector<std::uint32_t>> out(k);
    for (std::size_t i = 0; i < k; ++i)
      out[i].assign(all.begin() + static_cast<std::ptrdiff_t>(offsets[i]),
                    all.begin() + static_cast<std::ptrdiff_t>(offsets[i + 1]));
    return out;
  }

 private:
  std::filesystem::path file_;
  NpzArchive npz_;
};

}  // namespace

void saveInstanceMap(const InstanceMap& map, const std::filesystem::path& file) {
  NpzArchive npz;
  npz["format"] = NpyArray::fromStrings({kFormat});
  npz["version"] = vectorArray(std::vector<std::int32_t>{kVersion});
  npz["vertex_count"] = vectorArray(std::vector<std::uint64_t>{map.vertex_count});
  for (const MapInstance& inst : map.instances)
    if (inst.detection_counts.size() != inst.vertices.size())
      throw InputError(file, "an instance has " + std::to_string(inst.vertices.size()) +
                                 " vertices but " + std::to_string(inst.detection_counts.size()) +
                                 " detection counts");
  writeLists(npz, "vertices", map, [](const MapInstance& i) { return i.vertices.ids(); });
  writeLists(npz, "detection_counts", map,
             [](const MapInstance& i) -> const auto& { return i.detection_counts; });
  writeLists(npz, "frames", map, [](const MapInstance& i) -> const auto& { return i.frames; });
  writeLists(npz, "views", map, [](const MapInstance& i) -> const auto& { return i.views; });
  npz["features"] = rowsArray(map, &MapInstance::feature, file, "features");
  npz["caption_features"] = rowsArray(map, &MapInstance::caption_feature, file, "caption features");
  const bool instance_features = std::any_of(map.instances.begin(), map.instances.end(),
                                             [](const auto& i) { return !i.instance_feature.empty(); });
  if (instance_features)
    npz["instance_features"] =
        rowsArray(map, &MapInstance::instance_feature, file, "instance features");
  std::vector<std::string> captions, label_names;
  std::vector<std::int32_t> labels;
  std::vector<float> confidences;
  std::vector<std::uint32_t> merge_counts, centred_counts;
  for (const MapInstance& inst : map.instances) {
    captions.push_back(inst.caption);
    label_names.push_back(inst.label_name);
    labels.push_back(inst.label);
    confidences.push_back(inst.confidence);
    merge_counts.push_back(inst.merge_count);
    centred_counts.push_back(inst.centred_count);
  }
  npz["captions"] = NpyArray::fromStrings(captions);
  npz["label_names"] = NpyArray::fromStrings(label_names);
  npz["labels"] = vectorArray(labels);
  npz["confidences"] = vectorArray(confidences);
  npz["merge_counts"] = vectorArray(merge_counts);
  npz["centred_counts"] = vectorArray(centred_counts);
  npz["frame_ids"] = NpyArray::fromStrings(map.frame_ids);
  npz["vocabulary"] = NpyArray::fromStrings(map.vocabulary);
  writeNpz(file, npz);
}

InstanceMap loadInstanceMap(const std::filesystem::path& file) {
  const Reader r(file);
  const auto format = r.strings("format", 1);
  if (format[0] != kFormat) throw InputError(file, "not an octree-graph instance map");
  const auto version = r.values<std::int32_t>("version", 1);
  if (version[0] != kVersion)
    throw InputError(file, "instance map version " + std::to_string(version[0]) +
                               " (this program reads version " + std::to_string(kVersion) + ")");
  InstanceMap map;
  map.vertex_count = r.values<std::uint64_t>("vertex_count", 1)[0];
  const std::size_t k = r.values<std::int32_t>("labels", r.member("labels").count()).size();
  auto vertices = r.lists("vertices", k);
  auto counts = r.lists("detection_counts", k);
  auto frames = r.lists("frames", k);
  auto views = r.lists("views", k);
  std::size_t dim = 0, caption_dim = 0;
  const auto features = r.rows("features", k, dim);
  const auto caption_features = r.rows("caption_features", k, caption_dim);
  std::size_t instance_dim = 0;
  const auto instance_features = r.has("instance_features")
                                     ? r.rows("instance_features", k, instance_dim)
                                     : std::vector<float>();
  const auto captions = r.strings("captions", k);
  const auto label_names = r.strings("label_names", k);
  const auto labels = r.values<std::int32_t>("labels", k);
  const auto confidences = r.values<float>("confidences", k);
  const auto merge_counts = r.values<std::uint32_t>("merge_counts", k);
  const auto centred_counts = r.values<std::uint32_t>("centred_counts", k);
  map.frame_ids = r.strings("frame_ids", r.member("frame_ids").count());
  map.vocabulary = r.strings("vocabulary", r.member("vocabulary").count());
  map.instances.resize(k);
  for (std::size_t i = 0; i < k; ++i) {
    MapInstance& inst = map.instances[i];
    const auto& ids = vertices[i];
    for (std::size_t j = 0; j < ids.size(); ++j)
      if (ids[j] >= map.vertex_count || (j > 0 && ids[j] <= ids[j - 1]))
        throw InputError(file, "instance " + std::to_string(i) +
                                   " has vertex indices that are unsorted or beyond vertex_count");
    if (counts[i].size() != ids.size())
      throw InputError(file, "instance " + std::to_string(i) +
                                 ": detection_counts and vertices differ in length");
    if (labels[i] >= static_cast<std::int32_t>(map.vocabulary.size()))
      throw InputError(file, "instance " + std::to_string(i) + " has a label beyond the vocabulary");
    inst.vertices = VertexSet::fromSorted(ids);
    inst.detection_counts = std::move(counts[i]);
    inst.frames = std::move(frames[i]);
    inst.views = std::move(views[i]);
    inst.feature.assign(features.begin() + static_cast<std::ptrdiff_t>(i * dim),
                        features.begin() + static_cast<std::ptrdiff_t>((i + 1) * dim));
    inst.caption_feature.assign(
        caption_features.begin() + static_cast<std::ptrdiff_t>(i * caption_dim),
        caption_features.begin() + static_cast<std::ptrdiff_t>((i + 1) * caption_dim));
    if (instance_dim > 0)
      inst.instance_feature.assign(
          instance_features.begin() + static_cast<std::ptrdiff_t>(i * instance_dim),
          instance_features.begin() + static_cast<std::ptrdiff_t>((i + 1) * instance_dim));
    inst.caption = captions[i];
    inst.label_name = label_names[i];
    inst.label = labels[i];
    inst.confidence = confidences[i];
    inst.merge_count = merge_counts[i];
    inst.centred_count = centred_counts[i];
  }
  return map;
}

}  // namespace og
