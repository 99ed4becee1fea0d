#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/io/image_io.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "og/perception/oracle.hpp"
#include "og/perception/perception_directory.hpp"
#include "perception_fixtures.hpp"
#include "testing.hpp"

namespace og {
namespace {

using ::testing::HasSubstr;

constexpr int kW = 160, kH = 120, kCell = 40;  // 4 × 3 cells

struct Rect {
  std::uint32_t id;
  int x, y, w, h;
};

/// A frame of axis-aligned rectangles: each 40-px cell is empty, holds one rectangle (id 2c+1)
/// or a touching pair side by side (ids 2c+1, 2c+2), 3 px away from the cell border.
struct TestFrame {
  LabelImage16 image{kW, kH};
  std::vector<Rect> rects;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
};

TestFrame makeFrame(unsigned seed) {
  std::mt19937 rng(seed);
  const auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  TestFrame f;
  for (int c = 0; c < 12; ++c) {
    const int cx = (c % 4) * kCell + 3, cy = (c / 4) * kCell + 3, room = kCell - 6;  // 34 px
    const int kind = uni(0, 9);
    const auto id = static_cast<std::uint32_t>(2 * c + 1);
    if (kind < 2) continue;
    if (kind < 6) {
      const int w = uni(8, room), h = uni(8, room);
      f.rects.push_back({id, cx + uni(0, room - w), cy + uni(0, room - h), w, h});
    } else {
      const int w1 = uni(8, 17), w2 = uni(8, 17), h = uni(12, room);
      const int x = cx + uni(0, room - w1 - w2), y = cy + uni(0, room - h);
      f.rects.push_back({id, x, y, w1, h});
      f.rects.push_back({id + 1, x + w1, y, w2, h});
      f.pairs.emplace_back(id, id + 1);
    }
  }
  for (const auto& r : f.rects)
    for (int y = r.y; y < r.y + r.h; ++y)
      for (int x = r.x; x < r.x + r.w; ++x) f.image(x, y) = static_cast<std::uint16_t>(r.id);
  return f;
}

const std::vector<std::string>& words() {
  static const std::vector<std::string> w{"chair", "table", "lamp", "sofa",  "bed",   "plant",
                                          "door",  "sink",  "shelf", "desk", "pillow", "cabinet"};
  return w;
}

const std::map<std::uint32_t, std::string>& testLabels() {
  static const auto labels = [] {
    std::map<std::uint32_t, std::string> l;
    for (std::uint32_t id = 1; id <= 24; ++id) l[id] = words()[(id * 7) % words().size()];
    return l;
  }();
  return labels;
}

MaskImage regionOf(const LabelImage16& image, std::uint32_t id) {
  MaskImage m(image.width(), image.height());
  for (std::size_t i = 0; i < image.size(); ++i) m.data()[i] = image.data()[i] == id ? 1 : 0;
  return m;
}

std::map<std::uint32_t, MaskImage> regionsOf(const TestFrame& f) {
  std::map<std::uint32_t, MaskImage> out;
  for (const auto& r : f.rects) out.emplace(r.id, MaskImage(kW, kH));
  for (const auto& r : f.rects)
    for (int y = r.y; y < r.y + r.h; ++y)
      for (int x = r.x; x < r.x + r.w; ++x) out.at(r.id)(x, y) = 1;
  return out;
}

MaskImage unite(const MaskImage& a, const MaskImage& b) {
  MaskImage m = a;
  for (std::size_t i = 0; i < m.size(); ++i) m.data()[i] |= b.data()[i];
  return m;
}

double maskIou(const MaskImage& a, const MaskImage& b) {
  std::size_t inter = 0, uni = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    inter += a.data()[i] && b.data()[i];
    uni += a.data()[i] || b.data()[i];
  }
  return uni ? static_cast<double>(inter) / static_cast<double>(uni) : 0.0;
}

bool subsetOf(const MaskImage& a, const MaskImage& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a.data()[i] && !b.data()[i]) return false;
  return true;
}

/// One error switched on over the perfect oracle.
OracleConfig only(void (*set)(OracleConfig&)) {
  OracleConfig c = OracleConfig::perfect();
  c.min_object_pixels = 40;
  c.split_min_pixels = 600;
  set(c);
  return c;
}

class Oracle : public ::testing::Test {
 protected:
  static constexpr int kFrames = 200;
  HashTextEncoder encoder;
  std::vector<TestFrame> frames;
  void SetUp() override {
    for (int i = 0; i < kFrames; ++i) frames.push_back(makeFrame(1000u + static_cast<unsigned>(i)));
  }
  OraclePerception oracle(const OracleConfig& c) const {
    return OraclePerception(testLabels(), encoder, c, words());
  }
};

TEST_F(Oracle, PerfectConfigGivesExactMasksAndTrueFeatures) {
  const auto o = oracle(only([](OracleConfig&) {}));
  const auto text = encoder.encode(words());
  for (int i = 0; i < 20; ++i) {
    const auto& f = frames[static_cast<std::size_t>(i)];
    std::vector<OracleTruth> truth;
    const auto d = o.detect(f.image, std::to_string(i), &truth);
    ASSERT_EQ(d.size(), f.rects.size());
    ASSERT_EQ(truth.size(), d.size());
    for (std::size_t k = 0; k < d.size(); ++k) {
      ASSERT_EQ(truth[k].kind, OracleTruth::Kind::Object);
      const std::uint32_t id = truth[k].instances.at(0);
      EXPECT_EQ(d.masks[k], regionOf(f.image, id));
      EXPECT_EQ(d.scores[k], 1.0f);
      const std::size_t cls = (id * 7) % words().size();
      EXPECT_NEAR(dot(d.features.row(k), text.row(cls)), 1.0f, 1e-5f);
      EXPECT_THAT(d.captions[k], HasSubstr(words()[cls]));
      EXPECT_NEAR(dot(d.caption_features.row(k), encoder.encode({d.captions[k]}).row(0)), 1.0f,
                  1e-5f);
    }
  }
}

TEST_F(Oracle, MissRateMatchesConfig) {
  const auto o = oracle(only([](OracleConfig& c) { c.miss_rate = 0.2; }));
  std::size_t objects = 0, found = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto d = o.detect(frames[i].image, std::to_string(i));
    objects += frames[i].rects.size();
    const auto regions = regionsOf(frames[i]);
    for (const auto& r : frames[i].rects)
      for (const auto& m : d.masks) found += m == regions.at(r.id);
  }
  const double miss = 1.0 - static_cast<double>(found) / static_cast<double>(objects);
  std::printf("[ measured ] miss rate %.3f (configured 0.20, %zu objects)\n", miss, objects);
  EXPECT_NEAR(miss, 0.2, 0.03);
}

TEST_F(Oracle, SplitRateAndPartsMatchConfig) {
  const auto o = oracle(only([](OracleConfig& c) {
    c.split_rate = 0.3;
    c.split_min_pixels = 300;
  }));
  std::size_t large = 0, split = 0, three = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto d = o.detect(frames[i].image, std::to_string(i));
    const auto regions = regionsOf(frames[i]);
    for (const auto& r : frames[i].rects) {
      const MaskImage& region = regions.at(r.id);
      std::vector<const MaskImage*> inside;
      for (const auto& m : d.masks)
        if (subsetOf(m, region)) inside.push_back(&m);
      if (r.w * r.h < 300) {
        EXPECT_EQ(inside.size(), 1u);
        continue;
      }
      ++large;
      ASSERT_GE(inside.size(), 1u);
      if (inside.size() == 1) {
        EXPECT_EQ(*inside[0], region);
        continue;
      }
      ++split;
      three += inside.size() == 3;
      EXPECT_LE(inside.size(), 3u);
      MaskImage all(kW, kH);
      std::size_t total = 0;
      for (const auto* m : inside) {
        all = unite(all, *m);
        total += testing::maskArea(*m);
        EXPECT_GT(testing::maskArea(*m), testing::maskArea(region) / 10);  // parts are slabs of similar size
      }
      EXPECT_EQ(all, region);            // parts cover the object
      EXPECT_EQ(total, testing::maskArea(region));    // and do not overlap
    }
  }
  const double rate = static_cast<double>(split) / static_cast<double>(large);
  std::printf("[ measured ] split rate %.3f (configured 0.30, %zu large objects), 3-way %.2f\n",
              rate, large, static_cast<double>(three) / static_cast<double>(split));
  EXPECT_GT(large, 800u);
  EXPECT_NEAR(rate, 0.3, 0.05);
  EXPECT_NEAR(static_cast<double>(three) / static_cast<double>(split), 0.5, 0.12);
}

TEST_F(Oracle, MergeRateMatchesConfig) {
  const auto o = oracle(only([](OracleConfig& c) { c.merge_rate = 0.25; }));
  std::size_t pairs = 0, merged = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::vector<OracleTruth> truth;
    const auto d = o.detect(frames[i].image, std::to_string(i), &truth);
    for (const auto& [a, b] : frames[i].pairs) {
      ++pairs;
      const auto regions = regionsOf(frames[i]);
      const MaskImage both = unite(regions.at(a), regions.at(b));
      for (const auto& m : d.masks) merged += m == both;
    }
    for (const auto& t : truth)
      if (t.kind == OracleTruth::Kind::Merged) {
        EXPECT_EQ(t.instances.size(), 2u);
        EXPECT_EQ(t.instances[1], t.instances[0] + 1);  // only touching neighbours merge
      }
  }
  const double rate = static_cast<double>(merged) / static_cast<double>(pairs);
  std::printf("[ measured ] merge rate %.3f (configured 0.25, %zu touching pairs)\n", rate, pairs);
  EXPECT_GT(pairs, 400u);
  EXPECT_NEAR(rate, 0.25, 0.05);
}

TEST_F(Oracle, SpuriousRateMatchesConfig) {
  const auto o = oracle(only([](OracleConfig& c) { c.spurious_rate = 0.8; }));
  std::size_t spurious = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::vector<OracleTruth> truth;
    const auto d = o.detect(frames[i].image, std::to_string(i), &truth);
    const auto regions = regionsOf(frames[i]);
    for (std::size_t k = 0; k < d.size(); ++k) {
      bool is_object = false;
      for (const auto& [id, region] : regions) is_object |= d.masks[k] == region;
      if (is_object) continue;
      ++spurious;
      EXPECT_EQ(truth[k].kind, OracleTruth::Kind::Spurious);
      EXPECT_LE(testing::maskArea(d.masks[k]), 3100u);
      EXPECT_GE(d.scores[k], 0.3f);
      EXPECT_LE(d.scores[k], 0.9f);
    }
  }
  const double rate = static_cast<double>(spurious) / kFrames;
  std::printf("[ measured ] spurious masks per frame %.3f (configured 0.80)\n", rate);
  EXPECT_NEAR(rate, 0.8, 0.2);
}

TEST_F(Oracle, BoundaryShiftIsUniformErosionOrDilation) {
  const auto o = oracle(only([](OracleConfig& c) { c.max_boundary_shift = 2; }));
  std::map<int, int> shifts;
  for (std::size_t i = 0; i < 60; ++i) {
    const auto d = o.detect(frames[i].image, std::to_string(i));
    ASSERT_EQ(d.size(), frames[i].rects.size());
    for (std::size_t k = 0; k < d.size(); ++k) {
      // Each mask is its rectangle grown or shrunk by r ∈ [−2, 2] on every side.
      int r_found = 99;
      for (const auto& rect : frames[i].rects)
        for (int r = -2; r <= 2; ++r) {
          MaskImage expected(kW, kH);
          for (int y = rect.y - r; y < rect.y + rect.h + r; ++y)
            for (int x = rect.x - r; x < rect.x + rect.w + r; ++x) expected(x, y) = 1;
          if (expected == d.masks[k]) r_found = r;
        }
      ASSERT_NE(r_found, 99) << "mask " << k << " of frame " << i << " is no shifted rectangle";
      ++shifts[r_found];
    }
  }
  int total = 0;
  for (auto [r, n] : shifts) total += n;
  for (int r = -2; r <= 2; ++r) EXPECT_NEAR(shifts[r] / static_cast<double>(total), 0.2, 0.05) << r;
}

TEST_F(Oracle, BoundaryJitterFlipsTheConfiguredShareOfBoundaryPixels) {
  const auto o = oracle(only([](OracleConfig& c) { c.boundary_jitter = 0.3; }));
  std::size_t flipped = 0, boundary = 0;
  for (std::size_t i = 0; i < 60; ++i) {
    std::vector<OracleTruth> truth;
    const auto d = o.detect(frames[i].image, std::to_string(i), &truth);
    for (std::size_t k = 0; k < d.size(); ++k) {
      const Rect* rect = nullptr;
      for (const auto& r : frames[i].rects)
        if (r.id == truth[k].instances.at(0)) rect = &r;
      ASSERT_NE(rect, nullptr);
      const MaskImage region = regionOf(frames[i].image, rect->id);
      for (std::size_t p = 0; p < region.size(); ++p) flipped += region.data()[p] != d.masks[k].data()[p];
      boundary += static_cast<std::size_t>(4 * rect->w + 4 * rect->h - 4);  // inner + outer ring
    }
  }
  const double share = static_cast<double>(flipped) / static_cast<double>(boundary);
  std::printf("[ measured ] boundary jitter %.3f (configured 0.30)\n", share);
  EXPECT_NEAR(share, 0.3, 0.02);
}

TEST_F(Oracle, DefaultErrorModelRatesAndFeatureCosines) {
  OracleConfig c;  // the defaults, on frames of a smaller size than real ones
  c.min_object_pixels = 40;
  c.split_min_pixels = 600;
  c.spurious_max_pixels = 600;
  const auto o = oracle(c);
  const auto text = encoder.encode(words());
  std::size_t objects = 0, detected_objects = 0, low = 0, true_dets = 0, confused = 0,
              confused_ok = 0, kinds[4] = {0, 0, 0, 0};
  double iou_sum = 0;
  std::size_t iou_n = 0;
  std::map<std::uint32_t, std::vector<std::vector<float>>> per_object;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    std::vector<OracleTruth> truth;
    const auto d = o.detect(frames[i].image, std::to_string(i), &truth);
    objects += frames[i].rects.size();
    const auto regions = regionsOf(frames[i]);
    std::set<std::uint32_t> seen;
    for (std::size_t k = 0; k < d.size(); ++k) {
      const auto& t = truth[k];
      ++kinds[static_cast<int>(t.kind)];
      EXPECT_GE(d.scores[k], 0.0f);
      EXPECT_LE(d.scores[k], 1.0f);
      EXPECT_NEAR(norm(d.features.row(k)), 1.0f, 1e-5f);
      if (t.kind == OracleTruth::Kind::Spurious) continue;
      ++true_dets;
      low += d.scores[k] < 0.5f;
      for (auto id : t.instances) seen.insert(id);
      if (t.kind != OracleTruth::Kind::Object) continue;
      const std::uint32_t id = t.instances[0];
      iou_sum += maskIou(d.masks[k], regions.at(id));
      ++iou_n;
      // nearest vocabulary text = the class shown; confusions are similar classes
      std::size_t best = 0;
      for (std::size_t w = 1; w < words().size(); ++w)
        if (dot(d.features.row(k), text.row(w)) > dot(d.features.row(k), text.row(best))) best = w;
      const std::string& true_class = testLabels().at(id);
      EXPECT_EQ(words()[best], t.shown_class);
      if (t.confused) {
        ++confused;
        const auto similar = o.similarClasses(true_class);
        confused_ok += std::find(similar.begin(), similar.end(), t.shown_class) != similar.end();
      } else {
        EXPECT_EQ(t.shown_class, true_class);
        per_object[id].emplace_back(d.features.row(k).begin(), d.features.row(k).end());
      }
    }
    detected_objects += seen.size();
  }
  double same_sum = 0, other_sum = 0;
  std::size_t same_n = 0, other_n = 0, above_09 = 0, below_085 = 0;
  std::vector<std::pair<std::uint32_t, const std::vector<float>*>> all;
  for (const auto& [id, fs] : per_object)
    for (std::size_t a = 0; a < fs.size(); ++a) {
      for (std::size_t b = a + 1; b < fs.size() && b < a + 8; ++b) {
        const float v = dot(fs[a], fs[b]);
        same_sum += v;
        above_09 += v >= 0.9f;
        below_085 += v < 0.85f;
        ++same_n;
      }
      if (a < 4) all.emplace_back(id, &fs[a]);
    }
  for (std::size_t a = 0; a < all.size(); ++a)
    for (std::size_t b = a + 1; b < all.size(); ++b)
      if (all[a].first != all[b].first &&
          testLabels().at(all[a].first) == testLabels().at(all[b].first)) {
        other_sum += dot(*all[a].second, *all[b].second);
        ++other_n;
      }
  const double same = same_sum / static_cast<double>(same_n);
  const double other = other_sum / static_cast<double>(other_n);
  // Two detections with noise factors f1, f2: cos = |b|² g(f1) g(f2), g(f) = 1/√(|b|² + Dσ²f²),
  // |b|² = 1 + Dσ_o²; f is log-uniform, so the mean is |b|² E[g]² (E[g]² for two objects).
  const double D = 512, base2 = 1 + D * c.instance_noise * c.instance_noise;
  const double ls = std::log(c.feature_noise_spread);
  double eg = 0;
  for (int k = 0; k < 1000; ++k) {
    const double f = std::exp(-ls + 2 * ls * (k + 0.5) / 1000);
    eg += 1.0 / std::sqrt(base2 + D * std::pow(c.feature_noise * f, 2)) / 1000;
  }
  const double predicted = base2 * eg * eg, predicted_other = eg * eg;
  const double miss = 1.0 - static_cast<double>(detected_objects) / static_cast<double>(objects);
  std::printf(
      "[ measured ] defaults: objects missed %.3f, low scores %.3f, confused %.3f, object-mask "
      "IoU %.3f; per frame: %.2f objects %.2f parts %.2f merged %.2f spurious\n",
      miss, static_cast<double>(low) / static_cast<double>(true_dets),
      static_cast<double>(confused) / static_cast<double>(kinds[0]),
      iou_sum / static_cast<double>(iou_n), kinds[0] / 200.0, kinds[1] / 200.0, kinds[2] / 200.0,
      kinds[3] / 200.0);
  const double share_09 = static_cast<double>(above_09) / static_cast<double>(same_n);
  const double share_085 = static_cast<double>(below_085) / static_cast<double>(same_n);
  std::printf("[ measured ] intra-object feature cosine %.4f (predicted %.4f; %.2f of pairs >= 0.9, "
              "%.2f < 0.85), same class other object %.4f (predicted %.4f)\n",
              same, predicted, share_09, share_085, other, predicted_other);
  EXPECT_GT(share_09, 0.25);  // a spread like real views', not one value
  EXPECT_LT(share_09, 0.6);
  EXPECT_GT(share_085, 0.05);
  EXPECT_LT(share_085, 0.3);
  EXPECT_NEAR(same, predicted, 0.01);
  EXPECT_NEAR(other, predicted_other, 0.015);
  EXPECT_GT(same, other + 0.02);  // detections of one object agree more than two chairs do
  EXPECT_NEAR(miss, 0.10, 0.03);  // merges and splits do not lose objects
  EXPECT_NEAR(static_cast<double>(low) / static_cast<double>(true_dets), 0.05, 0.015);
  EXPECT_NEAR(static_cast<double>(confused) / static_cast<double>(kinds[0]), 0.10, 0.03);
  EXPECT_EQ(confused_ok, confused);
  EXPECT_GT(iou_sum / static_cast<double>(iou_n), 0.7);
  EXPECT_NEAR(kinds[3] / 200.0, 0.5, 0.15);
}

TEST_F(Oracle, SameSeedSameOutputOtherSeedOtherOutput) {
  OracleConfig c;
  c.min_object_pixels = 40;
  c.split_min_pixels = 600;
  const auto a = oracle(c), b = oracle(c);
  c.seed = 1;
  const auto other = oracle(c);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    const auto da = a.detect(frames[i].image, std::to_string(i));
    const auto db = b.detect(frames[i].image, std::to_string(i));
    a.detect(frames[9 - i].image, "x");  // no hidden state between calls
    const auto again = a.detect(frames[i].image, std::to_string(i));
    for (const auto* d : {&db, &again}) {
      ASSERT_EQ(da.size(), d->size());
      for (std::size_t k = 0; k < da.size(); ++k) EXPECT_EQ(da.masks[k], d->masks[k]);
      EXPECT_EQ(da.scores, d->scores);
      EXPECT_EQ(da.features, d->features);
      EXPECT_EQ(da.captions, d->captions);
      EXPECT_EQ(da.caption_features, d->caption_features);
    }
    const auto dother = other.detect(frames[i].image, std::to_string(i));
    differ += dother.scores != da.scores;
  }
  EXPECT_GE(differ, 9u);
}

TEST_F(Oracle, ExtractGivesTheMajorityInstanceFeature) {
  OracleConfig config;
  config.confusion_rate = 0.0;  // so that the two features below differ by noise only
  const auto o = oracle(config);
  const auto& f = frames[0];
  const Rect& r = f.rects.at(0);
  MaskImage mask = regionOf(f.image, r.id);
  const auto text = encoder.encode({testLabels().at(r.id)});
  const auto a = o.extract(f.image, "0", mask);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->visual.size(), 512u);
  EXPECT_NEAR(norm(a->visual), 1.0f, 1e-5f);
  EXPECT_FALSE(a->caption.empty());
  EXPECT_EQ(a->caption_feature.size(), 512u);
  const auto b = o.extract(f.image, "0", mask);
  EXPECT_EQ(a->visual, b->visual);  // deterministic
  EXPECT_EQ(a->caption, b->caption);
  mask(r.x + r.w + 1, r.y) = 1;      // another mask → other noise
  const auto c = o.extract(f.image, "0", mask);
  EXPECT_NE(a->visual, c->visual);
  EXPECT_GT(dot(a->visual, c->visual), 0.8f);
  MaskImage background(kW, kH);
  background(0, 0) = 1;
  EXPECT_FALSE(o.extract(f.image, "0", background).has_value());
  EXPECT_TRUE(o.canExtract());
  EXPECT_THROW(o.extract(f.image, "0", MaskImage(3, 3)), InputError);
}

// One batched call per frame (the instance image read once) gives each mask's extract().
TEST_F(Oracle, ExtractBatchEqualsExtractPerMask) {
  testing::TempDir dir;
  const auto& f = frames[0];
  writePng(dir / "0.png", f.image);
  OraclePerception o(testLabels(), encoder, OracleConfig{}, words(), dir.path());
  Frame frame;
  frame.id = "0";
  frame.depth = DepthImage(kW, kH, 1.0f);
  std::vector<MaskImage> masks;
  for (const Rect& r : f.rects) masks.push_back(regionOf(f.image, r.id));
  MaskImage background(kW, kH);
  background(0, 0) = 1;
  masks.push_back(background);
  const auto batch = o.extractBatch(frame, masks);
  ASSERT_EQ(batch.size(), masks.size());
  for (std::size_t k = 0; k < masks.size(); ++k) {
    const auto one = o.extract(frame, masks[k]);
    ASSERT_EQ(batch[k].has_value(), one.has_value()) << k;
    if (!one) continue;
    EXPECT_EQ(batch[k]->visual, one->visual);
    EXPECT_EQ(batch[k]->caption, one->caption);
  }
  EXPECT_FALSE(batch.back().has_value());
  EXPECT_TRUE(o.extractBatch(frame, {}).empty());
}

TEST_F(Oracle, UnknownInstanceIdAndBadConfigAreErrors) {
  LabelImage16 image(8, 8);
  image(1, 1) = 99;
  const auto o = oracle(OracleConfig{});
  try {
    o.detect(image, "4");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("instance id 99"));
  }
  OracleConfig bad;
  bad.miss_rate = 1.5;
  EXPECT_THROW(oracle(bad), InputError);
  EXPECT_THROW(loadConfig<OracleConfig>(nlohmann::json{{"miss_rat", 0.1}}, "o.json"), InputError);
  EXPECT_EQ(loadConfig<OracleConfig>(nlohmann::json{{"miss_rate", 0.3}}, "o.json").miss_rate, 0.3);
}

TEST(OracleVocabulary, ConfusionCandidatesAreTheMostSimilarClasses) {
  HashTextEncoder encoder;
  OracleConfig c;
  c.confusion_top_k = 2;
  const OraclePerception o({{1, "chair"}}, encoder, c,
                           {"table", "office chair", "lamp", "chair", "folding chair", "bed"});
  EXPECT_EQ(o.vocabulary().size(), 6u);
  const auto similar = o.similarClasses("chair");
  ASSERT_EQ(similar.size(), 2u);
  EXPECT_THAT(similar, ::testing::UnorderedElementsAre("office chair", "folding chair"));
}

// ---------------------------------------------------------------------------------------------

void writeScan(const std::filesystem::path& scan, int frames, bool with_unknown_label) {
  std::filesystem::create_directories(scan / "instance");
  std::filesystem::create_directories(scan / "gt");
  for (int i = 0; i < frames; ++i) writePng(scan / "instance" / (std::to_string(i) + ".png"), makeFrame(static_cast<unsigned>(i)).image);
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& [id, label] : testLabels())
    if (!with_unknown_label || id != 3) objects.push_back({{"id", id}, {"label", label}, {"class_id", 2}});
  std::ofstream(scan / "gt" / "objects.json") << nlohmann::json{{"scene", "t"}, {"objects", objects}}.dump();
}

TEST(OracleScan, WritesPerceptionFilesThatPerceptionDirectoryReads) {
  testing::TempDir dir;
  const auto scan = dir / "scan";
  writeScan(scan, 12, false);
  HashTextEncoder encoder;
  OracleConfig c;
  c.min_object_pixels = 40;
  const OracleSummary s = writeOraclePerception(scan, c, encoder);
  EXPECT_EQ(s.frames, 12u);
  EXPECT_EQ(s.encoder, "hash-512");
  EXPECT_TRUE(std::filesystem::exists(scan / "perception" / "11.npz"));
  const auto info = loadJsonFile(scan / "perception" / "oracle.json");
  EXPECT_EQ(info["encoder"], "hash-512");
  EXPECT_EQ(info["config"]["min_object_pixels"], 40);

  auto oracle = OraclePerception::fromScan(scan, encoder, c);
  PerceptionDirectory files(scan / "perception");
  std::size_t total = 0;
  for (int i = 0; i < 12; ++i) {
    Frame frame;
    frame.id = std::to_string(i);
    frame.depth = DepthImage(kW, kH);
    const auto expected = oracle.detect(frame);
    const auto got = files.detect(frame);
    ASSERT_EQ(expected.size(), got.size());
    total += got.size();
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(expected.masks[k], got.masks[k]);
      EXPECT_GT(dot(expected.features.row(k), got.features.row(k)), 0.9999f);  // float16
      EXPECT_GT(dot(expected.caption_features.row(k), got.caption_features.row(k)), 0.9999f);
    }
    EXPECT_EQ(expected.scores, got.scores);
    EXPECT_EQ(expected.captions, got.captions);
  }
  EXPECT_EQ(total, s.detections);
  // Re-running replaces the folder with identical bytes.
  const std::string before = testing::readFileBytes(scan / "perception" / "5.npz");
  writeOraclePerception(scan, c, encoder);
  EXPECT_EQ(testing::readFileBytes(scan / "perception" / "5.npz"), before);
}

TEST(OracleScan, ProblemsLeaveNoPerceptionFolder) {
  testing::TempDir dir;
  const auto scan = dir / "scan";
  writeScan(scan, 3, true);  // id 3 appears in the images but not in objects.json
  HashTextEncoder encoder;
  try {
    writeOraclePerception(scan, OracleConfig{}, encoder);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("instance id 3"));
    EXPECT_THAT(e.what(), HasSubstr(".png"));
  }
  EXPECT_FALSE(std::filesystem::exists(scan / "perception"));
  for (const auto& entry : std::filesystem::directory_iterator(scan))
    EXPECT_THAT(entry.path().filename().string(), ::testing::Not(HasSubstr("perception")));
  std::ofstream(scan / "gt" / "objects.json") << R"({"objects":[{"id":1}]})";
  EXPECT_THROW(writeOraclePerception(scan, OracleConfig{}, encoder), InputError);
  std::filesystem::remove(scan / "gt" / "objects.json");
  EXPECT_THROW(writeOraclePerception(scan, OracleConfig{}, encoder), InputError);
}

}  // namespace
}  // namespace og
