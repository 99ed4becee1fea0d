#include "og/graph/ogx.hpp"

#include <gtest/gtest.h>

#include <cstring>

#include "og/io/npy.hpp"
#include "staged_scenes.hpp"
#include "testing.hpp"

namespace og {
namespace {

using staged::object;
using V = Eigen::Vector3f;

OctreeGraph sampleGraph(std::size_t dim = 8) {
  std::vector<NodeInput> in{object("table", V(0, 0, 0), V(1.2f, 0.8f, 0.75f), dim, 1),
                            object("lamp", V(0.5f, 0.3f, 0.75f), V(0.7f, 0.5f, 1.2f), dim, 2),
                            object("chair", V(-0.9f, 0, 0), V(-0.4f, 0.5f, 0.9f), dim, 3)};
  in[1].caption = "une lampe à poser, “vintage”";  // UTF-8 survives
  in[2].id = 77;
  return buildOctreeGraph(std::move(in));
}

void expectSameGraph(const OctreeGraph& a, const OctreeGraph& b, bool exact_features) {
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  EXPECT_EQ(a.metadata, b.metadata);
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const GraphNode &x = a.nodes[i], &y = b.nodes[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.label, y.label);
    EXPECT_EQ(x.caption, y.caption);
    EXPECT_EQ(x.confidence, y.confidence);
    EXPECT_EQ(x.centre, y.centre);
    EXPECT_EQ(x.bbox.min(), y.bbox.min());
    EXPECT_EQ(x.bbox.max(), y.bbox.max());
    EXPECT_EQ(x.vertex_count, y.vertex_count);
    EXPECT_EQ(x.octree, y.octree);
    ASSERT_EQ(x.visual_feature.size(), y.visual_feature.size());
    for (std::size_t k = 0; k < x.visual_feature.size(); ++k) {
      const float want =
          exact_features ? x.visual_feature[k] : halfToFloat(floatToHalf(x.visual_feature[k]));
      EXPECT_EQ(y.visual_feature[k], want);
    }
    EXPECT_EQ(x.caption_feature.size(), y.caption_feature.size());
  }
  ASSERT_EQ(a.edges.size(), b.edges.size());
  for (std::size_t k = 0; k < a.edges.size(); ++k) {
    EXPECT_EQ(a.edges[k].i, b.edges[k].i);
    EXPECT_EQ(a.edges[k].j, b.edges[k].j);
    EXPECT_EQ(a.edges[k].distance, b.edges[k].distance);
    EXPECT_EQ(a.edges[k].vector, b.edges[k].vector);
    EXPECT_EQ(a.edges[k].surface_distance, b.edges[k].surface_distance);
    EXPECT_EQ(a.edges[k].relation, b.edges[k].relation);
  }
}

TEST(Ogx, SaveLoadSaveIsByteIdentical) {
  testing::TempDir dir;
  const OctreeGraph g = sampleGraph();
  for (bool half : {true, false}) {
    const OgxOptions options{half};
    const auto file = dir / (half ? "a16.ogx" : "a32.ogx");
    saveOgx(g, file, options);
    const OctreeGraph back = loadOgx(file);
    expectSameGraph(g, back, !half);
    saveOgx(back, dir / "again.ogx", options);
    EXPECT_EQ(testing::readFileBytes(dir / "again.ogx"), testing::readFileBytes(file));
    const auto bytes = serializeOgx(g, options);
    EXPECT_EQ(std::string(bytes.begin(), bytes.end()), testing::readFileBytes(file));
  }
  EXPECT_LT(std::filesystem::file_size(dir / "a16.ogx"), std::filesystem::file_size(dir / "a32.ogx"));
  // The member shorthands use float16.
  g.save(dir / "m.ogx");
  EXPECT_EQ(testing::readFileBytes(dir / "m.ogx"), testing::readFileBytes(dir / "a16.ogx"));
  expectSameGraph(g, OctreeGraph::load(dir / "m.ogx"), false);
}

TEST(Ogx, BuildIsDeterministic) {
  EXPECT_EQ(serializeOgx(sampleGraph()), serializeOgx(sampleGraph()));
}

TEST(Ogx, HeaderLayout) {
  const OctreeGraph g = sampleGraph(8);
  const auto b = serializeOgx(g);
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  const std::uint8_t magic[8] = {0x89, 'O', 'G', 'X', '\r', '\n', 0x1A, '\n'};
  EXPECT_EQ(std::memcmp(b.data(), magic, 8), 0);
  EXPECT_EQ(u32(8), kOgxVersion);
  EXPECT_EQ(u32(12), kOgxHeaderBytes);
  EXPECT_EQ(u32(16), 1u);  // float16
  EXPECT_EQ(u32(20), 3u);
  EXPECT_EQ(u32(24), 3u);
  EXPECT_EQ(u32(28), 8u);
  EXPECT_EQ(u32(32), 8u);
  float lo_x;
  std::memcpy(&lo_x, b.data() + 36, 4);
  EXPECT_EQ(lo_x, g.bounds().min().x());
  std::uint64_t payload;
  std::memcpy(&payload, b.data() + 60, 8);
  EXPECT_EQ(payload, b.size() - kOgxHeaderBytes);
}

TEST(Ogx, StorageBreakdownAddsUpToTheFile) {
  const OctreeGraph g = sampleGraph(8);
  for (bool half : {true, false}) {
    const OgxStorage s = ogxStorage(g, {half});
    EXPECT_EQ(s.total(), serializeOgx(g, {half}).size());
    EXPECT_EQ(s.header, kOgxHeaderBytes);
    EXPECT_EQ(s.metadata, 4 + g.metadata.size());
    EXPECT_EQ(s.node_records, 60 * g.nodes.size());
    std::size_t octrees = 0, text = 0;
    for (const auto& n : g.nodes) {
      octrees += n.octree.encodedSize();
      text += n.label.size() + n.caption.size();
    }
    EXPECT_EQ(s.octrees, octrees);
    EXPECT_EQ(s.text, text);
    EXPECT_EQ(s.visual_features, g.nodes.size() * 8 * (half ? 2 : 4));
    EXPECT_EQ(s.caption_features, s.visual_features);
    EXPECT_EQ(s.edges, 32 * g.edges.size());
    EXPECT_EQ(s.toJson()["total"], s.total());
  }
}

TEST(Ogx, EmptyGraphAndNoFeaturesRoundTrip) {
  for (const OctreeGraph& g : {OctreeGraph{}, sampleGraph(0)}) {
    const auto bytes = serializeOgx(g);
    const OctreeGraph back = parseOgx(bytes, "x.ogx");
    expectSameGraph(g, back, true);
    EXPECT_EQ(serializeOgx(back), bytes);
  }
}

TEST(Ogx, RejectsWrongMagicNewerVersionAndTruncation) {
  testing::TempDir dir;
  const auto file = dir / "scene.ogx";
  const auto good = serializeOgx(sampleGraph());
  auto write = [&](const std::vector<std::uint8_t>& b) {
    testing::writeFileBytes(file, std::string(b.begin(), b.end()));
  };
  auto load = [&] { return testing::inputErrorOf([&] { loadOgx(file); }); };

  auto bad = good;
  bad[1] = 'X';
  write(bad);
  EXPECT_NE(load().find("wrong magic"), std::string::npos) << load();
  EXPECT_NE(load().find(file.string()), std::string::npos) << load();
  write({'h', 'e', 'l', 'l', 'o'});
  EXPECT_NE(load().find("wrong magic"), std::string::npos) << load();

  bad = good;
  bad[8] = kOgxVersion + 1;
  write(bad);
  EXPECT_NE(load().find("newer"), std::string::npos) << load();

  // Every truncation fails with "truncated".
  for (std::size_t n = 0; n < good.size(); n += (n < 100 ? 1 : 37)) {
    const std::string m =
        testing::inputErrorOf([&] { parseOgx(std::span(good).first(n), "cut.ogx"); });
    ASSERT_NE(m.find("truncated"), std::string::npos) << n << ": " << m;
    ASSERT_EQ(m.rfind("cut.ogx: ", 0), 0u) << m;
  }
  EXPECT_NE(testing::inputErrorOf([&] { loadOgx(dir / "missing.ogx"); }).find("missing.ogx"),
            std::string::npos);
}

TEST(Ogx, RejectsCorruptedBytes) {
  const auto good = serializeOgx(sampleGraph());
  // Any flipped payload byte fails the checksum.
  for (std::size_t at = kOgxHeaderBytes; at < good.size(); at += 97) {
    auto bad = good;
    bad[at] ^= 0x10;
    const std::string m = testing::inputErrorOf([&] { parseOgx(bad, "c.ogx"); });
    ASSERT_NE(m.find("checksum"), std::string::npos) << at << ": " << m;
  }
  auto longer = good;
  longer.push_back(0);
  EXPECT_NE(testing::inputErrorOf([&] { parseOgx(longer, "c.ogx"); }).find("after the payload"),
            std::string::npos);
  auto bad = good;
  bad[12] = 80;  // header size
  EXPECT_NE(testing::inputErrorOf([&] { parseOgx(bad, "c.ogx"); }).find("header size"), std::string::npos);
  bad = good;
  bad[8] = 0;
  EXPECT_NE(testing::inputErrorOf([&] { parseOgx(bad, "c.ogx"); }).find("version 0"), std::string::npos);
}

// A payload that passes the checksum but is inconsistent is still rejected cleanly.
TEST(Ogx, RejectsInconsistentContentWithValidChecksum) {
  OctreeGraph g = sampleGraph();
  g.edges[0].relation = RelationSet(0x8000);  // an unknown relation bit
  const auto bytes = serializeOgx(g);
  EXPECT_NE(testing::inputErrorOf([&] { parseOgx(bytes, "c.ogx"); }).find("relation bits"),
            std::string::npos);
  OctreeGraph dup = sampleGraph();
  dup.nodes[1].id = dup.nodes[0].id;
  EXPECT_NE(testing::inputErrorOf([&] { parseOgx(serializeOgx(dup), "c.ogx"); }).find("repeats id"),
            std::string::npos);
}

TEST(Ogx, WriterRejectsGraphsItCannotWrite) {
  OctreeGraph g = sampleGraph();
  std::swap(g.edges[0], g.edges[1]);
  EXPECT_THROW(serializeOgx(g), std::invalid_argument);
  g = sampleGraph();
  g.nodes[1].visual_feature.push_back(1);
  EXPECT_THROW(serializeOgx(g), std::invalid_argument);
  testing::TempDir dir;
  EXPECT_THROW(saveOgx(sampleGraph(), dir / "no" / "such" / "dir.ogx"), InputError);
}

}  // namespace
}  // namespace og
