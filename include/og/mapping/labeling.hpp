#pragma once
// Open-vocabulary labels for instances (docs/algorithm.md §3.4).
#include <span>
#include <string>
#include <vector>

#include "og/core/feature_matrix.hpp"
#include "og/mapping/instance_map.hpp"
#include "og/mapping/mapping_config.hpp"
#include "og/perception/text_encoder.hpp"

namespace og {

/// Class names with their text features in the visual space (T_v) and in the caption space
/// (T_c; empty = same as T_v). Rows are unit vectors, one per name.
struct Vocabulary {
  std::vector<std::string> names;
  FeatureMatrix visual_text;
  FeatureMatrix caption_text;

  /// Names encoded by `visual` (and by `caption` for T_c when given).
  static Vocabulary fromEncoder(std::vector<std::string> names, const TextEncoder& visual,
                                const TextEncoder* caption = nullptr);
  /// Throws InputError when row counts or names disagree.
  void validate() const;
};

/// p = w·softmax(F·T_vᵀ) + (1 − w)·softmax(F_cap·T_cᵀ); the visual term alone (p =
/// softmax(F·T_vᵀ)) when `caption_feature` is empty or zero. Features are used as given (the
/// official code does not normalise them). Throws InputError on a dimension mismatch.
std::vector<double> labelProbabilities(std::span<const float> feature,
                                       std::span<const float> caption_feature,
                                       const Vocabulary& vocabulary, double visual_weight);

/// A label of one instance: vocabulary index (argmax p, first on ties) and max p.
struct LabelChoice {
  int label = -1;
  float confidence = 0;
};

/// Which of an instance's visual features a label is computed from.
enum class LabelFeature {
  Map,       ///< MapInstance::feature (IFA at IfaConfig::temperature)
  Instance,  ///< MapInstance::instance_feature when present (the instance-evaluation pass), else feature
};

/// The label of one instance against a vocabulary.
LabelChoice chooseLabel(const MapInstance& instance, const Vocabulary& vocabulary,
                        const LabelConfig& config, LabelFeature feature = LabelFeature::Map);

/// Sets label, label_name and confidence of every instance (chooseLabel with the map feature),
/// and the map's vocabulary.
void labelInstances(InstanceMap& map, const Vocabulary& vocabulary, const LabelConfig& config);

}  // namespace og
