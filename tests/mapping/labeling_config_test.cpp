#include <gtest/gtest.h>

#include <cmath>

#include "mapping_fixtures.hpp"
#include "og/core/error.hpp"
#include "og/mapping/instance_map.hpp"
#include "og/mapping/labeling.hpp"
#include "og/mapping/mapping_config.hpp"

namespace og {
namespace {

using testing::rowsOf;

std::vector<double> softmax(std::vector<double> z) {
  double s = 0;
  for (double& x : z) s += (x = std::exp(x));
  for (double& x : z) x /= s;
  return z;
}

Vocabulary vocab() {
  Vocabulary v;
  v.names = {"chair", "table", "lamp"};
  v.visual_text = rowsOf({{1, 0}, {0, 1}, {0.6f, 0.8f}});
  v.caption_text = rowsOf({{0, 1}, {1, 0}, {0.8f, 0.6f}});
  return v;
}

TEST(Labeling, MixesVisualAndCaptionSoftmaxes) {
  const Vocabulary v = vocab();
  const std::vector<float> f{0.9f, 0.1f}, c{0.2f, 0.7f};
  const auto p = labelProbabilities(f, c, v, 0.7);
  const auto pv = softmax({0.9, 0.1, 0.9 * 0.6 + 0.1 * 0.8});
  const auto pc = softmax({0.7, 0.2, 0.2 * 0.8 + 0.7 * 0.6});
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(p[k], 0.7 * pv[k] + 0.3 * pc[k], 1e-6);
  double total = 0;
  for (double x : p) total += x;
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(Labeling, VisualTermAloneWithoutCaptionFeatures) {
  const Vocabulary v = vocab();
  const std::vector<float> f{0.2f, 0.9f};
  const auto pv = softmax({0.2, 0.9, 0.2 * 0.6 + 0.9 * 0.8});
  const auto p = labelProbabilities(f, {}, v, 0.7);
  const std::vector<float> zero{0, 0};
  const auto pz = labelProbabilities(f, zero, v, 0.7);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(p[k], pv[k], 1e-6);
    EXPECT_NEAR(pz[k], pv[k], 1e-6);
  }
}

TEST(Labeling, CaptionSpaceDefaultsToTheVisualTextFeatures) {
  Vocabulary v = vocab();
  v.caption_text = FeatureMatrix{};
  const std::vector<float> f{1, 0}, c{0, 1};
  const auto p = labelProbabilities(f, c, v, 0.5);
  const auto pv = softmax({1, 0, 0.6}), pc = softmax({0, 1, 0.8});
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(p[k], 0.5 * pv[k] + 0.5 * pc[k], 1e-6);
}

TEST(Labeling, LabelsAreArgmaxWithMaxConfidence) {
  InstanceMap map;
  map.vertex_count = 10;
  MapInstance a;
  a.feature = {0.9f, 0.1f};
  a.caption_feature = {0.0f, 0.9f};  // caption space: (0, 1) is "chair"
  MapInstance b;
  b.feature = {0.1f, 0.95f};
  map.instances = {a, b};
  labelInstances(map, vocab(), LabelConfig{});
  EXPECT_EQ(map.instances[0].label, 0);
  EXPECT_EQ(map.instances[0].label_name, "chair");
  EXPECT_EQ(map.instances[1].label_name, "table");
  const auto p = labelProbabilities(b.feature, {}, vocab(), 0.7);
  EXPECT_FLOAT_EQ(map.instances[1].confidence, static_cast<float>(p[1]));
  EXPECT_EQ(map.vocabulary.size(), 3u);
}

TEST(Labeling, DimensionMismatchIsAnInputError) {
  const std::vector<float> f{1, 0, 0};
  EXPECT_THROW(labelProbabilities(f, {}, vocab(), 0.7), InputError);
  Vocabulary bad = vocab();
  bad.names.pop_back();
  EXPECT_THROW(bad.validate(), InputError);
}

TEST(InstanceMap, PaintsLargerInstancesFirst) {
  InstanceMap map;
  map.vertex_count = 8;
  MapInstance big, small, other;
  big.vertices = VertexSet::fromUnsorted({0, 1, 2, 3, 4, 5});
  big.label = 7;
  small.vertices = VertexSet::fromUnsorted({2, 3});
  small.label = 9;
  other.vertices = VertexSet::fromUnsorted({6});
  map.instances = {small, big, other};
  EXPECT_EQ(paintInstances(map), (std::vector<std::int32_t>{1, 1, 0, 0, 1, 1, 2, -1}));
  EXPECT_EQ(paintLabels(map), (std::vector<std::int32_t>{7, 7, 9, 9, 7, 7, -1, -1}));
  // The authors' order: instance order, the big one painted over the small one.
  EXPECT_EQ(paintInstances(map, PaintOrder::MapOrder),
            (std::vector<std::int32_t>{1, 1, 1, 1, 1, 1, 2, -1}));
  EXPECT_EQ(paintLabels(map, PaintOrder::MapOrder),
            (std::vector<std::int32_t>{7, 7, 7, 7, 7, 7, -1, -1}));
}

// Instance predictions take their class from the instance-evaluation feature when asked.
TEST(Labeling, ChoosesFromTheInstanceFeature) {
  MapInstance inst;
  inst.feature = {1, 0};
  inst.instance_feature = {0, 1};
  const Vocabulary v = vocab();
  const LabelChoice map_choice = chooseLabel(inst, v, LabelConfig{});
  const LabelChoice inst_choice = chooseLabel(inst, v, LabelConfig{}, LabelFeature::Instance);
  EXPECT_EQ(map_choice.label, 0);
  EXPECT_EQ(inst_choice.label, 1);
  inst.instance_feature.clear();  // none: the map feature
  EXPECT_EQ(chooseLabel(inst, v, LabelConfig{}, LabelFeature::Instance).label, 0);
}

// improved = scannet plus the six documented changes, nothing else.
TEST(MappingConfig, ImprovedIsScanNetWithSixChanges) {
  MappingConfig i = presets::improved();
  EXPECT_EQ(i.preset, "improved");
  EXPECT_EQ(i.lift.denoise_min_points, 5);
  EXPECT_EQ(i.cgsm.denoise_min_points, 5);
  EXPECT_TRUE(i.surfaces.enabled);
  EXPECT_TRUE(i.cgsm.bridge_guard);
  EXPECT_TRUE(i.cgsm.exclusive_dissimilar);
  EXPECT_TRUE(i.surfaces.peel);
  EXPECT_EQ(i.lift.min_vertices, 10);
  EXPECT_EQ(i.cgsm.min_vertices, 10);
  // Options measured worse and left out of the preset (docs/mapping.md#improved).
  EXPECT_EQ(i.cgsm.visibility_frames, "all");
  EXPECT_EQ(i.cgsm.heavy_overlap, "all");
  EXPECT_FALSE(i.surfaces.contact);
  MappingConfig s = presets::scannet();
  EXPECT_FALSE(s.surfaces.enabled);
  s.preset = i.preset;
  s.lift.denoise_min_points = i.lift.denoise_min_points;
  s.cgsm.denoise_min_points = i.cgsm.denoise_min_points;
  s.surfaces.enabled = true;
  s.cgsm.bridge_guard = true;
  s.cgsm.exclusive_dissimilar = true;
  s.surfaces.peel = true;
  s.lift.min_vertices = s.cgsm.min_vertices = 10;
  EXPECT_EQ(toJson(s), toJson(i));
  EXPECT_EQ(toJson(mappingPreset("improved")), toJson(i));
  EXPECT_TRUE(mappingConfigFromJson({{"preset", "improved"}}, "test").surfaces.enabled);
  EXPECT_EQ(mappingConfigFromJson({{"cgsm", {{"heavy_overlap", "co_observed"}}}}, "test").cgsm.heavy_overlap,
            "co_observed");
  EXPECT_THROW(mappingConfigFromJson({{"cgsm", {{"heavy_overlap", "sometimes"}}}}, "test"), InputError);
  EXPECT_THROW(mappingConfigFromJson({{"cgsm", {{"visibility_frames", "some"}}}}, "test"), InputError);
  EXPECT_THROW(mappingConfigFromJson({{"surfaces", {{"max_angle_deg", 95}}}}, "test"), InputError);
  EXPECT_THROW(mappingConfigFromJson({{"surfaces", {{"flat", true}}}}, "test"), InputError);
}

TEST(MappingConfig, PresetsDifferAsTheOfficialCode) {
  const MappingConfig s = presets::scannet(), r = presets::replica();
  EXPECT_EQ(s.preset, "scannet");
  EXPECT_TRUE(s.lift.border_filter);
  EXPECT_TRUE(s.lift.denoise);
  EXPECT_DOUBLE_EQ(s.cgsm.light_iou, 0.4);
  EXPECT_DOUBLE_EQ(s.cgsm.visibility_ratio, 0.1);
  EXPECT_DOUBLE_EQ(s.cgsm.dissimilar_share, 0.6);
  EXPECT_TRUE(s.cgsm.loop_all.cosine_weighting);
  EXPECT_DOUBLE_EQ(s.ifa.view_fraction, 0.9);
  EXPECT_EQ(r.preset, "replica");
  EXPECT_FALSE(r.lift.border_filter);
  EXPECT_FALSE(r.lift.denoise);
  EXPECT_DOUBLE_EQ(r.cgsm.light_iou, 0.5);
  EXPECT_DOUBLE_EQ(r.cgsm.visibility_ratio, 0.05);
  EXPECT_DOUBLE_EQ(r.cgsm.dissimilar_share, 0.75);
  EXPECT_FALSE(r.cgsm.loop_all.cosine_weighting);
  EXPECT_TRUE(r.cgsm.loop_rest.cosine_weighting);
  EXPECT_FALSE(r.cgsm.loop_centred.denoise);
  EXPECT_DOUBLE_EQ(r.cgsm.final_visibility_ratio, 0.1);
  EXPECT_FALSE(r.cgsm.final_largest_component);
  EXPECT_DOUBLE_EQ(r.ifa.view_fraction, 1.0);
  // Loop constants of docs/algorithm.md §2 D–F.
  EXPECT_DOUBLE_EQ(s.cgsm.loop_centred.iou, 0.35);
  EXPECT_DOUBLE_EQ(s.cgsm.loop_centred.cosine, 0.90);
  EXPECT_DOUBLE_EQ(s.cgsm.loop_centred.recall_floor, 0.6);
  EXPECT_DOUBLE_EQ(s.cgsm.loop_rest.iou_decay, 0.01);
  EXPECT_DOUBLE_EQ(s.cgsm.loop_rest.cosine_decay, 0.005);
  EXPECT_DOUBLE_EQ(s.cgsm.loop_all.recall_decay, 0.04);
  EXPECT_EQ(s.cgsm.loop_rest.min_iterations, 10);
  EXPECT_NO_THROW(s.validate());
  EXPECT_NO_THROW(r.validate());
}

TEST(MappingConfig, JsonOverlaysThePresetNamedInIt) {
  const auto c = mappingConfigFromJson(
      nlohmann::json::parse(R"({"preset": "replica", "cgsm": {"light_iou": 0.45,
                                 "loop_rest": {"min_iterations": 3}}, "ifa": {"temperature": 10}})"),
      "cfg.json");
  EXPECT_EQ(c.preset, "replica");
  EXPECT_FALSE(c.lift.border_filter);  // from the preset
  EXPECT_DOUBLE_EQ(c.cgsm.light_iou, 0.45);
  EXPECT_EQ(c.cgsm.loop_rest.min_iterations, 3);
  EXPECT_DOUBLE_EQ(c.cgsm.loop_rest.iou, 0.25);  // untouched nested fields stay
  EXPECT_DOUBLE_EQ(c.ifa.temperature, 10);
  const auto d = mappingConfigFromJson(nlohmann::json::object(), "cfg.json");
  EXPECT_EQ(d.preset, "scannet");
  // Round trip through toJson.
  const auto again = mappingConfigFromJson(toJson(c), "again.json");
  EXPECT_EQ(toJson(again), toJson(c));
}

TEST(MappingConfig, BadJsonIsAnInputErrorNamingTheFile) {
  auto fails = [](const char* text, const char* needle) {
    try {
      mappingConfigFromJson(nlohmann::json::parse(text), "cfg.json");
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("cfg.json"), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  };
  fails(R"({"cgsm": {"light_iuo": 0.4}})", "light_iuo");
  fails(R"({"preset": "kitti"})", "kitti");
  fails(R"({"cgsm": {"light_iou": 0}})", "light_iou");
  fails(R"({"ifa": {"variant": "magic"}})", "variant");
  fails(R"({"lift": {"min_vertices": "many"}})", "min_vertices");
  fails(R"({"cgsm": {"loop_all": {"iou_floor": 0}}})", "iou_floor");
}

}  // namespace
}  // namespace og
