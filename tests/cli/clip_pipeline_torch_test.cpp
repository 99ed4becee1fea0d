// End to end with TorchScript models on a real RGB-D sequence: built-in segmenter → tiny CLIP
// (made by the test) → perceive / build → .ogx → query. Checks structure, not semantics.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "../perception/tiny_clip_torch.hpp"
#include "og/core/config.hpp"
#include "og/graph/ogx.hpp"
#include "og/io/dataset.hpp"
#include "og/perception/perception_directory.hpp"
#include "testing.hpp"

namespace fs = std::filesystem;

namespace og {
namespace {

using ::testing::HasSubstr;
using testing::runCli;

fs::path livingRoom() { return testing::dataDir() / "livingroom1-micro"; }

struct TinyClipDir {
  testing::TempDir dir;
  TinyClipDir() {
    testing::writeClipModelDir(dir.path(), testing::makeTinyClip(),
                               testing::dataDir() / "clip/bpe_simple_vocab_16e6.txt.gz");
  }
};

TEST(ClipPipeline, PerceiveWritesClipFeaturesOfTheSegmenterMasks) {
  OG_REQUIRE_DATA("livingroom1-micro");
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const TinyClipDir model;
  testing::TempDir dir;
  const auto out = dir / "perception";
  const auto r = runCli({"perceive", livingRoom().string(), "--stride", "70", "--clip",
                         model.dir.path().string(), "--threads", "1", "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  DatasetOptions options;
  options.stride = 70;
  const auto dataset = openDataset(livingRoom(), options);
  PerceptionDirectory perception(out);
  for (std::size_t i = 0; i < dataset->frameCount(); ++i) {
    const Frame f = dataset->frame(i);
    const FrameDetections d = perception.detect(f);
    ASSERT_GT(d.size(), 0u) << f.id;
    ASSERT_EQ(d.features.rows(), d.size()) << f.id;
    ASSERT_EQ(d.features.dim(), 16u);
    for (std::size_t k = 0; k < d.size(); ++k) EXPECT_NEAR(norm(d.features.row(k)), 1.0f, 1e-3f);
  }
}

TEST(ClipPipeline, BuildWithTheBuiltinSegmenterAndTinyClipGivesAQueryableGraph) {
  OG_REQUIRE_DATA("livingroom1-micro");
  OG_REQUIRE_DATA("clip/bpe_simple_vocab_16e6.txt.gz");
  const TinyClipDir model;
  testing::TempDir dir;
  const auto out = dir / "map";
  const auto r = runCli({"build", livingRoom().string(), "--perception", "builtin", "--clip",
                         model.dir.path().string(), "--stride", "30", "--threads", "1", "--quiet",
                         "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"scene.ogx", "instances.npz", "instances.ply", "report.json"})
    EXPECT_TRUE(fs::is_regular_file(out / f)) << f;

  const OctreeGraph graph = loadOgx(out / "scene.ogx");
  ASSERT_GT(graph.nodes.size(), 0u);
  EXPECT_EQ(graph.visualDim(), 16u);
  for (const auto& node : graph.nodes) {
    EXPECT_FALSE(node.label.empty());
    EXPECT_GT(node.octree.leafCount(), 0u);
  }
  EXPECT_THAT(graph.metadata, HasSubstr("torchscript:"));

  // The graph names its text encoder, so a query uses the same tiny CLIP text tower.
  const auto q = runCli({"query", (out / "scene.ogx").string(), "the chair", "--json"});
  ASSERT_EQ(q.exit_code, 0) << q.err;
  const nlohmann::json answer = nlohmann::json::parse(q.out);
  EXPECT_EQ(answer["understood"], true);
  EXPECT_THAT(answer["encoder"]["name"].get<std::string>(), HasSubstr("torchscript:"));

  // A mismatched model (other embedding size) is refused before any work.
  testing::TinyClipSpec wide;
  wide.embed_dim = 24;
  testing::TempDir other;
  testing::writeClipModelDir(other.path(), testing::makeTinyClip(wide),
                             testing::dataDir() / "clip/bpe_simple_vocab_16e6.txt.gz");
  std::string json = testing::readFileBytes(other.path() / "clip.json");
  json.replace(json.find("\"embed_dim\": 24"), 15, "\"embed_dim\": 16");
  testing::writeFileBytes(other.path() / "clip.json", json);
  const auto bad = runCli({"build", livingRoom().string(), "--perception", "builtin", "--clip",
                           other.path().string(), "--stride", "30", "--quiet", "--out",
                           (dir / "bad").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("embed_dim 16"));
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

}  // namespace
}  // namespace og
