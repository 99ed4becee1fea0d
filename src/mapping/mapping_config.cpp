#include "og/mapping/mapping_config.hpp"

#include <cmath>

namespace og {
namespace {

void checkUnit(double value, const char* name) {
  configCheck(value >= 0 && value <= 1, std::string(name) + " must be in [0, 1]");
}

void checkPositive(double value, const char* name) {
  configCheck(value > 0, std::string(name) + " must be > 0");
}

}  // namespace

void LiftConfig::validate() const {
  checkUnit(min_score, "lift.min_score");
  checkPositive(depth_tolerance, "lift.depth_tolerance");
  configCheck(min_vertices >= 1, "lift.min_vertices must be ≥ 1");
  configCheck(border_band >= 0, "lift.border_band must be ≥ 0");
  checkUnit(border_fraction, "lift.border_fraction");
  configCheck(centred_band >= 0, "lift.centred_band must be ≥ 0");
  checkPositive(denoise_eps, "lift.denoise_eps");
  configCheck(denoise_min_points >= 1, "lift.denoise_min_points must be ≥ 1");
  configCheck(denoise_min_cluster >= 1, "lift.denoise_min_cluster must be ≥ 1");
}

void MergeLoopConfig::validate() const {
  for (double t : {recall, iou, cosine, recall_floor, iou_floor, cosine_floor})
    configCheck(t >= -1 && t <= 2, "merge loop thresholds must be in [-1, 2]");
  // Pairs that share no vertex are never adjacent only when the R and IoU tests need > 0.
  configCheck(recall_floor > 0 && iou_floor > 0, "merge loop recall_floor and iou_floor must be > 0");
  configCheck(recall_decay >= 0 && iou_decay >= 0 && cosine_decay >= 0,
              "merge loop decays must be ≥ 0");
  configCheck(min_iterations >= 1, "merge loop min_iterations must be ≥ 1");
}

void CgsmConfig::validate() const {
  configCheck(light_iou > 0 && light_iou <= 1, "cgsm.light_iou must be in (0, 1]");
  configCheck(light_cosine >= -1 && light_cosine <= 1, "cgsm.light_cosine must be in [-1, 1]");
  configCheck(bridge_cover > 0 && bridge_cover <= 1, "cgsm.bridge_cover must be in (0, 1]");
  configCheck(bridge_min_vertices >= 1, "cgsm.bridge_min_vertices must be at least 1");
  configCheck(bridge_cosine >= -1 && bridge_cosine <= 1, "cgsm.bridge_cosine must be in [-1, 1]");
  configCheck(group_interval >= 0, "cgsm.group_interval must be ≥ 0 (0 = official rule)");
  checkPositive(denoise_eps, "cgsm.denoise_eps");
  configCheck(denoise_min_points >= 1, "cgsm.denoise_min_points must be ≥ 1");
  configCheck(visibility_frames == "all" || visibility_frames == "own",
              "cgsm.visibility_frames must be \"all\" or \"own\"");
  configCheck(heavy_overlap == "all" || heavy_overlap == "co_observed",
              "cgsm.heavy_overlap must be \"all\" or \"co_observed\"");
  configCheck(co_observed_min >= 1, "cgsm.co_observed_min must be ≥ 1");
  configCheck(denoise_min_cluster >= 1, "cgsm.denoise_min_cluster must be ≥ 1");
  configCheck(visibility_ratio >= 0, "cgsm.visibility_ratio must be ≥ 0");
  configCheck(min_vertices >= 0, "cgsm.min_vertices must be ≥ 0");
  configCheck(undersegment == "semantic" || undersegment == "variance" || undersegment == "none",
              "cgsm.undersegment must be \"semantic\", \"variance\" or \"none\"");
  configCheck(contain_ratio > 0 && contain_ratio <= 1, "cgsm.contain_ratio must be in (0, 1]");
  configCheck(min_contained >= 1, "cgsm.min_contained must be ≥ 1");
  checkUnit(dissimilar_share, "cgsm.dissimilar_share");
  configCheck(max_merge_count >= 0, "cgsm.max_merge_count must be ≥ 0");
  configCheck(variance_threshold >= 0, "cgsm.variance_threshold must be ≥ 0");
  configCheck(split_iou > 0 && split_iou <= 1, "cgsm.split_iou must be in (0, 1]");
  checkUnit(split_overlap, "cgsm.split_overlap");
  loop_centred.validate();
  loop_rest.validate();
  loop_all.validate();
  configCheck(ratio_epsilon >= 0, "cgsm.ratio_epsilon must be ≥ 0");
  checkPositive(component_eps, "cgsm.component_eps");
  configCheck(final_min_vertices >= 0, "cgsm.final_min_vertices must be ≥ 0");
  configCheck(final_visibility_ratio >= 0, "cgsm.final_visibility_ratio must be ≥ 0");
  configCheck(neighbour_graph_max_mb >= 0, "cgsm.neighbour_graph_max_mb must be ≥ 0");
  configCheck(neighbour_graph_max_neighbours >= 0,
              "cgsm.neighbour_graph_max_neighbours must be ≥ 0");
}

void IfaConfig::validate() const {
  configCheck(view_fraction > 0 && view_fraction <= 1, "ifa.view_fraction must be in (0, 1]");
  configCheck(std::isfinite(visibility_cache_mb) && visibility_cache_mb >= 0,
              "ifa.visibility_cache_mb must be ≥ 0");
  configCheck(variant == "official" || variant == "paper",
              "ifa.variant must be \"official\" or \"paper\"");
  checkPositive(cluster_eps, "ifa.cluster_eps");
  configCheck(cluster_min_points >= 1, "ifa.cluster_min_points must be ≥ 1");
  checkUnit(neighbour_fraction, "ifa.neighbour_fraction");
  checkPositive(temperature, "ifa.temperature");
  configCheck(instance_temperature >= 0, "ifa.instance_temperature must be ≥ 0 (0 = off)");
  configCheck(min_instances >= 0, "ifa.min_instances must be ≥ 0");
  configCheck(neighbour_cosine >= -1 && neighbour_cosine <= 1,
              "ifa.neighbour_cosine must be in [-1, 1]");
}

void SurfaceMergeConfig::validate() const {
  configCheck(min_vertices >= 3, "surfaces.min_vertices must be ≥ 3");
  checkPositive(plane_tolerance, "surfaces.plane_tolerance");
  checkUnit(min_inlier_share, "surfaces.min_inlier_share");
  configCheck(max_angle_deg >= 0 && max_angle_deg <= 90, "surfaces.max_angle_deg must be in [0, 90]");
  configCheck(max_offset >= 0, "surfaces.max_offset must be ≥ 0");
  configCheck(floor_cosine >= -1 && floor_cosine <= 1, "surfaces.floor_cosine must be in [-1, 1]");
  checkPositive(wall_cell, "surfaces.wall_cell");
  checkPositive(contact_distance, "surfaces.contact_distance");
  configCheck(min_contact >= 1, "surfaces.min_contact must be ≥ 1");
  configCheck(contact_cosine >= -1 && contact_cosine <= 1,
              "surfaces.contact_cosine must be in [-1, 1]");
  configCheck(wall_bottom >= 0, "surfaces.wall_bottom must be ≥ 0");
}

void LabelConfig::validate() const { checkUnit(visual_weight, "labels.visual_weight"); }

void MappingConfig::validate() const {
  configCheck(preset == "scannet" || preset == "improved" || preset == "replica",
              "preset must be \"scannet\", \"improved\" or \"replica\"");
  lift.validate();
  cgsm.validate();
  surfaces.validate();
  ifa.validate();
  labels.validate();
}

namespace presets {

MappingConfig scannet() { return MappingConfig{}; }

MappingConfig improved() {
  MappingConfig c;
  c.preset = "improved";
  c.lift.denoise_min_points = 5;
  c.cgsm.denoise_min_points = 5;
  c.surfaces.enabled = true;
  c.cgsm.bridge_guard = true;
  c.cgsm.exclusive_dissimilar = true;
  c.surfaces.peel = true;
  c.lift.min_vertices = 10;
  c.cgsm.min_vertices = 10;
  return c;
}

MappingConfig replica() {
  MappingConfig c;
  c.preset = "replica";
  c.lift.border_filter = false;
  c.lift.denoise = false;
  c.cgsm.light_iou = 0.5;
  c.cgsm.visibility_ratio = 0.05;
  c.cgsm.dissimilar_share = 0.75;
  c.cgsm.loop_centred.denoise = false;
  c.cgsm.loop_rest.denoise = false;
  c.cgsm.loop_all.denoise = false;
  c.cgsm.loop_all.cosine_weighting = false;
  c.cgsm.final_denoise = false;
  c.cgsm.final_largest_component = false;
  c.cgsm.final_min_vertices = 0;
  c.cgsm.final_visibility_ratio = 0.1;
  c.ifa.view_fraction = 1.0;
  return c;
}

}  // namespace presets

MappingConfig mappingPreset(const std::string& name) {
  if (name == "scannet") return presets::scannet();
  if (name == "replica") return presets::replica();
  if (name == "improved") return presets::improved();
  throw ConfigError("unknown mapping preset '" + name + "' (known: scannet, improved, replica)");
}

MappingConfig mappingConfigFromJson(const nlohmann::json& object, const std::string& where) {
  try {
    if (!object.is_object()) throw ConfigError("config must be a JSON object");
    std::string preset = "scannet";
    if (auto it = object.find("preset"); it != object.end()) {
      if (!it->is_string()) throw ConfigError("config.preset must be a string");
      preset = it->get<std::string>();
    }
    MappingConfig config = mappingPreset(preset);
    ConfigReader reader(object, "config");
    config.fields(reader);
    reader.finish();
    config.validate();
    return config;
  } catch (const ConfigError& e) {
    throw InputError(where, e.what());
  }
}

}  // namespace og
