#pragma once
// Tunables of lifting, CGSM merging, IFA and labelling (docs/algorithm.md §1–3), with the presets.
//
// Defaults are the official code's ScanNet behaviour; presets::replica() is its Replica one.
// The paper's variants (variance-based under-segment filter, fixed group interval, paper IFA)
// are options. Load a config with mappingConfigFromJson: its "preset" key picks the base.
#include <string>

#include <nlohmann/json.hpp>

#include "og/core/config.hpp"

namespace og {

/// Masks → scene-vertex segments (§1).
struct LiftConfig {
  double min_score = 0.5;        ///< keep masks with score ≥ this
  double depth_tolerance = 0.1;  ///< a vertex is visible when |z − depth| < this (m)
  int min_vertices = 25;         ///< keep segments with ≥ this many vertices
  bool border_filter = true;     ///< drop masks lying mostly in the border band (ScanNet)
  int border_band = 20;          ///< px
  double border_fraction = 0.75;  ///< dropped when ≥ this share of its pixels is in the band
  int centred_band = 10;          ///< px; a mask is centred when no pixel is in this band
  bool denoise = true;            ///< DBSCAN-denoise each segment (ScanNet)
  double denoise_eps = 0.1;       ///< m
  int denoise_min_points = 10;
  int denoise_min_cluster = 25;  ///< keep the largest cluster only when it has ≥ this

  template <class V>
  void fields(V& v) {
    v("min_score", min_score);
    v("depth_tolerance", depth_tolerance);
    v("min_vertices", min_vertices);
    v("border_filter", border_filter);
    v("border_band", border_band);
    v("border_fraction", border_fraction);
    v("centred_band", centred_band);
    v("denoise", denoise);
    v("denoise_eps", denoise_eps);
    v("denoise_min_points", denoise_min_points);
    v("denoise_min_cluster", denoise_min_cluster);
  }
  void validate() const;
};

/// One merge loop of the heavy merge (§2 D, E, F): thresholds (r, u, s) on R, IoU and cos,
/// decayed after every iteration and floored.
struct MergeLoopConfig {
  double recall = 0.70, iou = 0.25, cosine = 0.85;
  double recall_floor = 0.5, iou_floor = 0.15, cosine_floor = 0.80;
  double recall_decay = 0.02, iou_decay = 0.01, cosine_decay = 0.005;
  int min_iterations = 10;       ///< stop only after an iteration merged nothing and ≥ this ran
  bool cosine_weighting = true;  ///< multiply IoU and R by (cos + CgsmConfig::weight_offset)
  bool denoise = true;           ///< DBSCAN-denoise between iterations (then the size filter)

  template <class V>
  void fields(V& v) {
    v("recall", recall);
    v("iou", iou);
    v("cosine", cosine);
    v("recall_floor", recall_floor);
    v("iou_floor", iou_floor);
    v("cosine_floor", cosine_floor);
    v("recall_decay", recall_decay);
    v("iou_decay", iou_decay);
    v("cosine_decay", cosine_decay);
    v("min_iterations", min_iterations);
    v("cosine_weighting", cosine_weighting);
    v("denoise", denoise);
  }
  void validate() const;
};

/// Chronological group-wise segment merging (§2).
struct CgsmConfig {
  // Light merge, every frame.
  double light_iou = 0.4;     ///< ScanNet 0.4, Replica 0.5
  double light_cosine = 0.8;
  /// Drop a segment that covers two dissimilar instances (an under-segmented mask spanning two
  /// touching objects): each covered on ≥ bridge_cover of its visible part and ≥
  /// bridge_min_vertices vertices, mostly different vertices, features with cos ≤ bridge_cosine.
  /// Merged into either, such a mask carries the other object's vertices into it, and the
  /// heavy merge then joins the two. Off in the official presets.
  bool bridge_guard = false;
  double bridge_cover = 0.5;
  int bridge_min_vertices = 25;
  double bridge_cosine = 0.9;  ///< the official "dissimilar" cosine (contained_cosine)
  /// At each heavy merge, a vertex that dissimilar instances share (cos ≤ bridge_cosine) stays
  /// only with the one whose detections covered it more often: a bridging mask merged before the
  /// second object had an instance leaves that object's vertices in the first, and the loops
  /// would join the two through them. Off in the official presets.
  bool exclusive_dissimilar = false;
  // Group boundaries.
  int group_interval = 0;  ///< frames per group; 0 = the official rule (about four groups)
  /// Also run the heavy merge at a boundary frame that produced no segment (the official code
  /// skips such frames entirely).
  bool merge_on_empty_frames = false;
  // A. clean-up.
  double denoise_eps = 0.1;
  int denoise_min_points = 10;
  int denoise_min_cluster = 5;
  double visibility_ratio = 0.1;  ///< drop vertices with detections / visible_count < this
  /// Which frames visible_count counts: "all" (official: every frame so far) or "own" (the
  /// frames of the instance's own detections, so that fragments sharing a vertex each keep it).
  std::string visibility_frames = "all";
  int min_vertices = 25;          ///< keep an instance when |S| > this …
  bool median_filter = true;      ///< … and |S| > the median of its detection sizes
  // B. under-segment removal.
  std::string undersegment = "semantic";  ///< "semantic" (official), "variance" (paper), "none"
  double contain_ratio = 0.8;     ///< j is contained in i when |i∩j| / |j| ≥ this
  int min_contained = 2;          ///< i must contain at least this many others
  double contained_cosine = 0.9;  ///< contained j counts as dissimilar when cos(i, j) ≤ this
  double dissimilar_share = 0.6;  ///< delete i when more than this share is dissimilar
  int max_merge_count = 10;       ///< … and i merged at most this many detections
  double variance_threshold = 0.02;  ///< paper variant τ_u
  // C. split into centred (F) and the rest (A).
  double split_overlap = 0.6;
  double split_iou = 0.3;
  double split_cosine = 0.9;
  // D, E, F. merge loops.
  MergeLoopConfig loop_centred{0.70, 0.35, 0.90, 0.6, 0.25, 0.85, 0.02, 0.02, 0.01, 5, false, true};
  MergeLoopConfig loop_rest{0.70, 0.25, 0.85, 0.5, 0.15, 0.80, 0.02, 0.01, 0.005, 10, true, true};
  MergeLoopConfig loop_all{0.70, 0.25, 0.85, 0.5, 0.15, 0.80, 0.04, 0.02, 0.01, 5, true, true};
  double weight_offset = 0.1;
  /// What the merge loops measure recall and IoU on: "all" (official: whole vertex sets) or
  /// "co_observed" (R_ij = |i∩j| / |i ∩ V_j|, IoU on |i ∩ V_j| + |j ∩ V_i|, with V_j the
  /// vertices visible in some frame of j), counted only where the denominator has at least
  /// co_observed_min vertices.
  std::string heavy_overlap = "all";
  int co_observed_min = 25;
  /// Added to every ratio's denominator in single precision, as the official code does.
  double ratio_epsilon = 1e-6;
  // End of scan.
  bool final_denoise = true;            ///< DBSCAN denoise (ScanNet)
  bool final_largest_component = true;  ///< keep the largest component_eps-connected part
  double component_eps = 0.1;
  int final_min_vertices = 10;        ///< then keep instances with more vertices than this
  double final_visibility_ratio = 0;  ///< Replica: 0.1; 0 = off
  /// Memory allowed for the scene's precomputed DBSCAN neighbour graph; beyond it each set is
  /// clustered by the grid DBSCAN (same result).
  double neighbour_graph_max_mb = 256;
  /// Only clouds whose eps-ball holds at most this many points on average get the graph: on
  /// denser ones building it costs more than the grid DBSCAN of every set (same result).
  double neighbour_graph_max_neighbours = 32;

  template <class V>
  void fields(V& v) {
    v("light_iou", light_iou);
    v("light_cosine", light_cosine);
    v("bridge_guard", bridge_guard);
    v("bridge_cover", bridge_cover);
    v("bridge_min_vertices", bridge_min_vertices);
    v("bridge_cosine", bridge_cosine);
    v("exclusive_dissimilar", exclusive_dissimilar);
    v("group_interval", group_interval);
    v("merge_on_empty_frames", merge_on_empty_frames);
    v("denoise_eps", denoise_eps);
    v("denoise_min_points", denoise_min_points);
    v("denoise_min_cluster", denoise_min_cluster);
    v("visibility_ratio", visibility_ratio);
    v("visibility_frames", visibility_frames);
    v("min_vertices", min_vertices);
    v("median_filter", median_filter);
    v("undersegment", undersegment);
    v("contain_ratio", contain_ratio);
    v("min_contained", min_contained);
    v("contained_cosine", contained_cosine);
    v("dissimilar_share", dissimilar_share);
    v("max_merge_count", max_merge_count);
    v("variance_threshold", variance_threshold);
    v("split_overlap", split_overlap);
    v("split_iou", split_iou);
    v("split_cosine", split_cosine);
    v("loop_centred", loop_centred);
    v("loop_rest", loop_rest);
    v("loop_all", loop_all);
    v("weight_offset", weight_offset);
    v("heavy_overlap", heavy_overlap);
    v("co_observed_min", co_observed_min);
    v("ratio_epsilon", ratio_epsilon);
    v("final_denoise", final_denoise);
    v("final_largest_component", final_largest_component);
    v("component_eps", component_eps);
    v("final_min_vertices", final_min_vertices);
    v("final_visibility_ratio", final_visibility_ratio);
    v("neighbour_graph_max_mb", neighbour_graph_max_mb);
    v("neighbour_graph_max_neighbours", neighbour_graph_max_neighbours);
  }
  void validate() const;
};

/// Large planar surfaces joined after CGSM (og/mapping/surface_merge.hpp). Off in the official
/// presets.
struct SurfaceMergeConfig {
  bool enabled = false;
  int min_vertices = 200;          ///< smaller instances are not surfaces
  double plane_tolerance = 0.03;   ///< inlier distance to the plane, metres
  double min_inlier_share = 0.7;   ///< share of vertices within plane_tolerance
  double max_angle_deg = 10;       ///< planes agree: normals within this …
  double max_offset = 0.05;        ///< … and each inlier centroid within this of the other plane
  bool floor = true;               ///< join horizontal pieces at the floor height, gaps or not
  double floor_cosine = 0.85;      ///< (the heavy loops' cosine floor)
  /// … unless a wall stands between them: scene points from wall_from to wall_to above the
  /// floor (over furniture, under the ceiling and above door openings) on the line between the
  /// pieces' centroids, in wall_cell columns. wall_to ≤ wall_from: no test.
  double wall_from = 1.9, wall_to = 2.3, wall_cell = 0.10;
  bool contact = false;            ///< join co-planar pieces that touch (measured worse: off)
  double contact_distance = 0.10;  ///< metres (the DBSCAN eps)
  int min_contact = 25;            ///< vertices of one within contact_distance of the other
  double contact_cosine = 0.90;
  /// Walls and the floor take back what another instance holds of their plane: the vertices of
  /// a non-surface instance (≥ min_vertices, its own best plane under min_inlier_share) within
  /// plane_tolerance of a wall's or floor piece's plane, when ≥ min_contact of them lie within
  /// contact_distance of it (a couch that a mask over couch and wall gave the wall behind it and
  /// a strip of floor). A wall is a vertical surface from below wall_bottom above the floor
  /// (under a window's sill; furniture may hide a wall's lowest part) to over wall_to (over
  /// doors); a floor piece is horizontal within max_offset of the floor height.
  bool peel = false;
  double wall_bottom = 0.5;

  template <class V>
  void fields(V& v) {
    v("enabled", enabled);
    v("min_vertices", min_vertices);
    v("plane_tolerance", plane_tolerance);
    v("min_inlier_share", min_inlier_share);
    v("max_angle_deg", max_angle_deg);
    v("max_offset", max_offset);
    v("floor", floor);
    v("floor_cosine", floor_cosine);
    v("wall_from", wall_from);
    v("wall_to", wall_to);
    v("wall_cell", wall_cell);
    v("contact", contact);
    v("contact_distance", contact_distance);
    v("min_contact", min_contact);
    v("contact_cosine", contact_cosine);
    v("peel", peel);
    v("wall_bottom", wall_bottom);
  }
  void validate() const;
};

/// Instance feature aggregation (§3).
struct IfaConfig {
  bool enabled = true;         ///< false: features are the normalised CGSM feature sums
  double view_fraction = 0.9;  ///< keep this share of the best views (at least one); 1 = all
  bool reextract = true;       ///< use PerceptionSource::extract when the source can
  std::string variant = "official";  ///< "official" or "paper"
  double cluster_eps = 0.01;         ///< cosine-distance DBSCAN over the views' features
  int cluster_min_points = 50;
  double neighbour_fraction = 0.3;  ///< ⌊fraction · K⌋ most similar instances
  double temperature = 25;          ///< softmax temperature of the map's features (semantic eval)
  /// Temperature of a second feature from the same pass (views, scores and neighbours are
  /// shared) that classes the instance predictions: the authors' ScanNet200 instance evaluation
  /// runs IFA at 10, their semantic one at 25. 0 = no second feature (classes from `temperature`).
  double instance_temperature = 10;
  int min_instances = 4;            ///< with fewer instances the feature is the plain mean
  double neighbour_cosine = 0.7;    ///< paper variant τ_d
  /// Memory for the lifting pass's per-frame visibility, which IFA reuses instead of decoding
  /// and projecting each frame's depth again (same views); frames beyond it are read again.
  double visibility_cache_mb = 256;

  template <class V>
  void fields(V& v) {
    v("enabled", enabled);
    v("view_fraction", view_fraction);
    v("reextract", reextract);
    v("variant", variant);
    v("cluster_eps", cluster_eps);
    v("cluster_min_points", cluster_min_points);
    v("neighbour_fraction", neighbour_fraction);
    v("temperature", temperature);
    v("instance_temperature", instance_temperature);
    v("min_instances", min_instances);
    v("neighbour_cosine", neighbour_cosine);
    v("visibility_cache_mb", visibility_cache_mb);
  }
  void validate() const;
};

/// Labels against a vocabulary (§3.4).
struct LabelConfig {
  double visual_weight = 0.7;  ///< p = w·softmax(F·Tvᵀ) + (1 − w)·softmax(Fcap·Tcᵀ)

  template <class V>
  void fields(V& v) {
    v("visual_weight", visual_weight);
  }
  void validate() const;
};

/// Everything the mapping stage needs.
struct MappingConfig {
  std::string preset = "scannet";  ///< the base the other values were overlaid on
  LiftConfig lift;
  CgsmConfig cgsm;
  SurfaceMergeConfig surfaces;
  IfaConfig ifa;
  LabelConfig labels;

  template <class V>
  void fields(V& v) {
    v("preset", preset);
    v("lift", lift);
    v("cgsm", cgsm);
    v("surfaces", surfaces);
    v("ifa", ifa);
    v("labels", labels);
  }
  void validate() const;
};

namespace presets {
/// The official ScanNet behaviour (the struct defaults).
MappingConfig scannet();
/// ScanNet beyond the official merge (docs/mapping.md#improved): DBSCAN denoising with 5 points
/// (10 cuts decimated floors into dozens of clusters), masks spanning two dissimilar instances
/// dropped (bridge_guard), the pieces of the floor joined after the scan across the furniture
/// between them (not across walls), and segments and instances kept from 10 vertices (a
/// decimated mesh holds a toilet, a towel or a mirror in 20–50).
MappingConfig improved();
/// The official Replica behaviour: no border filter or segment DBSCAN, light IoU 0.5, visibility
/// ratio 0.05, dissimilar share 0.75, no DBSCAN in the loops, no cos weighting in loop F, a
/// final visibility filter at 0.1 instead of DBSCAN, every view kept.
MappingConfig replica();
}  // namespace presets

/// The preset called `name` ("scannet", "improved" or "replica"); throws ConfigError otherwise.
MappingConfig mappingPreset(const std::string& name);

/// A config from JSON: the preset named by its "preset" key (default "scannet") overlaid with
/// the other keys. Unknown keys, wrong types and invalid values throw InputError naming `where`.
MappingConfig mappingConfigFromJson(const nlohmann::json& object, const std::string& where);

}  // namespace og
