#pragma once
// The built-in class-agnostic RGB-D segmenter: graph-based segmentation over colour, depth and
// normal discontinuities (docs/segmenter.md). No weights; deterministic.
#include <string>

#include "og/core/image.hpp"
#include "og/perception/segmenter.hpp"

namespace og {

/// Tunables of RgbdSegmenter. Defaults were tuned by eye on ICL-NUIM livingroom1 (640×480,
/// docs/segmenter.md); areas are in pixels of the full-resolution frame.
struct RgbdSegmenterConfig {
  /// Work on an image downsampled by this factor (1 = full resolution, 2 = half); masks are
  /// upsampled back, boundary pixels refined against the full-resolution depth and colour.
  int downsample = 2;
  double colour_weight = 1.0;   ///< edge weight per CIE-Lab ΔE / colour_scale
  double colour_scale = 12.0;   ///< ΔE that counts as weight 1
  double depth_weight = 1.0;    ///< edge weight per point-to-plane gap / (depth · depth_scale)
  double depth_scale = 0.015;   ///< relative gap (of the depth) that counts as weight 1
  double normal_weight = 1.0;   ///< edge weight per (1 − cos of the normals) / normal_scale
  double normal_scale = 0.12;   ///< 1 − cos that counts as weight 1 (0.12 ≈ 28°)
  /// Normal term factor on convex creases (box edges: inside objects) vs concave ones (1:
  /// object on a support, room corners).
  double convex_factor = 0.25;
  /// A relative depth jump (|Δd| / d) above this cuts the edge outright (occlusion boundary).
  double depth_jump = 0.05;
  /// Felzenszwalb–Huttenlocher constant: regions merge while the edge weight is at most
  /// their internal difference + k / |C| (|C| in working-resolution pixels).
  double k = 120.0;
  /// Normals from back-projected neighbours this many working pixels apart (smoother normals).
  int normal_step = 2;
  /// Regions below this area (full-res pixels) merge into the neighbour with the weakest
  /// shared boundary (mean edge weight), when one exists.
  int min_region_area = 1200;
  /// Then neighbouring regions whose mean colours are within this CIE-Lab ΔE merge when their
  /// shared boundary is weak: mean edge weight at most merge_weight, mean depth term at most
  /// merge_gap, at most 10 % depth jumps (a shading gradient split in two). 0 = off.
  double merge_colour = 6.0;
  double merge_weight = 2.0;
  double merge_gap = 0.5;
  /// Final masks: at least this many pixels and at most this share of the valid pixels.
  int min_mask_area = 1500;
  double max_mask_fraction = 0.6;
  /// Depth beyond this (metres) is treated as invalid (0 = no limit).
  double max_depth = 0.0;

  template <class V>
  void fields(V& v) {
    v("downsample", downsample);
    v("colour_weight", colour_weight);
    v("colour_scale", colour_scale);
    v("depth_weight", depth_weight);
    v("depth_scale", depth_scale);
    v("normal_weight", normal_weight);
    v("normal_scale", normal_scale);
    v("convex_factor", convex_factor);
    v("depth_jump", depth_jump);
    v("k", k);
    v("normal_step", normal_step);
    v("min_region_area", min_region_area);
    v("merge_colour", merge_colour);
    v("merge_weight", merge_weight);
    v("merge_gap", merge_gap);
    v("min_mask_area", min_mask_area);
    v("max_mask_fraction", max_mask_fraction);
    v("max_depth", max_depth);
  }
  void validate() const;
};

/// One pixel label per region of a frame (0 = no region: invalid depth or dropped region), and
/// the region count. What RgbdSegmenter::segment turns into masks.
struct RegionLabels {
  LabelImage labels;  ///< frame size; regions are numbered 1..count
  std::size_t count = 0;
};

/// Class-agnostic RGB-D segmentation (Felzenszwalb–Huttenlocher over colour, depth, normals).
class RgbdSegmenter final : public Segmenter {
 public:
  explicit RgbdSegmenter(RgbdSegmenterConfig config = {});
  std::string name() const override { return "builtin-rgbd"; }
  /// Masks in descending area order; pixels with no depth belong to none. Empty for a frame
  /// without valid depth. Throws InputError when colour and depth sizes differ or K is invalid.
  SegmentedMasks segment(const Frame& frame) override;
  /// The same segmentation as a label image, regions numbered by descending area, with
  /// scores[r - 1] the score of region r.
  RegionLabels label(const Frame& frame, std::vector<float>* scores = nullptr) const;
  const RgbdSegmenterConfig& config() const noexcept { return config_; }

 private:
  RgbdSegmenterConfig config_;
};

/// The masks coloured over the image (alpha `opacity`) with their outlines: for looking at.
ColorImage overlayMasks(const ColorImage& image, const std::vector<MaskImage>& masks,
                        double opacity = 0.5);

}  // namespace og
