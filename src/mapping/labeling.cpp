#include "og/mapping/labeling.hpp"

#include <algorithm>
#include <cmath>

#include "og/core/error.hpp"

namespace og {
namespace {

std::vector<double> softmaxOfDots(std::span<const float> f, const FeatureMatrix& t) {
  std::vector<double> z(t.rows());
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const auto row = t.row(r);
    double s = 0;
    for (std::size_t k = 0; k < f.size(); ++k) s += static_cast<double>(f[k]) * row[k];
    z[r] = s;
  }
  if (z.empty()) return z;
  const double top = *std::max_element(z.begin(), z.end());
  double total = 0;
  for (double& x : z) total += (x = std::exp(x - top));
  for (double& x : z) x /= total;
  return z;
}

bool isZero(std::span<const float> v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return x == 0.0f; });
}

}  // namespace

Vocabulary Vocabulary::fromEncoder(std::vector<std::string> names, const TextEncoder& visual,
                                   const TextEncoder* caption) {
  Vocabulary v;
  v.visual_text = visual.encode(names);
  if (caption) v.caption_text = caption->encode(names);
  v.names = std::move(names);
  v.validate();
  return v;
}

void Vocabulary::validate() const {
  if (visual_text.rows() != names.size())
    throw InputError("vocabulary: " + std::to_string(names.size()) + " names but " +
                     std::to_string(visual_text.rows()) + " visual text features");
  if (!caption_text.empty() && caption_text.rows() != names.size())
    throw InputError("vocabulary: " + std::to_string(names.size()) + " names but " +
                     std::to_string(caption_text.rows()) + " caption text features");
}

std::vector<double> labelProbabilities(std::span<const float> feature,
                                       std::span<const float> caption_feature,
                                       const Vocabulary& vocab, double visual_weight) {
  if (feature.size() != vocab.visual_text.dim())
    throw InputError("labels: instance features have dimension " +
                     std::to_string(feature.size()) + ", the vocabulary's visual text features " +
                     std::to_string(vocab.visual_text.dim()));
  std::vector<double> p = softmaxOfDots(feature, vocab.visual_text);
  if (caption_feature.empty() || isZero(caption_feature)) return p;
  const FeatureMatrix& tc = vocab.caption_text.empty() ? vocab.visual_text : vocab.caption_text;
  if (caption_feature.size() != tc.dim())
    throw InputError("labels: caption features have dimension " +
                     std::to_string(caption_feature.size()) +
                     ", the vocabulary's caption text features " + std::to_string(tc.dim()));
  const std::vector<double> q = softmaxOfDots(caption_feature, tc);
  for (std::size_t k = 0; k < p.size(); ++k)
    p[k] = visual_weight * p[k] + (1.0 - visual_weight) * q[k];
  return p;
}

LabelChoice chooseLabel(const MapInstance& inst, const Vocabulary& vocab,
                        const LabelConfig& config, LabelFeature feature) {
  if (vocab.names.empty()) throw InputError("labels: the vocabulary is empty");
  const bool second = feature == LabelFeature::Instance && !inst.instance_feature.empty();
  const auto p = labelProbabilities(second ? inst.instance_feature : inst.feature,
                                    inst.caption_feature, vocab, config.visual_weight);
  const auto best = static_cast<std::size_t>(std::max_element(p.begin(), p.end()) - p.begin());
  return {static_cast<int>(best), static_cast<float>(p[best])};
}

void labelInstances(InstanceMap& map, const Vocabulary& vocab, const LabelConfig& config) {
  vocab.validate();
  if (vocab.names.empty()) throw InputError("labels: the vocabulary is empty");
  for (MapInstance& inst : map.instances) {
    const LabelChoice choice = chooseLabel(inst, vocab, config);
    inst.label = choice.label;
    inst.label_name = vocab.names[static_cast<std::size_t>(choice.label)];
    inst.confidence = choice.confidence;
  }
  map.vocabulary = vocab.names;
}

}  // namespace og
