#include "og/perception/oracle.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <fmt/format.h>
#include <numeric>

#include "og/core/config.hpp"
#include "og/core/error.hpp"
#include "og/core/progress.hpp"
#include "og/io/atomic_output.hpp"
#include "og/io/image_io.hpp"
#include "random.hpp"
#include "text_normalize.hpp"

namespace fs = std::filesystem;

namespace og {

using detail::combine;
using detail::Rng;

void OracleConfig::validate() const {
  const auto rate = [](double r, const char* name) {
    configCheck(r >= 0.0 && r <= 1.0, std::string(name) + " must be in [0, 1]");
  };
  rate(miss_rate, "miss_rate");
  rate(split_rate, "split_rate");
  rate(merge_rate, "merge_rate");
  rate(boundary_jitter, "boundary_jitter");
  rate(low_score_rate, "low_score_rate");
  rate(confusion_rate, "confusion_rate");
  configCheck(min_score >= 0.5 && min_score <= 1.0, "min_score must be in [0.5, 1]");
  configCheck(min_object_pixels >= 1, "min_object_pixels must be >= 1");
  configCheck(split_min_pixels >= 2, "split_min_pixels must be >= 2");
  configCheck(touch_min_pixels >= 1, "touch_min_pixels must be >= 1");
  configCheck(max_boundary_shift >= 0 && max_boundary_shift <= 20,
              "max_boundary_shift must be in [0, 20]");
  configCheck(spurious_rate >= 0.0 && spurious_rate <= 50.0, "spurious_rate must be in [0, 50]");
  configCheck(spurious_min_pixels >= 1 && spurious_max_pixels >= spurious_min_pixels,
              "need 1 <= spurious_min_pixels <= spurious_max_pixels");
  configCheck(confusion_top_k >= 1, "confusion_top_k must be >= 1");
  configCheck(instance_noise >= 0 && feature_noise >= 0 && caption_noise >= 0,
              "noise levels must be >= 0");
  configCheck(feature_noise_spread >= 1.0 && feature_noise_spread <= 10.0,
              "feature_noise_spread must be in [1, 10]");
}

OracleConfig OracleConfig::perfect() {
  OracleConfig c;
  c.miss_rate = c.split_rate = c.merge_rate = 0.0;
  c.max_boundary_shift = 0;
  c.boundary_jitter = 0.0;
  c.spurious_rate = 0.0;
  c.min_score = 1.0;
  c.low_score_rate = 0.0;
  c.confusion_rate = 0.0;
  c.instance_noise = c.feature_noise = c.caption_noise = 0.0;
  c.feature_noise_spread = 1.0;
  return c;
}

namespace {

// Independent random streams, so that e.g. changing the miss rate does not reshuffle boundaries.
enum Stream : std::uint64_t {
  kMiss = 11, kMerge, kSplit, kBoundary, kScore, kFeature, kCaption, kSpurious, kInstance,
  kExtract, kConfuse, kAttributes, kCaptionNoise, kNoiseLevel
};

constexpr int kMinMaskPixels = 10;  // masks that end up smaller are dropped

const std::vector<const char*>& colours() {
  static const std::vector<const char*> k{"white", "black", "grey",  "brown", "beige",
                                          "red",   "blue",  "green", "yellow", "dark brown"};
  return k;
}
const std::vector<const char*>& materials() {
  static const std::vector<const char*> k{"wooden", "metal", "plastic", "fabric", "leather",
                                          "glass", "ceramic"};
  return k;
}
const std::vector<const char*>& sizes() {
  static const std::vector<const char*> k{"small", "large", "tall", "low"};
  return k;
}

struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  void add(int x, int y) {
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
  bool empty() const { return x1 < x0; }
};

Box boundsOf(const MaskImage& m) {
  Box b;
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x)
      if (m(x, y)) b.add(x, y);
  return b;
}

std::size_t countPixels(const MaskImage& m) {
  return static_cast<std::size_t>(std::count_if(m.pixels().begin(), m.pixels().end(),
                                                [](std::uint8_t v) { return v != 0; }));
}

/// Square (Chebyshev) erosion or dilation of radius r; pixels outside the image are ignored.
void morph(MaskImage& m, int r, bool dilate) {
  if (r <= 0) return;
  const Box b = boundsOf(m);
  if (b.empty()) return;
  const int W = m.width(), H = m.height();
  const int x0 = std::max(0, b.x0 - r), x1 = std::min(W - 1, b.x1 + r);
  const int y0 = std::max(0, b.y0 - r), y1 = std::min(H - 1, b.y1 + r);
  MaskImage tmp(W, H);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      std::uint8_t v = dilate ? 0 : 1;
      for (int xx = std::max(0, x - r); xx <= std::min(W - 1, x + r); ++xx)
        v = dilate ? (v | m(xx, y)) : (v & m(xx, y));
      tmp(x, y) = v;
    }
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      std::uint8_t v = dilate ? 0 : 1;
      for (int yy = std::max(0, y - r); yy <= std::min(H - 1, y + r); ++yy)
        v = dilate ? (v | tmp(x, yy)) : (v & tmp(x, yy));
      m(x, y) = v;
    }
}

/// Flips each pixel of the inner and outer 4-connected boundary with probability p.
void jitter(MaskImage& m, double p, Rng& rng) {
  if (p <= 0) return;
  const Box b = boundsOf(m);
  if (b.empty()) return;
  const int W = m.width(), H = m.height();
  std::vector<std::pair<int, int>> flips;
  for (int y = std::max(0, b.y0 - 1); y <= std::min(H - 1, b.y1 + 1); ++y)
    for (int x = std::max(0, b.x0 - 1); x <= std::min(W - 1, b.x1 + 1); ++x) {
      const std::uint8_t v = m(x, y);
      const bool edge = (x > 0 && m(x - 1, y) != v) || (x + 1 < W && m(x + 1, y) != v) ||
                        (y > 0 && m(x, y - 1) != v) || (y + 1 < H && m(x, y + 1) != v);
      if (edge && rng.chance(p)) flips.emplace_back(x, y);
    }
  for (auto [x, y] : flips) m(x, y) = m(x, y) ? 0 : 1;
}

/// Splits pixel indices into `parts` slabs of about equal area across the major axis.
std::vector<std::vector<int>> splitAlongMajorAxis(const std::vector<int>& pixels, int width,
                                                  int parts, Rng& rng) {
  double mx = 0, my = 0;
  for (int p : pixels) {
    mx += p % width;
    my += p / width;
  }
  const double n = static_cast<double>(pixels.size());
  mx /= n;
  my /= n;
  double cxx = 0, cyy = 0, cxy = 0;
  for (int p : pixels) {
    const double dx = p % width - mx, dy = p / width - my;
    cxx += dx * dx;
    cyy += dy * dy;
    cxy += dx * dy;
  }
  const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy);
  const double ux = std::cos(angle), uy = std::sin(angle);
  std::vector<double> t(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i)
    t[i] = (pixels[i] % width - mx) * ux + (pixels[i] / width - my) * uy;
  std::vector<double> sorted = t;
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> cuts;
  for (int k = 1; k < parts; ++k) {
    const double q = (k + rng.uniform(-0.25, 0.25)) / parts;
    cuts.push_back(sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * n))]);
  }
  std::vector<std::vector<int>> out(static_cast<std::size_t>(parts));
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    std::size_t k = 0;
    while (k < cuts.size() && t[i] >= cuts[k]) ++k;
    out[k].push_back(pixels[i]);
  }
  std::erase_if(out, [](const auto& v) { return v.empty(); });
  return out;
}

/// A filled ellipse of about `area` pixels at a random place.
MaskImage spuriousBlob(int W, int H, double area, Rng& rng) {
  MaskImage m(W, H);
  const double aspect = std::exp(rng.uniform(std::log(0.5), std::log(2.0)));
  const double a = std::sqrt(area * aspect / M_PI), b = std::sqrt(area / (aspect * M_PI));
  const double angle = rng.uniform(0, M_PI), c = std::cos(angle), s = std::sin(angle);
  const double cx = rng.uniform(0, W), cy = rng.uniform(0, H);
  const int r = static_cast<int>(std::ceil(std::max(a, b)));
  for (int y = std::max(0, static_cast<int>(cy) - r); y <= std::min(H - 1, static_cast<int>(cy) + r); ++y)
    for (int x = std::max(0, static_cast<int>(cx) - r); x <= std::min(W - 1, static_cast<int>(cx) + r); ++x) {
      const double dx = x - cx, dy = y - cy;
      const double u = (dx * c + dy * s) / a, v = (-dx * s + dy * c) / b;
      if (u * u + v * v <= 1.0) m(x, y) = 1;
    }
  return m;
}

std::string withArticle(const std::string& phrase) {
  const char c = phrase.empty() ? 'x' : phrase[0];
  const bool vowel = c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u';
  return (vowel ? "an " : "a ") + phrase;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

OraclePerception::OraclePerception(std::map<std::uint32_t, std::string> labels,
                                   const TextEncoder& encoder, OracleConfig config,
                                   std::vector<std::string> vocabulary, fs::path instance_dir)
    : labels_(std::move(labels)), encoder_(&encoder), config_(config),
      instance_dir_(std::move(instance_dir)) {
  try {
    config_.validate();
  } catch (const ConfigError& e) {
    throw InputError(std::string("oracle config: ") + e.what());
  }
  if (vocabulary.empty()) vocabulary = encoder.knownTexts();
  std::map<std::string, std::size_t> index;
  const auto add = [&](const std::string& text) {
    const std::string key = detail::normalizeText(text);
    if (key.empty()) throw InputError("oracle: empty class name");
    auto [it, inserted] = index.emplace(key, vocabulary_.size());
    if (inserted) vocabulary_.push_back(text);
    return it->second;
  };
  for (const auto& v : vocabulary) add(v);
  for (const auto& [id, label] : labels_) label_class_[id] = add(label);

  class_features_ = FeatureMatrix(vocabulary_.size(), encoder.dim());
  for (std::size_t i = 0; i < vocabulary_.size(); ++i) {
    FeatureMatrix f;
    try {
      f = encoder.encode({vocabulary_[i]});
    } catch (const InputError& e) {
      throw InputError(std::string("oracle: class '") + vocabulary_[i] + "' cannot be encoded: " +
                       e.what());
    }
    std::copy(f.row(0).begin(), f.row(0).end(), class_features_.row(i).begin());
  }
  const auto sim = class_features_.dotMatrix(class_features_);
  const std::size_t n = vocabulary_.size();
  similar_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::size_t> others;
    for (std::size_t j = 0; j < n; ++j)
      if (j != i && sim[i * n + j] < 0.9999f) others.push_back(j);  // skip synonyms (same row)
    std::stable_sort(others.begin(), others.end(),
                     [&](std::size_t a, std::size_t b) { return sim[i * n + a] > sim[i * n + b]; });
    if (others.size() > static_cast<std::size_t>(config_.confusion_top_k))
      others.resize(static_cast<std::size_t>(config_.confusion_top_k));
    similar_[i] = std::move(others);
  }
}

OraclePerception OraclePerception::fromScan(const fs::path& scan, const TextEncoder& encoder,
                                            OracleConfig config) {
  return OraclePerception(readObjectLabels(scan / "gt" / "objects.json"), encoder, config, {},
                          scan / "instance");
}

std::vector<std::string> OraclePerception::similarClasses(const std::string& cls) const {
  const std::string key = detail::normalizeText(cls);
  for (std::size_t i = 0; i < vocabulary_.size(); ++i) {
    if (detail::normalizeText(vocabulary_[i]) != key) continue;
    std::vector<std::string> out;
    for (auto j : similar_[i]) out.push_back(vocabulary_[j]);
    return out;
  }
  return {};
}

std::size_t OraclePerception::shownClass(std::uint32_t instance, std::uint64_t key,
                                         bool* confused) const {
  const std::size_t truth = label_class_.at(instance);
  Rng rng(combine(key, kConfuse));
  *confused = false;
  if (rng.chance(config_.confusion_rate) && !similar_[truth].empty()) {
    *confused = true;
    return similar_[truth][rng.below(similar_[truth].size())];
  }
  return truth;
}

std::vector<double> OraclePerception::objectBase(std::size_t shown,
                                                 std::uint64_t offset_key) const {
  const auto t = class_features_.row(shown);
  std::vector<double> base(t.begin(), t.end());
  if (config_.instance_noise > 0) {
    Rng rng(combine(config_.seed, kInstance, offset_key));
    for (double& x : base) x += config_.instance_noise * rng.normal();
  }
  return base;
}

std::vector<float> OraclePerception::noisyFeature(const std::vector<double>& base, double sigma,
                                                  std::uint64_t key) const {
  Rng rng(key);
  std::vector<float> f(base.size());
  for (std::size_t i = 0; i < base.size(); ++i)
    f[i] = static_cast<float>(base[i] + (sigma > 0 ? sigma * rng.normal() : 0.0));
  normalize(f);
  return f;
}

std::vector<float> OraclePerception::visualFeature(const std::vector<double>& base,
                                                   std::uint64_t key) const {
  Rng rng(combine(key, kNoiseLevel));
  const double spread = std::log(config_.feature_noise_spread);
  const double sigma = config_.feature_noise * std::exp(spread > 0 ? rng.uniform(-spread, spread) : 0.0);
  return noisyFeature(base, sigma, combine(key, kFeature));
}

std::string OraclePerception::caption(std::size_t shown, std::uint64_t attribute_key,
                                      std::uint64_t key) const {
  // An object keeps its colour, material and size across views; each view names a subset.
  Rng attributes(combine(config_.seed, kAttributes, attribute_key));
  const std::string colour = colours()[attributes.below(colours().size())];
  const std::string material = materials()[attributes.below(materials().size())];
  const std::string size = sizes()[attributes.below(sizes().size())];
  const std::string& cls = vocabulary_[shown];
  Rng rng(combine(key, kCaption));
  const double u = rng.uniform();
  if (u < 0.35) return withArticle(colour + " " + material + " " + cls);
  if (u < 0.65) return withArticle(colour + " " + cls);
  if (u < 0.80) return withArticle(material + " " + cls);
  if (u < 0.92) return withArticle(size + " " + colour + " " + cls);
  return withArticle(cls);
}

std::vector<float> OraclePerception::captionFeature(const std::string& text,
                                                    std::uint64_t key) const {
  const FeatureMatrix f = encoder_->encode({text});
  const auto r = f.row(0);
  return noisyFeature(std::vector<double>(r.begin(), r.end()), config_.caption_noise,
                      combine(key, kCaptionNoise));
}

LabelImage16 OraclePerception::instanceImage(const Frame& frame) const {
  if (instance_dir_.empty())
    throw InputError("oracle perception has no instance image folder for frame " + frame.id);
  const std::string id = frame.id.empty() ? std::to_string(frame.index) : frame.id;
  const fs::path file = instance_dir_ / (id + ".png");
  if (!fs::exists(file)) throw InputError(file, "instance image not found (the oracle needs it)");
  LabelImage16 image = readPng16(file);
  const int w = frame.depth.empty() ? frame.color.width() : frame.depth.width();
  const int h = frame.depth.empty() ? frame.color.height() : frame.depth.height();
  if (w > 0 && h > 0 && (image.width() != w || image.height() != h))
    image = resizeNearest(image, w, h);
  return image;
}

FrameDetections OraclePerception::detect(const Frame& frame) {
  const std::string id = frame.id.empty() ? std::to_string(frame.index) : frame.id;
  return detectImpl(instanceImage(frame), id, nullptr,
                    (instance_dir_ / (id + ".png")).string());
}

FrameDetections OraclePerception::detect(const LabelImage16& instances,
                                         const std::string& frame_key,
                                         std::vector<OracleTruth>* truth) const {
  return detectImpl(instances, frame_key, truth, "frame " + frame_key);
}

namespace {

// The objects an instance image shows.
struct VisibleObjects {
  std::map<std::uint32_t, std::vector<int>> pixels;  // id → pixel indices (row-major)
  // (smaller id, larger id) → shared boundary length
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> contact;
};

// Visible pixels per object and shared boundary lengths (4-adjacent pixel pairs) between objects.
VisibleObjects visibleObjects(const LabelImage16& image) {
  const int W = image.width(), H = image.height();
  VisibleObjects v;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::uint32_t id = image(x, y);
      if (id == 0) continue;
      v.pixels[id].push_back(y * W + x);
      const auto touch = [&](std::uint32_t other) {
        if (other != 0 && other != id) ++v.contact[{std::min(id, other), std::max(id, other)}];
      };
      if (x + 1 < W) touch(image(x + 1, y));
      if (y + 1 < H) touch(image(x, y + 1));
    }
  return v;
}

MaskImage maskOf(const std::vector<int>& px, int W, int H) {
  MaskImage m(W, H);
  for (int p : px) m.data()[p] = 1;
  return m;
}

// A mask before boundary noise and scoring.
struct Candidate {
  MaskImage mask;
  OracleTruth truth;
  std::uint64_t key = 0;        // seeds boundary, score and feature noise
  std::vector<double> base;     // feature before per-detection noise
  std::size_t shown = 0;        // vocabulary index shown by the caption
  std::uint64_t attribute_key = 0;
  bool spurious = false;
};

// A candidate with its final mask, score, features and caption.
struct ScoredDetection {
  MaskImage mask;
  float score;
  std::vector<float> feature, caption_feature;
  std::string caption;
  OracleTruth truth;
};

}  // namespace

// The steps of one detectImpl call; each knows the oracle, the frame's size and its seed. A
// nested class, so that it may use the oracle's private helpers.
class OraclePerception::FrameDetector {
 public:
  FrameDetector(const OraclePerception& oracle, int W, int H, std::uint64_t frame_seed)
      : o_(oracle), config_(oracle.config_), W_(W), H_(H), frame_seed_(frame_seed) {}

  void requireClassLabels(const VisibleObjects& visible, const std::string& source) const {
    for (const auto& [id, px] : visible.pixels)
      if (!o_.label_class_.count(id))
        throw InputError(source + ": instance id " + std::to_string(id) +
                         " has no class label (not in the oracle's label table)");
  }

  // Detectable objects that are not missed, in id order.
  std::vector<std::uint32_t> detectedObjects(const VisibleObjects& visible) const {
    std::vector<std::uint32_t> detected;
    for (const auto& [id, px] : visible.pixels) {
      if (static_cast<int>(px.size()) < config_.min_object_pixels) continue;
      if (Rng(combine(frame_seed_, kMiss, id)).chance(config_.miss_rate)) continue;
      detected.push_back(id);
    }
    return detected;
  }

  // Under-segmentation: touching detected pairs, longest shared boundary first, each object at
  // most once; each merged object maps to its partner.
  std::map<std::uint32_t, std::uint32_t> mergedPartners(
      const VisibleObjects& visible, const std::vector<std::uint32_t>& detected) const {
    const auto isDetected = [&](std::uint32_t id) {
      return std::binary_search(detected.begin(), detected.end(), id);
    };
    std::vector<std::pair<std::pair<std::uint32_t, std::uint32_t>, int>> pairs;
    for (const auto& [ab, n] : visible.contact)
      if (n >= config_.touch_min_pixels && isDetected(ab.first) && isDetected(ab.second))
        pairs.emplace_back(ab, n);
    std::stable_sort(pairs.begin(), pairs.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    std::map<std::uint32_t, std::uint32_t> merged_with;
    for (const auto& [ab, n] : pairs) {
      if (merged_with.count(ab.first) || merged_with.count(ab.second)) continue;
      if (!Rng(combine(frame_seed_, kMerge, ab.first, ab.second)).chance(config_.merge_rate))
        continue;
      merged_with[ab.first] = ab.second;
      merged_with[ab.second] = ab.first;
    }
    return merged_with;
  }

  // The detected objects' candidates in id order: a merged pair once (from its smaller id),
  // any other object whole or split into parts.
  std::vector<Candidate> objectCandidates(
      const VisibleObjects& visible, const std::vector<std::uint32_t>& detected,
      const std::map<std::uint32_t, std::uint32_t>& merged_with) const {
    std::vector<Candidate> cands;
    for (std::uint32_t id : detected) {
      if (auto it = merged_with.find(id); it != merged_with.end()) {
        const std::uint32_t other = it->second;
        if (other > id) cands.push_back(mergedCandidate(visible, id, other));
        continue;
      }
      appendPartCandidates(visible, id, cands);
    }
    return cands;
  }

  // Spurious masks: background clutter showing some vocabulary class.
  void appendSpuriousCandidates(std::vector<Candidate>& cands) const {
    Rng rng(combine(frame_seed_, kSpurious));
    const int n = o_.vocabulary_.empty() ? 0 : rng.poisson(config_.spurious_rate);
    for (int j = 0; j < n; ++j) {
      Candidate c;
      c.key = combine(frame_seed_, kSpurious, j + 1);
      Rng blob(c.key);
      const double area = std::exp(blob.uniform(std::log(config_.spurious_min_pixels),
                                                std::log(config_.spurious_max_pixels + 1.0)));
      c.mask = spuriousBlob(W_, H_, area, blob);
      c.truth.kind = OracleTruth::Kind::Spurious;
      c.shown = blob.below(o_.vocabulary_.size());
      c.truth.shown_class = o_.vocabulary_[c.shown];
      c.base = o_.objectBase(c.shown, c.key);
      c.attribute_key = c.key;
      c.spurious = true;
      cands.push_back(std::move(c));
    }
  }

  // Boundaries, scores, features, captions; masks left too small are dropped. Highest score
  // first (stable).
  std::vector<ScoredDetection> scoreCandidates(std::vector<Candidate>& cands) const {
    std::vector<ScoredDetection> outs;
    for (auto& c : cands) {
      Rng rng(combine(c.key, kBoundary));
      const int r = config_.max_boundary_shift > 0
                        ? rng.between(-config_.max_boundary_shift, config_.max_boundary_shift)
                        : 0;
      morph(c.mask, std::abs(r), r > 0);
      jitter(c.mask, config_.boundary_jitter, rng);
      if (countPixels(c.mask) < static_cast<std::size_t>(kMinMaskPixels)) continue;
      ScoredDetection o;
      Rng score(combine(c.key, kScore));
      if (c.spurious)
        o.score = static_cast<float>(score.uniform(0.3, 0.9));
      else if (score.chance(config_.low_score_rate))
        o.score = static_cast<float>(score.uniform(0.1, 0.5));
      else
        o.score = static_cast<float>(score.uniform(config_.min_score, 1.0));
      o.feature = o_.visualFeature(c.base, c.key);
      o.caption = o_.caption(c.shown, c.attribute_key, c.key);
      o.caption_feature = o_.captionFeature(o.caption, c.key);
      o.mask = std::move(c.mask);
      o.truth = std::move(c.truth);
      outs.push_back(std::move(o));
    }
    std::stable_sort(outs.begin(), outs.end(), [](const ScoredDetection& a,
                                                  const ScoredDetection& b) {
      return a.score > b.score;
    });
    return outs;
  }

  // The detections in order; truth, when given, gets one entry per detection.
  FrameDetections frameDetections(std::vector<ScoredDetection>& outs,
                                  std::vector<OracleTruth>* truth) const {
    FrameDetections d;
    d.features = FeatureMatrix(0, o_.encoder_->dim());
    d.caption_features = FeatureMatrix(0, o_.encoder_->dim());
    if (truth) truth->clear();
    for (auto& o : outs) {
      d.masks.push_back(std::move(o.mask));
      d.scores.push_back(o.score);
      d.features.appendRow(o.feature);
      d.captions.push_back(std::move(o.caption));
      d.caption_features.appendRow(o.caption_feature);
      if (truth) truth->push_back(std::move(o.truth));
    }
    return d;
  }

 private:
  // Two touching objects as one mask (id < other).
  Candidate mergedCandidate(const VisibleObjects& visible, std::uint32_t id,
                            std::uint32_t other) const {
    const std::vector<int>& pa = visible.pixels.at(id);
    const std::vector<int>& pb = visible.pixels.at(other);
    Candidate c;
    c.key = combine(frame_seed_, kMerge, id, other);
    std::vector<int> px = pa;
    px.insert(px.end(), pb.begin(), pb.end());
    c.mask = maskOf(px, W_, H_);
    c.truth.kind = OracleTruth::Kind::Merged;
    c.truth.instances = {id, other};
    // A region holding two objects looks like their area-weighted mixture.
    const double na = static_cast<double>(pa.size());
    const double nb = static_cast<double>(pb.size());
    const auto ba = o_.objectBase(o_.label_class_.at(id), id);
    const auto bb = o_.objectBase(o_.label_class_.at(other), other);
    c.base.resize(ba.size());
    for (std::size_t k = 0; k < ba.size(); ++k) c.base[k] = (na * ba[k] + nb * bb[k]) / (na + nb);
    const std::uint32_t larger = na >= nb ? id : other;
    c.shown = o_.label_class_.at(larger);
    c.attribute_key = larger;
    c.truth.shown_class = o_.vocabulary_[c.shown];
    return c;
  }

  // One object whole, or split along its major axis into 2 or 3 parts at the split rate.
  void appendPartCandidates(const VisibleObjects& visible, std::uint32_t id,
                            std::vector<Candidate>& cands) const {
    const auto& px = visible.pixels.at(id);
    std::vector<std::vector<int>> parts{px};
    if (static_cast<int>(px.size()) >= config_.split_min_pixels) {
      Rng rng(combine(frame_seed_, kSplit, id));
      if (rng.chance(config_.split_rate))
        parts = splitAlongMajorAxis(px, W_, rng.chance(0.5) ? 2 : 3, rng);
    }
    for (std::size_t k = 0; k < parts.size(); ++k) {
      Candidate c;
      c.key = combine(frame_seed_, kFeature, id, k);
      c.mask = maskOf(parts[k], W_, H_);
      c.truth.kind = parts.size() > 1 ? OracleTruth::Kind::Part : OracleTruth::Kind::Object;
      c.truth.instances = {id};
      c.shown = o_.shownClass(id, c.key, &c.truth.confused);
      c.truth.shown_class = o_.vocabulary_[c.shown];
      c.base = o_.objectBase(c.shown, id);
      c.attribute_key = id;
      cands.push_back(std::move(c));
    }
  }

  const OraclePerception& o_;
  const OracleConfig& config_;
  int W_, H_;
  std::uint64_t frame_seed_;
};

FrameDetections OraclePerception::detectImpl(const LabelImage16& image,
                                             const std::string& frame_key,
                                             std::vector<OracleTruth>* truth,
                                             const std::string& source) const {
  const FrameDetector detector(*this, image.width(), image.height(),
                               combine(config_.seed, detail::hashString(frame_key)));
  const VisibleObjects visible = visibleObjects(image);
  detector.requireClassLabels(visible, source);
  const std::vector<std::uint32_t> detected = detector.detectedObjects(visible);
  const auto merged_with = detector.mergedPartners(visible, detected);
  std::vector<Candidate> cands = detector.objectCandidates(visible, detected, merged_with);
  detector.appendSpuriousCandidates(cands);
  std::vector<ScoredDetection> outs = detector.scoreCandidates(cands);
  return detector.frameDetections(outs, truth);
}

std::optional<RegionFeatures> OraclePerception::extract(const Frame& frame, const MaskImage& mask) {
  const std::string id = frame.id.empty() ? std::to_string(frame.index) : frame.id;
  return extract(instanceImage(frame), id, mask);
}

std::vector<std::optional<RegionFeatures>> OraclePerception::extractBatch(
    const Frame& frame, std::span<const MaskImage> masks) {
  std::vector<std::optional<RegionFeatures>> out;
  if (masks.empty()) return out;
  const std::string id = frame.id.empty() ? std::to_string(frame.index) : frame.id;
  const LabelImage16 image = instanceImage(frame);
  out.reserve(masks.size());
  for (const MaskImage& m : masks) out.push_back(extract(image, id, m));
  return out;
}

std::optional<RegionFeatures> OraclePerception::extract(const LabelImage16& instances,
                                                        const std::string& frame_key,
                                                        const MaskImage& mask) const {
  if (mask.width() != instances.width() || mask.height() != instances.height())
    throw InputError(fmt::format("oracle extract: mask is {}×{}, frame {} is {}×{}", mask.width(),
                                 mask.height(), frame_key, instances.width(),
                                 instances.height()));
  std::map<std::uint32_t, std::size_t> votes;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask.data()[i] && instances.data()[i] != 0) ++votes[instances.data()[i]];
  std::uint32_t best = 0;
  std::size_t best_votes = 0;
  for (const auto& [id, n] : votes)
    if (n > best_votes) {
      best = id;
      best_votes = n;
    }
  if (best == 0) return std::nullopt;
  if (!label_class_.count(best))
    throw InputError("frame " + frame_key + ": instance id " + std::to_string(best) +
                     " has no class label (not in the oracle's label table)");
  const std::uint64_t key =
      combine(config_.seed, detail::hashString(frame_key), kExtract,
              detail::hashBytes(mask.data(), mask.size()));
  bool confused = false;
  const std::size_t shown = shownClass(best, key, &confused);
  RegionFeatures r;
  r.visual = visualFeature(objectBase(shown, best), key);
  r.caption = caption(shown, best, key);
  r.caption_feature = captionFeature(r.caption, key);
  return r;
}

// ---------------------------------------------------------------------------------------------

std::map<std::uint32_t, std::string> readObjectLabels(const fs::path& objects_json) {
  const nlohmann::json j = loadJsonFile(objects_json);
  if (!j.is_object() || !j.contains("objects") || !j["objects"].is_array())
    throw InputError(objects_json, "expected an object with an \"objects\" array");
  std::map<std::uint32_t, std::string> labels;
  const auto& objects = j["objects"];
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const auto& o = objects[i];
    const std::string where = "objects[" + std::to_string(i) + "]";
    if (!o.is_object()) throw InputError(objects_json, where + " is not an object");
    if (!o.contains("id") || !o["id"].is_number_integer())
      throw InputError(objects_json, where + ": missing integer \"id\"");
    if (!o.contains("label") || !o["label"].is_string())
      throw InputError(objects_json, where + ": missing string \"label\"");
    const auto id = o["id"].get<long long>();
    if (id < 1 || id > 65535)
      throw InputError(objects_json, where + ": id " + std::to_string(id) + " is not in 1..65535");
    if (!labels.emplace(static_cast<std::uint32_t>(id), o["label"].get<std::string>()).second)
      throw InputError(objects_json, where + ": id " + std::to_string(id) + " appears twice");
  }
  return labels;
}

namespace {
std::vector<std::string> instanceFrameIds(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "instance image folder not found");
  std::vector<std::string> ids;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".png") ids.push_back(e.path().stem().string());
  if (ec) throw InputError(dir, "cannot list folder: " + ec.message());
  if (ids.empty()) throw InputError(dir, "no instance images (<frame id>.png)");
  const auto numeric = [](const std::string& s) {
    return !s.empty() && s.size() < 19 && std::all_of(s.begin(), s.end(), [](char c) {
      return c >= '0' && c <= '9';
    });
  };
  std::sort(ids.begin(), ids.end(), [&](const std::string& a, const std::string& b) {
    if (numeric(a) && numeric(b)) return std::stoll(a) < std::stoll(b);
    return a < b;
  });
  return ids;
}
}  // namespace

OracleSummary writeOraclePerception(const fs::path& scan, const OracleConfig& config,
                                    const TextEncoder& encoder, Progress* progress,
                                    const PerceptionWriteOptions& write) {
  const OraclePerception oracle = OraclePerception::fromScan(scan, encoder, config);
  const auto ids = instanceFrameIds(scan / "instance");
  AtomicDirectory out(scan / "perception");
  std::vector<std::size_t> counts(ids.size(), 0);
  std::vector<std::exception_ptr> errors(ids.size());
  if (progress) progress->begin("oracle perception", ids.size());
  const long n = static_cast<long>(ids.size());
#pragma omp parallel for schedule(dynamic)
  for (long i = 0; i < n; ++i) {
    try {
      const fs::path png = scan / "instance" / (ids[i] + ".png");
      const FrameDetections d = oracle.detectImpl(readPng16(png), ids[i], nullptr, png.string());
      writePerceptionFrame(out.path() / (ids[i] + ".npz"), d, write);
      counts[i] = d.size();
    } catch (...) {
      errors[i] = std::current_exception();
    }
    if (progress) progress->advance();
  }
  if (progress) progress->finish();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  OracleSummary summary;
  summary.frames = ids.size();
  summary.detections = std::accumulate(counts.begin(), counts.end(), std::size_t{0});
  summary.encoder = encoder.name();
  nlohmann::json info;
  info["source"] = "oracle";
  info["format_version"] = 1;
  info["encoder"] = encoder.name();
  info["dim"] = encoder.dim();
  info["frames"] = summary.frames;
  info["detections"] = summary.detections;
  info["config"] = toJson(config);
  info["vocabulary"] = oracle.vocabulary();
  writeFileAtomic(out.path() / "oracle.json", [&](std::ostream& os) { os << info.dump(2) << "\n"; });
  out.commit();
  return summary;
}

}  // namespace og
