// Dataset text formats (og/io/dataset.hpp openDataset and the readers of src/io/reader_*.cpp).
// Each slot is one file of a small valid dataset folder (tiny PNG/npy images, a 4-vertex mesh);
// the first byte picks the slot and the rest replaces that file, then the dataset is opened,
// frame 0 read, and the ground truth loaded where the format has one.
#include <fmt/format.h>

#include <array>
#include <functional>

#include "fuzz_common.hpp"
#include "og/io/dataset.hpp"
#include "og/io/image_io.hpp"
#include "og/io/npy.hpp"
#include "og/io/ply.hpp"

namespace fs = std::filesystem;

namespace {

constexpr int kW = 4, kH = 3;

void colour(const fs::path& file) {
  og::ColorImage c(kW, kH, og::Rgb8{100, 150, 200});
  fs::create_directories(file.parent_path());
  og::writePng(file, c);
}
void depth16(const fs::path& file) {
  og::Image<std::uint16_t> d(kW, kH, 1500);
  fs::create_directories(file.parent_path());
  og::writePng(file, d);
}
void mesh(const fs::path& file) {
  og::PlyMesh m;
  m.cloud.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.faces = {{0, 1, 2}, {0, 1, 3}};
  og::writePly(file, m, og::PlyFormat::Ascii);
}
const char* kPose = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";

void scannet(const fs::path& d) {
  colour(d / "color/0.png");
  depth16(d / "depth/0.png");
  og::fuzz::writeFile(d / "pose/0.txt", kPose);
  og::fuzz::writeFile(d / "intrinsic/intrinsic_depth.txt",
                      "3 0 2 0\n0 3 1.5 0\n0 0 1 0\n0 0 0 1\n");
  mesh(d / "scene0000_00_vh_clean_2.ply");
  og::fuzz::writeFile(d / "scene0000_00.aggregation.json",
                      R"({"segGroups": [{"objectId": 0, "label": "chair", "segments": [1, 2]},)"
                      R"( {"objectId": 1, "label": "table", "segments": [3]}]})");
  og::fuzz::writeFile(d / "scene0000_00_vh_clean_2.0.010000.segs.json",
                      R"({"segIndices": [1, 2, 3, 4]})");
  og::fuzz::writeFile(d / "scannetv2-labels.combined.tsv",
                      "id\traw_category\tcategory\tnyu40id\n2\tchair\tchair\t5\n7\ttable\ttable\t7\n");
}
void replica(const fs::path& d) {
  colour(d / "results/frame000000.png");
  depth16(d / "results/depth000000.png");
  og::fuzz::writeFile(d / "traj.txt", "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n");
  og::fuzz::writeFile(d / "cam_params.json",
                      R"({"camera": {"w": 4, "h": 3, "fx": 3, "fy": 3, "cx": 2, "cy": 1.5, "scale": 6553.5}})");
}
void tum(const fs::path& d) {
  colour(d / "rgb/1.png");
  depth16(d / "depth/1.png");
  og::fuzz::writeFile(d / "rgb.txt", "# color images\n1.000000 rgb/1.png\n");
  og::fuzz::writeFile(d / "depth.txt", "# depth maps\n1.001000 depth/1.png\n");
  og::fuzz::writeFile(d / "groundtruth.txt",
                      "# timestamp tx ty tz qx qy qz qw\n0.999 0 0 0 0 0 0 1\n1.005 0.1 0 0 0 0 0 1\n");
}
void redwood(const fs::path& d) {
  colour(d / "color/000000.png");
  depth16(d / "depth/000000.png");
  og::fuzz::writeFile(d / "trajectory.log", std::string("0 0 1\n") + kPose);
  og::fuzz::writeFile(d / "camera_intrinsic.json",
                      R"({"width": 4, "height": 3, "intrinsic_matrix": [3, 0, 0, 0, 3, 0, 2, 1.5, 1]})");
}
void manifest(const fs::path& d) {
  colour(d / "c0.png");
  depth16(d / "d0.png");
  mesh(d / "mesh.ply");
  const std::vector<std::uint32_t> inst = {1, 1, 2, 0};
  og::writeNpy(d / "instance.npy", og::NpyArray::from<std::uint32_t>(inst, {4}));
  og::fuzz::writeFile(d / "manifest.json", R"({"version": 1,
 "intrinsics": {"width": 4, "height": 3, "fx": 3, "fy": 3, "cx": 2, "cy": 1.5},
 "depth_scale": 1000,
 "frames": [{"id": "f0", "color": "c0.png", "depth": "d0.png", "pose": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}],
 "scene_cloud": "mesh.ply",
 "ground_truth": {"instance": "instance.npy", "classes": [{"id": 1, "name": "chair"}]}})");
}
void hm3d(const fs::path& d) {
  colour(d / "0.png");
  const std::vector<float> depth(kW * kH, 1.5f);
  og::writeNpy(d / "0_depth.npy", og::NpyArray::from<float>(depth, {kH, kW}));
  og::fuzz::writeFile(d / "0.json", R"({"pose": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]})");
  og::fuzz::writeFile(d / "camera.json", R"({"width": 4, "height": 3, "hfov": 90})");
}

struct Slot {
  const char* folder;  ///< the folder name (also the scene name some readers use)
  void (*make)(const fs::path&);
  const char* file;    ///< the fuzzed file, relative to the folder
};
const std::array<Slot, 15> kSlots = {{
    {"scene0000_00", scannet, "pose/0.txt"},
    {"scene0000_00", scannet, "intrinsic/intrinsic_depth.txt"},
    {"scene0000_00", scannet, "scene0000_00.aggregation.json"},
    {"scene0000_00", scannet, "scene0000_00_vh_clean_2.0.010000.segs.json"},
    {"scene0000_00", scannet, "scannetv2-labels.combined.tsv"},
    {"room0", replica, "traj.txt"},
    {"room0", replica, "cam_params.json"},
    {"rgbd_dataset_freiburg1_xyz", tum, "rgb.txt"},
    {"rgbd_dataset_freiburg1_xyz", tum, "depth.txt"},
    {"rgbd_dataset_freiburg1_xyz", tum, "groundtruth.txt"},
    {"redwood", redwood, "trajectory.log"},
    {"redwood", redwood, "camera_intrinsic.json"},
    {"manifest", manifest, "manifest.json"},
    {"hm3d", hm3d, "0.json"},
    {"hm3d", hm3d, "camera.json"},
}};

/// scratch/<slot>/<folder>: the slot's own copy of the layout, made on first use.
fs::path slotFolder(std::size_t slot) {
  static std::array<bool, kSlots.size()> made{};
  const fs::path d = og::fuzz::scratchDir() / ("slot" + std::to_string(slot)) / kSlots[slot].folder;
  if (!made[slot]) {
    kSlots[slot].make(d);
    made[slot] = true;
  }
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t slot = data[0] % kSlots.size();
  const fs::path folder = slotFolder(slot);
  og::fuzz::writeFile(folder / kSlots[slot].file, data + 1, size - 1);
  return og::fuzz::expectInputError([&] {
    const auto dataset = og::openDataset(folder);
    og::fuzz::use(dataset->intrinsics());
    for (std::size_t i = 0; i < dataset->frameCount() && i < 2; ++i) {
      og::fuzz::use(dataset->pose(i));
      og::fuzz::use(dataset->frame(i));
    }
    if (dataset->hasSceneCloud()) {
      og::fuzz::use(dataset->sceneCloud().size());
      og::fuzz::use(dataset->groundTruth());
    }
  });
}
