#pragma once
// The whole pipeline on data it makes itself: a synthetic scan, the build, the evaluation against
// its ground truth, text queries and a path to a queried object (`octree-graph demo`).
#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>

namespace og {

struct DemoOptions {
  std::filesystem::path data_dir;  ///< shared data folder (the CLIP text table); empty = hash encoder
  std::filesystem::path out = "out/demo";
  std::string preset = "small";  ///< synthetic scene size: small, medium, large
  std::uint64_t seed = 1;
  int frames = 0;  ///< frames of the scan; 0 = the whole path
};

/// Runs the five steps, writing OUT/synth_<preset>_s<seed>/ (the scan), OUT/build/ (the build
/// outputs) and OUT/build/path_to_tv.ply, and prints each step's results to `out`.
void runDemo(const DemoOptions& options, std::ostream& out);

}  // namespace og
