#include "og/synth/scan_writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <ostream>
#include <set>

#include "og/core/error.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/ground_truth.hpp"
#include "og/io/image_io.hpp"
#include "og/io/ply.hpp"
#include "og/synth/classes.hpp"

namespace fs = std::filesystem;

namespace og {

namespace {
void writeText(const fs::path& file, const std::string& text) {
  writeFileAtomic(file, [&](std::ostream& out) { out << text; });
}

nlohmann::json vec(const Eigen::Vector3f& v) {
  auto r = [](float x) { return std::round(static_cast<double>(x) * 1e5) / 1e5; };
  return {r(v.x()), r(v.y()), r(v.z())};
}
}  // namespace

std::string matrixText(const Eigen::Matrix4d& m) {
  std::string s;
  for (int r = 0; r < 4; ++r)
    s += fmt::format("{:.9g} {:.9g} {:.9g} {:.9g}\n", m(r, 0) == 0 ? 0.0 : m(r, 0), m(r, 1) == 0 ? 0.0 : m(r, 1),
                     m(r, 2) == 0 ? 0.0 : m(r, 2), m(r, 3) == 0 ? 0.0 : m(r, 3));
  return s;
}

std::vector<ScanObjectInfo> objectsFromCloud(const LabelledCloud& cloud) {
  std::uint32_t k = 0;
  for (auto id : cloud.instance) k = std::max(k, id);
  std::vector<ScanObjectInfo> out(k);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint32_t id = cloud.instance[i];
    if (!id) continue;
    auto& o = out[id - 1];
    o.bbox.extend(cloud.cloud.positions[i]);
    ++o.vertices;
  }
  const auto classes = majorityClassPerInstance(cloud.instance, cloud.class_id);
  for (std::uint32_t i = 0; i < k; ++i) {
    out[i].id = i + 1;
    const auto best = classes.find(i + 1);
    const auto c = findSynthClass(best != classes.end() ? best->second : 0u);
    out[i].class_id = c ? c->scannet200_id : 0;
    out[i].label = c ? std::string(c->name) : "object";
    if (!c) out[i].class_id = findSynthClass("object")->scannet200_id;
  }
  return out;
}

void writeScanGroundTruth(const fs::path& scan, const ScanGroundTruth& gt, const LabelledCloud& cloud) {
  fs::create_directories(scan / "gt");
  PlyMesh ply;
  ply.cloud.positions = cloud.cloud.positions;
  ply.cloud.colors = cloud.cloud.colors;
  writePly(scan / (gt.scene + "_vh_clean_2.ply"), ply);

  nlohmann::json segs;
  segs["sceneId"] = gt.scene;
  segs["segIndices"] = cloud.instance;
  writeText(scan / (gt.scene + "_vh_clean_2.0.010000.segs.json"), segs.dump());

  nlohmann::json agg;
  agg["sceneId"] = gt.scene;
  agg["appId"] = "octree-graph synth";
  agg["segmentsFile"] = gt.scene + "_vh_clean_2.0.010000.segs.json";
  agg["segGroups"] = nlohmann::json::array();
  std::set<std::uint32_t> classes;
  for (const auto& o : gt.objects) {
    if (o.id == 0) throw std::logic_error("object without id");
    agg["segGroups"].push_back({{"id", o.id - 1}, {"objectId", o.id - 1}, {"segments", {o.id}}, {"label", o.label}});
    classes.insert(o.class_id);
  }
  writeText(scan / (gt.scene + ".aggregation.json"), agg.dump(1));

  std::vector<SynthClass> table;
  for (auto id : classes)
    if (auto c = findSynthClass(id)) table.push_back(*c);
  writeText(scan / "scannetv2-labels.combined.tsv", labelsTsv(table));

  nlohmann::json objects;
  objects["scene"] = gt.scene;
  objects["source"] = gt.source;
  objects["objects"] = nlohmann::json::array();
  for (const auto& o : gt.objects)
    objects["objects"].push_back({{"id", o.id}, {"label", o.label}, {"class_id", o.class_id},
                                  {"bbox_min", vec(o.bbox.min())}, {"bbox_max", vec(o.bbox.max())},
                                  {"supported_by", o.supported_by}, {"room", o.room}, {"vertices", o.vertices}});
  objects["rooms"] = nlohmann::json::array();
  for (const auto& r : gt.rooms)
    objects["rooms"].push_back({{"id", r.id}, {"type", r.type}, {"min", vec(r.bounds.min())}, {"max", vec(r.bounds.max())}});
  writeText(scan / "gt" / "objects.json", objects.dump(1));
  writeText(scan / "gt" / "free_space.json", toJson(gt.free_space).dump());
  if (!gt.free_volume.cells.empty()) writeText(scan / "gt" / "free_volume.json", toJson(gt.free_volume).dump());
}

void writeScanIntrinsics(const fs::path& scan, const Intrinsics& K) {
  for (const char* d : {"color", "depth", "pose", "instance", "intrinsic"}) fs::create_directories(scan / d);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = K.matrix();
  std::string s;
  for (int r = 0; r < 4; ++r) s += fmt::format("{:.6f} {:.6f} {:.6f} {:.6f}\n", m(r, 0), m(r, 1), m(r, 2), m(r, 3));
  writeText(scan / "intrinsic" / "intrinsic_depth.txt", s);
  writeText(scan / "intrinsic" / "intrinsic_color.txt", s);
}

void writeScanFrame(const fs::path& scan, std::size_t index, const RenderedView& view, const Pose& pose,
                    int jpeg_quality) {
  const std::string name = std::to_string(index);
  writeJpeg(scan / "color" / (name + ".jpg"), view.color, jpeg_quality);
  Image<std::uint16_t> mm(view.depth.width(), view.depth.height(), 0);
  for (std::size_t i = 0; i < mm.size(); ++i) {
    const double z = view.depth.data()[i];
    mm.data()[i] = (z > 0 && z < 65.5) ? static_cast<std::uint16_t>(std::lround(z * 1000.0)) : 0;
  }
  writePng(scan / "depth" / (name + ".png"), mm);
  writePng(scan / "instance" / (name + ".png"), view.instance);
  writeText(scan / "pose" / (name + ".txt"), matrixText(pose.matrix));
}

}  // namespace og
