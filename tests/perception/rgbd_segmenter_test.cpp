// The built-in RGB-D segmenter on analytic frames and on livingroom1-micro.
#include "og/perception/rgbd_segmenter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/io/dataset.hpp"
#include "perception_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

constexpr int kImageW = 320, kImageH = 240;

Intrinsics camera() { return {262.5, 262.5, 159.5, 119.5, kImageW, kImageH}; }

/// Small deterministic noise in [-1, 1] per pixel and channel.
float noise(int x, int y, int c) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^
                    static_cast<std::uint32_t>(y) * 19349663u ^
                    static_cast<std::uint32_t>(c) * 83492791u;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return static_cast<float>(h % 2001u) / 1000.0f - 1.0f;
}

std::uint8_t clamp8(float v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0f, 255.0f)); }

/// A frame whose depth and colour come from per-pixel functions, with ±3 colour levels and
/// ±1 mm depth noise.
Frame syntheticFrame(const std::function<float(int, int)>& depth,
                const std::function<Rgb8(int, int)>& colour) {
  Frame f;
  f.id = "synthetic";
  f.K = camera();
  f.depth = DepthImage(kImageW, kImageH, 0.0f);
  f.color = ColorImage(kImageW, kImageH);
  for (int y = 0; y < kImageH; ++y)
    for (int x = 0; x < kImageW; ++x) {
      const float d = depth(x, y);
      f.depth(x, y) = d > 0 ? d + 0.001f * noise(x, y, 3) : 0.0f;
      const Rgb8 c = colour(x, y);
      f.color(x, y) = {clamp8(c.r + 3 * noise(x, y, 0)), clamp8(c.g + 3 * noise(x, y, 1)),
                       clamp8(c.b + 3 * noise(x, y, 2))};
    }
  return f;
}

MaskImage rectMask(int x0, int y0, int x1, int y1) {
  MaskImage m(kImageW, kImageH, 0);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) m(x, y) = 1;
  return m;
}

double iou(const MaskImage& a, const MaskImage& b) {
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    inter += a.pixels()[i] && b.pixels()[i];
    uni += a.pixels()[i] || b.pixels()[i];
  }
  return uni ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
}

double bestIou(const SegmentedMasks& s, const MaskImage& target) {
  double best = 0;
  for (const auto& m : s.masks) best = std::max(best, iou(m, target));
  return best;
}

// Box A: x 40..120, y 60..180 at 1.5 m; box B: x 180..280, y 40..140 at 2.2 m; wall at 3 m.
const MaskImage kBoxA = rectMask(40, 60, 120, 180);
const MaskImage kBoxB = rectMask(180, 40, 280, 140);

Frame twoBoxes(bool colour_differs = false) {
  return syntheticFrame(
      [](int x, int y) {
        if (kBoxA(x, y)) return 1.5f;
        if (kBoxB(x, y)) return 2.2f;
        return 3.0f;
      },
      [colour_differs](int x, int y) {
        if (colour_differs && kBoxA(x, y)) return Rgb8{200, 60, 50};
        return Rgb8{128, 128, 128};  // one colour: only depth separates them
      });
}

TEST(RgbdSegmenter, TwoBoxesBeforeAWallGiveTheBoxMasks) {
  RgbdSegmenter seg;
  const SegmentedMasks s = seg.segment(twoBoxes());
  // The wall is 74 % of the valid pixels, above max_mask_fraction (0.6): dropped.
  ASSERT_EQ(s.size(), 2u);
  ASSERT_EQ(s.scores.size(), 2u);
  // Descending area: B (10 000 px) then A (9 600 px).
  EXPECT_GE(iou(s.masks[0], kBoxB), 0.9);
  EXPECT_GE(iou(s.masks[1], kBoxA), 0.9);
  for (float score : s.scores) {
    EXPECT_GE(score, 0.5f);
    EXPECT_LE(score, 1.0f);
  }
}

TEST(RgbdSegmenter, TwoBoxesAndTheWallWhenLargeMasksAreKept) {
  RgbdSegmenterConfig c;
  c.max_mask_fraction = 1.0;
  for (int downsample : {1, 2}) {
    c.downsample = downsample;
    RgbdSegmenter seg(c);
    const SegmentedMasks s = seg.segment(twoBoxes());
    ASSERT_EQ(s.size(), 3u) << "downsample " << downsample;
    MaskImage wall(kImageW, kImageH, 1);
    for (std::size_t i = 0; i < wall.size(); ++i)
      wall.pixels()[i] = !kBoxA.pixels()[i] && !kBoxB.pixels()[i];
    EXPECT_GE(iou(s.masks[0], wall), 0.9);
    EXPECT_GE(iou(s.masks[1], kBoxB), 0.9);
    EXPECT_GE(iou(s.masks[2], kBoxA), 0.9);
    // A partition of the valid pixels: no pixel in two masks.
    for (std::size_t i = 0; i < wall.size(); ++i)
      EXPECT_LE(s.masks[0].pixels()[i] + s.masks[1].pixels()[i] + s.masks[2].pixels()[i], 1);
  }
}

TEST(RgbdSegmenter, TiltedPlaneWithAColourEdgeSplitsAtTheEdgeOnly) {
  // A floor-like plane seen at a slant (1/depth is linear in the pixel row): 3 m at the top,
  // 1 m at the bottom.
  const auto plane = [](int, int y) {
    return 1.0f / (1.0f / 3.0f + (2.0f / 3.0f) * static_cast<float>(y) / kImageH);
  };
  const Frame edge = syntheticFrame(plane, [](int x, int) {
    return x < kImageW / 2 ? Rgb8{180, 40, 40} : Rgb8{40, 60, 180};
  });
  RgbdSegmenter seg;
  const SegmentedMasks s = seg.segment(edge);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_GE(bestIou(s, rectMask(0, 0, kImageW / 2, kImageH)), 0.9);
  EXPECT_GE(bestIou(s, rectMask(kImageW / 2, 0, kImageW, kImageH)), 0.9);

  // The same plane in one colour stays one region: slant alone is no boundary.
  RgbdSegmenterConfig keep_all;
  keep_all.max_mask_fraction = 1.0;
  const Frame uniform = syntheticFrame(plane, [](int, int) { return Rgb8{90, 140, 90}; });
  const SegmentedMasks one = RgbdSegmenter(keep_all).segment(uniform);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(testing::maskArea(one.masks[0]), static_cast<std::size_t>(kImageW * kImageH));
}

TEST(RgbdSegmenter, ColourAloneSeparatesABoxOnTheWallPlane) {
  // Box A painted red but at the wall's depth: a colour-only boundary.
  const Frame f = syntheticFrame([](int, int) { return 3.0f; }, [](int x, int y) {
    return kBoxA(x, y) ? Rgb8{200, 60, 50} : Rgb8{128, 128, 128};
  });
  const SegmentedMasks s = RgbdSegmenter().segment(f);
  ASSERT_EQ(s.size(), 1u);  // the wall (96 % of the pixels) is dropped
  EXPECT_GE(iou(s.masks[0], kBoxA), 0.9);
}

TEST(RgbdSegmenter, EmptyAndZeroDepthFramesGiveNoMasks) {
  RgbdSegmenter seg;
  EXPECT_EQ(seg.segment(Frame{}).size(), 0u);
  const Frame zero =
      syntheticFrame([](int, int) { return 0.0f; }, [](int, int) { return Rgb8{1, 2, 3}; });
  const SegmentedMasks s = seg.segment(zero);
  EXPECT_EQ(s.size(), 0u);
  EXPECT_EQ(s.scores.size(), 0u);
  // Depth beyond max_depth counts as missing.
  RgbdSegmenterConfig near;
  near.max_depth = 1.0;
  EXPECT_EQ(RgbdSegmenter(near).segment(twoBoxes()).size(), 0u);
}

TEST(RgbdSegmenter, PixelsWithoutDepthBelongToNoMask) {
  Frame f = twoBoxes();
  // A hole in box A and a missing column through everything.
  for (int y = 100; y < 140; ++y)
    for (int x = 60; x < 100; ++x) f.depth(x, y) = 0.0f;
  for (int y = 0; y < kImageH; ++y) f.depth(150, y) = 0.0f;
  RgbdSegmenterConfig c;
  c.max_mask_fraction = 1.0;
  const SegmentedMasks s = RgbdSegmenter(c).segment(f);
  ASSERT_GE(s.size(), 3u);
  for (const auto& m : s.masks)
    for (int y = 0; y < kImageH; ++y)
      for (int x = 0; x < kImageW; ++x)
        if (m(x, y)) {
          ASSERT_GT(f.depth(x, y), 0.0f) << x << "," << y;
        }
  MaskImage holed_a = kBoxA;
  for (int y = 100; y < 140; ++y)
    for (int x = 60; x < 100; ++x) holed_a(x, y) = 0;
  EXPECT_GE(bestIou(s, holed_a), 0.9);
}

TEST(RgbdSegmenter, IsDeterministic) {
  const Frame f = twoBoxes(true);
  RgbdSegmenter a, b;
  const SegmentedMasks s1 = a.segment(f), s2 = a.segment(f), s3 = b.segment(f);
  ASSERT_EQ(s1.size(), s2.size());
  ASSERT_EQ(s1.size(), s3.size());
  for (std::size_t i = 0; i < s1.size(); ++i) {
    EXPECT_EQ(s1.masks[i], s2.masks[i]);
    EXPECT_EQ(s1.masks[i], s3.masks[i]);
    EXPECT_EQ(s1.scores[i], s3.scores[i]);
  }
  // label() numbers regions as segment() orders masks.
  std::vector<float> scores;
  const RegionLabels labels = a.label(f, &scores);
  ASSERT_EQ(labels.count, s1.size());
  EXPECT_EQ(scores, s1.scores);
  for (std::size_t i = 0; i < labels.labels.size(); ++i) {
    const std::uint32_t l = labels.labels.pixels()[i];
    for (std::size_t m = 0; m < s1.size(); ++m)
      EXPECT_EQ(s1.masks[m].pixels()[i], l == m + 1 ? 1 : 0);
  }
}

TEST(RgbdSegmenter, RejectsBadFramesAndConfigs) {
  Frame f = twoBoxes();
  f.color = ColorImage(10, 10);
  EXPECT_THROW(RgbdSegmenter().segment(f), InputError);
  Frame g = twoBoxes();
  g.K.fx = 0;
  EXPECT_THROW(RgbdSegmenter().segment(g), InputError);

  RgbdSegmenterConfig bad;
  bad.downsample = 0;
  EXPECT_THROW(RgbdSegmenter{bad}, InputError);
  EXPECT_THROW(loadConfig<RgbdSegmenterConfig>(nlohmann::json{{"k", -1.0}}, "seg.json"),
               InputError);
  EXPECT_THROW(loadConfig<RgbdSegmenterConfig>(nlohmann::json{{"kk", 1.0}}, "seg.json"),
               InputError);
  const auto ok = loadConfig<RgbdSegmenterConfig>(nlohmann::json{{"k", 80.0}}, "seg.json");
  EXPECT_EQ(ok.k, 80.0);
  EXPECT_EQ(ok.downsample, RgbdSegmenterConfig{}.downsample);
}

TEST(RgbdSegmenter, WithoutColourUsesGeometryOnly) {
  Frame f = twoBoxes();
  f.color = ColorImage();
  const SegmentedMasks s = RgbdSegmenter().segment(f);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_GE(iou(s.masks[0], kBoxB), 0.9);
  EXPECT_GE(iou(s.masks[1], kBoxA), 0.9);
}

TEST(RgbdSegmenter, OverlayColoursMaskPixelsOnly) {
  const ColorImage image(kImageW, kImageH, Rgb8{10, 20, 30});
  const ColorImage out = overlayMasks(image, {kBoxA, kBoxB}, 0.5);
  EXPECT_EQ(out(0, 0), image(0, 0));                  // outside
  EXPECT_NE(out(80, 120), image(80, 120));            // inside A
  EXPECT_NE(out(80, 120), out(230, 90));              // A and B differ in colour
  EXPECT_EQ(out(40, 100), out(119, 100));             // A's outline has one colour
  EXPECT_THROW(overlayMasks(image, {MaskImage(5, 5)}), InputError);
}

TEST(RgbdSegmenter, LivingRoomFramesGiveObjectLevelMasks) {
  OG_REQUIRE_DATA("livingroom1-micro");
  DatasetOptions options;
  options.stride = 100;  // frames 0, 100, 200
  const auto dataset = openDataset(testing::dataDir() / "livingroom1-micro", options);
  ASSERT_EQ(dataset->frameCount(), 3u);
  const RgbdSegmenterConfig config;
  RgbdSegmenter seg(config);
  for (std::size_t i = 0; i < dataset->frameCount(); ++i) {
    const Frame f = dataset->frame(i);
    const SegmentedMasks s = seg.segment(f);
    std::size_t valid = 0;
    for (float d : f.depth.pixels()) valid += d > 0;
    ASSERT_GT(valid, 0u);
    // Measured 13..19 masks on these frames.
    EXPECT_GE(s.size(), 8u) << "frame " << f.id;
    EXPECT_LE(s.size(), 40u) << "frame " << f.id;
    ASSERT_EQ(s.scores.size(), s.size());
    std::vector<std::uint8_t> used(f.depth.size(), 0);
    std::size_t covered = 0, confident = 0;
    for (std::size_t m = 0; m < s.size(); ++m) {
      const std::size_t a = testing::maskArea(s.masks[m]);
      EXPECT_GE(a, static_cast<std::size_t>(config.min_mask_area));
      EXPECT_LE(static_cast<double>(a), config.max_mask_fraction * static_cast<double>(valid));
      if (m > 0) {
        EXPECT_LE(a, testing::maskArea(s.masks[m - 1]));  // descending area
      }
      EXPECT_GE(s.scores[m], 0.0f);
      EXPECT_LE(s.scores[m], 1.0f);
      confident += s.scores[m] >= 0.5f;
      for (std::size_t p = 0; p < used.size(); ++p) {
        if (!s.masks[m].pixels()[p]) continue;
        ASSERT_EQ(used[p], 0) << "masks overlap";
        ASSERT_GT(f.depth.pixels()[p], 0.0f);
        used[p] = 1;
        ++covered;
      }
    }
    // Most valid pixels are in some mask (measured ≥ 0.99), most masks pass the 0.5 score cut.
    EXPECT_GE(static_cast<double>(covered) / static_cast<double>(valid), 0.8) << "frame " << f.id;
    EXPECT_GE(confident * 10, s.size() * 8) << "frame " << f.id;
  }
}

}  // namespace
}  // namespace og
