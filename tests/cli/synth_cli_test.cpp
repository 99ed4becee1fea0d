#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "og/io/ply.hpp"
#include "testing.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

using ::testing::HasSubstr;
using testing::runCli;

std::map<std::string, std::string> allFiles(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = testing::readFileBytes(e.path());
  return out;
}

TEST(SynthCli, WritesTheScanWithPerceptionAndIsReproducible) {
  testing::TempDir dir;
  const auto a = dir / "synth_small_s3", b = dir / "other" / "synth_small_s3";
  const auto ra = runCli({"synth", "--preset", "small", "--seed", "3", "--frames", "3", "--encoder", "hash", "--out", a.string()});
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  EXPECT_THAT(ra.out, HasSubstr("scene synth_small_s3: 1 room(s)"));
  EXPECT_THAT(ra.out, HasSubstr("3 frames"));
  EXPECT_THAT(ra.out, HasSubstr("objects per class: "));
  const auto rb = runCli({"synth", "--preset", "small", "--seed", "3", "--frames", "3", "--encoder", "hash", "-q", "--out", b.string()});
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  EXPECT_EQ(rb.out, "");
  const auto fa = allFiles(a), fb = allFiles(b);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) EXPECT_TRUE(fb.count(name) && fb.at(name) == bytes) << name;
  for (const char* f : {"color/2.jpg", "depth/2.png", "instance/2.png", "pose/2.txt", "perception/2.npz",
                        "synth_small_s3_vh_clean_2.ply", "synth_small_s3.aggregation.json", "gt/objects.json"})
    EXPECT_TRUE(fa.count(f)) << f;
  // No temporary folders left beside the output.
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp")));
}

TEST(SynthCli, BadOptionsExitWithCode2AndWriteNothing) {
  testing::TempDir dir;
  const auto out = dir / "s";
  auto r = runCli({"synth", "--preset", "huge", "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
  testing::writeFileBytes(dir / "c.json", R"({"scene": {"sed": 1}})");
  r = runCli({"synth", "--config", (dir / "c.json").string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("unknown key 'sed'"));
  EXPECT_FALSE(fs::exists(out));
  r = runCli({"render-cloud", (dir / "none_vert_all.npy").string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("none_vert_all.npy"));
  EXPECT_FALSE(fs::exists(out));
  r = runCli({"synth", "--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.out, HasSubstr("--preset"));
}

TEST(SynthCli, RenderCloudWritesAScanOfTheScanNetVertices) {
  OG_REQUIRE_DATA("scannet-scene0000/scene0000_00_vert_all.npy");
  testing::TempDir dir;
  const auto out = dir / "scene0000_00";
  const auto r = runCli({"render-cloud", (testing::dataDir() / "scannet-scene0000" / "scene0000_00_vert_all.npy").string(),
                         "--out", out.string(), "--frames", "4", "--encoder", "hash"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Only the vertices the four frames see are kept (of 81369).
  const auto at = r.out.find("4 frames, ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::size_t kept = std::stoul(r.out.substr(at + 10));
  EXPECT_GT(kept, 1000u);
  EXPECT_LT(kept, 81369u);
  EXPECT_EQ(readPly(out / "scene0000_00_vh_clean_2.ply").cloud.size(), kept);
  for (const char* f : {"color/3.jpg", "depth/3.png", "instance/3.png", "pose/3.txt", "perception/3.npz",
                        "scene0000_00_vh_clean_2.ply", "scene0000_00.aggregation.json", "gt/free_space.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto objects = nlohmann::json::parse(testing::readFileBytes(out / "gt" / "objects.json"));
  EXPECT_EQ(objects["objects"].size(), 67u);
  EXPECT_EQ(objects["objects"][9]["label"], "floor");  // instance 10 is the floor (NYU40 2)
}

}  // namespace
}  // namespace og
