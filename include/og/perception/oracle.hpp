#pragma once
// Simulated perception from ground-truth instance images, with a seeded error model.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "og/core/image.hpp"
#include "og/perception/perception_format.hpp"
#include "og/perception/perception_source.hpp"
#include "og/perception/text_encoder.hpp"

namespace og {

class Progress;

/// The oracle's error model. Rates are probabilities per object (or per touching pair, per
/// frame); defaults imitate CropFormer masks with CLIP ViT features (docs/perception-format.md).
struct OracleConfig {
  std::uint64_t seed = 0;
  int min_object_pixels = 100;  ///< objects with fewer visible pixels are never detected
  double miss_rate = 0.10;      ///< a detectable object gets no mask
  double split_rate = 0.15;     ///< a large object is split into 2 or 3 parts along its major axis
  int split_min_pixels = 15000;  ///< "large": visible pixels (≈ 5 % of 640×480)
  double merge_rate = 0.10;      ///< two touching detected objects come out as one mask
  int touch_min_pixels = 10;     ///< shared boundary (4-adjacent pixel pairs) to count as touching
  int max_boundary_shift = 2;    ///< each mask is eroded/dilated by r ∈ [−max, max] px (uniform)
  double boundary_jitter = 0.3;  ///< each pixel on the mask's inner/outer boundary flips
  double spurious_rate = 0.5;    ///< mean number of spurious masks per frame (Poisson)
  int spurious_min_pixels = 150;
  int spurious_max_pixels = 3000;
  double min_score = 0.5;        ///< true detections score uniformly in [min_score, 1]
  double low_score_rate = 0.05;  ///< a true detection scores in [0.1, 0.5) instead
  double confusion_rate = 0.10;  ///< the feature shows a similar class instead of the true one
  int confusion_top_k = 3;       ///< the similar class is one of the k most similar vocabulary ones
  double instance_noise = 0.010;  ///< σ per dimension of a fixed per-object offset
  double feature_noise = 0.015;   ///< σ per dimension added per detection (median)
  /// Each detection's σ is feature_noise × a log-uniform factor in [1/spread, spread] (views of
  /// varying quality); 1 = the same σ for all.
  double feature_noise_spread = 1.6;
  double caption_noise = 0.010;   ///< σ per dimension added to caption features

  template <class V>
  void fields(V& v) {
    v("seed", seed);
    v("min_object_pixels", min_object_pixels);
    v("miss_rate", miss_rate);
    v("split_rate", split_rate);
    v("split_min_pixels", split_min_pixels);
    v("merge_rate", merge_rate);
    v("touch_min_pixels", touch_min_pixels);
    v("max_boundary_shift", max_boundary_shift);
    v("boundary_jitter", boundary_jitter);
    v("spurious_rate", spurious_rate);
    v("spurious_min_pixels", spurious_min_pixels);
    v("spurious_max_pixels", spurious_max_pixels);
    v("min_score", min_score);
    v("low_score_rate", low_score_rate);
    v("confusion_rate", confusion_rate);
    v("confusion_top_k", confusion_top_k);
    v("instance_noise", instance_noise);
    v("feature_noise", feature_noise);
    v("feature_noise_spread", feature_noise_spread);
    v("caption_noise", caption_noise);
  }
  void validate() const;
  /// Every error off: exact masks, score 1, noiseless true-class features (for tests).
  static OracleConfig perfect();
};

/// What writeOraclePerception wrote.
struct OracleSummary {
  std::size_t frames = 0;
  std::size_t detections = 0;
  std::string encoder;  ///< the text encoder's name
};

/// Writes SCAN/perception/<id>.npz for every SCAN/instance/<id>.png, plus
/// SCAN/perception/oracle.json (config, encoder, vocabulary). The folder appears whole or not at
/// all (an existing one is replaced).
OracleSummary writeOraclePerception(const std::filesystem::path& scan, const OracleConfig& config,
                                    const TextEncoder& encoder, Progress* progress = nullptr,
                                    const PerceptionWriteOptions& write = {.packed_masks = true,
                                                                           .float16 = true,
                                                                           .compress = true});

/// How an oracle detection relates to the ground truth (for tests and evaluation).
struct OracleTruth {
  enum class Kind { Object, Part, Merged, Spurious };
  Kind kind = Kind::Object;
  std::vector<std::uint32_t> instances;  ///< ground-truth ids covered (none for Spurious)
  std::string shown_class;               ///< the class the feature and caption show
  bool confused = false;                 ///< shown_class is not the true class
};

/// Perception derived from ground-truth instance images (uint16, 0 = none). Deterministic: the
/// same seed, frame id and image give the same detections. Features are the encoder's embedding
/// of the shown class plus a per-object offset and per-detection Gaussian noise, renormalised;
/// captions are noun phrases with attributes ("a brown wooden chair") encoded by the encoder.
/// The encoder must outlive the oracle.
class OraclePerception : public PerceptionSource {
 public:
  using Config = OracleConfig;
  /// labels: instance id → class name. vocabulary: classes a detection may be confused with
  /// (the labels are always added); empty = encoder.knownTexts(). instance_dir: where
  /// detect(Frame) reads <frame id>.png (may be empty when only the image overloads are used).
  /// Throws InputError when a label cannot be encoded.
  OraclePerception(std::map<std::uint32_t, std::string> labels, const TextEncoder& encoder,
                   OracleConfig config = {}, std::vector<std::string> vocabulary = {},
                   std::filesystem::path instance_dir = {});
  /// The oracle of a scan folder: labels from SCAN/gt/objects.json, images from SCAN/instance.
  static OraclePerception fromScan(const std::filesystem::path& scan, const TextEncoder& encoder,
                                   OracleConfig config = {});

  std::string name() const override { return "oracle"; }
  /// Reads <instance_dir>/<frame.id>.png (resized to the frame's size when they differ).
  FrameDetections detect(const Frame& frame) override;
  bool canExtract() const override { return true; }
  bool needsColor() const override { return false; }
  bool concurrentDetect() const override { return true; }
  /// Feature of the majority ground-truth instance under the mask (same noise model, seeded by
  /// frame id and mask); nullopt when the mask covers no instance pixel.
  std::optional<RegionFeatures> extract(const Frame& frame, const MaskImage& mask) override;
  /// Reads the frame's instance image once for all masks.
  std::vector<std::optional<RegionFeatures>> extractBatch(const Frame& frame,
                                                          std::span<const MaskImage> masks) override;

  /// Detections for an instance image given by the caller; `frame_key` seeds the randomness.
  /// truth, when given, receives one entry per detection.
  FrameDetections detect(const LabelImage16& instances, const std::string& frame_key,
                         std::vector<OracleTruth>* truth = nullptr) const;
  std::optional<RegionFeatures> extract(const LabelImage16& instances,
                                        const std::string& frame_key,
                                        const MaskImage& mask) const;

  const OracleConfig& config() const noexcept { return config_; }
  const std::vector<std::string>& vocabulary() const noexcept { return vocabulary_; }
  /// The k most similar vocabulary classes of a vocabulary class (confusion candidates).
  std::vector<std::string> similarClasses(const std::string& cls) const;
  const std::map<std::uint32_t, std::string>& labels() const noexcept { return labels_; }

 private:
  LabelImage16 instanceImage(const Frame& frame) const;
  class FrameDetector;  ///< detectImpl's steps (oracle.cpp)
  FrameDetections detectImpl(const LabelImage16& instances, const std::string& frame_key,
                             std::vector<OracleTruth>* truth, const std::string& source) const;
  friend OracleSummary writeOraclePerception(const std::filesystem::path&, const OracleConfig&,
                                             const TextEncoder&, Progress*,
                                             const PerceptionWriteOptions&);
  /// The class an object's detection shows: the true one, or a similar one at the confusion rate.
  std::size_t shownClass(std::uint32_t instance, std::uint64_t key, bool* confused) const;
  /// Class text feature plus the fixed offset seeded by offset_key (the object's id).
  std::vector<double> objectBase(std::size_t shown, std::uint64_t offset_key) const;
  std::vector<float> noisyFeature(const std::vector<double>& base, double sigma,
                                  std::uint64_t key) const;
  /// A detection's visual feature: base plus noise of the per-detection σ.
  std::vector<float> visualFeature(const std::vector<double>& base, std::uint64_t key) const;
  std::string caption(std::size_t shown, std::uint64_t attribute_key, std::uint64_t key) const;
  std::vector<float> captionFeature(const std::string& caption, std::uint64_t key) const;

  std::map<std::uint32_t, std::string> labels_;
  const TextEncoder* encoder_;
  OracleConfig config_;
  std::vector<std::string> vocabulary_;
  std::filesystem::path instance_dir_;
  FeatureMatrix class_features_;                    ///< one row per vocabulary entry
  std::map<std::uint32_t, std::size_t> label_class_;  ///< instance id → vocabulary index
  std::vector<std::vector<std::size_t>> similar_;     ///< vocabulary index → top-k similar
};

/// Instance id → class name from a scan's gt/objects.json ({"objects":[{"id":…,"label":…}]}).
std::map<std::uint32_t, std::string> readObjectLabels(const std::filesystem::path& objects_json);

}  // namespace og
