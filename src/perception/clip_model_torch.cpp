// libog_torch.so: the TorchScript CLIP towers and mask models (libtorch, OG_WITH_TORCH).
#include <fmt/format.h>
#include <ATen/Parallel.h>
#include <torch/script.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <thread>

#include "og/core/error.hpp"
#include "og/perception/clip_model.hpp"
#include "og/perception/clip_tokenizer.hpp"
#include "og/perception/segmenter.hpp"
#include "torch_backend.hpp"

namespace og {
namespace {

/// First line of a libtorch error (the rest is a C++/TorchScript backtrace).
std::string firstLine(const std::exception& e) {
  std::string s = e.what();
  const auto eol = s.find('\n');
  return eol == std::string::npos ? s : s.substr(0, eol);
}

std::string shapeText(const at::Tensor& t) {
  std::string s = "(";
  for (int64_t d = 0; d < t.dim(); ++d) s += (d ? "," : "") + std::to_string(t.size(d));
  return s + ")";
}

/// Intra-op threads for every libtorch call of this process (0 = all hardware threads).
void setThreads(int threads) {
  const int n = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  if (at::get_num_threads() != n) at::set_num_threads(n);
}

torch::jit::Module loadModule(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(file, "model file not found");
  try {
    torch::jit::Module m = torch::jit::load(file.string(), torch::kCPU);
    m.eval();
    return m;
  } catch (const std::exception& e) {
    throw InputError(file, "not a TorchScript model: " + firstLine(e));
  }
}

/// forward(input) as a (rows, dim) float tensor; InputError naming the file otherwise.
at::Tensor forwardRows(torch::jit::Module& module, const at::Tensor& input,
                       const std::filesystem::path& file, const std::string& expected_input) {
  c10::IValue out;
  try {
    out = module.forward({input});
  } catch (const std::exception& e) {
    throw InputError(file, fmt::format("fails on {} input {}: {}", expected_input,
                                       shapeText(input), firstLine(e)));
  }
  if (!out.isTensor())
    throw InputError(file, "forward must return one tensor (the embeddings), not " +
                               out.tagKind());
  return out.toTensor().to(torch::kFloat32).contiguous();
}

FeatureMatrix toFeatures(const at::Tensor& rows, bool normalize) {
  FeatureMatrix out(static_cast<std::size_t>(rows.size(0)), static_cast<std::size_t>(rows.size(1)));
  std::copy_n(rows.data_ptr<float>(), rows.numel(), out.data());
  for (std::size_t r = 0; r < out.rows(); ++r)
    for (float v : out.row(r))
      if (!std::isfinite(v)) throw InputError("the CLIP model returned a non-finite feature");
  if (normalize) out.normalizeRows();
  return out;
}

void checkRows(const at::Tensor& rows, int64_t batch, int dim, const std::filesystem::path& file,
               const std::string& input) {
  if (rows.dim() != 2 || rows.size(0) != batch || rows.size(1) != dim)
    throw InputError(file, fmt::format("maps {} to {}, but clip.json says ({},{}) (embed_dim {})",
                                       input, shapeText(rows), batch, dim, dim));
}

// ---------------------------------------------------------------- image tower

class TorchImageTower : public detail::ImageTower {
 public:
  TorchImageTower(const std::filesystem::path& model_dir, const ClipRuntimeConfig& config)
      : info_(loadClipModelInfo(model_dir)), config_(config) {
    setThreads(config.threads);
    module_ = loadModule(info_.image_model);
    const int s = info_.image_size;
    torch::InferenceMode guard;
    const at::Tensor probe = torch::zeros({1, 3, s, s});
    checkRows(forwardRows(module_, probe, info_.image_model,
                          "image_size " + std::to_string(s) + " from clip.json:"),
              1, info_.embed_dim, info_.image_model, fmt::format("(1,3,{},{})", s, s));
  }

  const ClipModelInfo& info() const override { return info_; }

  FeatureMatrix encodeImages(std::span<const ColorImage> crops) const override {
    const int s = info_.image_size;
    FeatureMatrix out(0, static_cast<std::size_t>(info_.embed_dim));
    if (crops.empty()) return out;
    std::lock_guard lock(mutex_);
    setThreads(config_.threads);
    torch::InferenceMode guard;
    const auto batch = static_cast<std::size_t>(config_.batch_size);
    float scale[3], shift[3];
    for (int c = 0; c < 3; ++c) {
      scale[c] = 1.0f / (255.0f * info_.std[c]);
      shift[c] = -info_.mean[c] / info_.std[c];
    }
    const std::size_t plane = static_cast<std::size_t>(s) * s;
    for (std::size_t first = 0; first < crops.size(); first += batch) {
      const std::size_t n = std::min(batch, crops.size() - first);
      at::Tensor input = torch::empty({static_cast<int64_t>(n), 3, s, s});
      float* p = input.data_ptr<float>();
      for (std::size_t b = 0; b < n; ++b) {
        const ColorImage& crop = crops[first + b];
        if (crop.width() != s || crop.height() != s)
          throw InputError(fmt::format("crop {} is {}×{}, the model takes {}×{}", first + b,
                                       crop.width(), crop.height(), s, s));
        float* r = p + b * 3 * plane;
        float* g = r + plane;
        float* bl = g + plane;
        const Rgb8* px = crop.data();
        for (std::size_t i = 0; i < plane; ++i) {
          r[i] = px[i].r * scale[0] + shift[0];
          g[i] = px[i].g * scale[1] + shift[1];
          bl[i] = px[i].b * scale[2] + shift[2];
        }
      }
      const at::Tensor rows = forwardRows(module_, input, info_.image_model, "image");
      checkRows(rows, static_cast<int64_t>(n), info_.embed_dim, info_.image_model,
                fmt::format("({},3,{},{})", n, s, s));
      const FeatureMatrix part = toFeatures(rows, info_.normalize);
      for (std::size_t r = 0; r < part.rows(); ++r) out.appendRow(part.row(r));
    }
    return out;
  }

 private:
  ClipModelInfo info_;
  ClipRuntimeConfig config_;
  mutable torch::jit::Module module_;
  mutable std::mutex mutex_;
};

// ---------------------------------------------------------------- text tower

class TorchTextTower : public detail::TextTower {
 public:
  TorchTextTower(const std::filesystem::path& model_dir, const ClipRuntimeConfig& config)
      : info_(loadClipModelInfo(model_dir)), config_(config), tokenizer_(info_.vocabulary.empty() ? ClipTokenizer::builtin() : ClipTokenizer(info_.vocabulary)) {
    setThreads(config.threads);
    module_ = loadModule(info_.text_model);
    torch::InferenceMode guard;
    const auto tokens = tokenizer_.tokenize("a photo", info_.context_length);
    const at::Tensor probe =
        torch::tensor(std::vector<int64_t>(tokens.begin(), tokens.end()), torch::kInt64)
            .reshape({1, info_.context_length});
    checkRows(forwardRows(module_, probe, info_.text_model,
                          "context_length " + std::to_string(info_.context_length) +
                              " from clip.json:"),
              1, info_.embed_dim, info_.text_model,
              fmt::format("(1,{}) tokens", info_.context_length));
  }

  const ClipModelInfo& info() const override { return info_; }

  FeatureMatrix encode(const std::vector<std::string>& texts) const override {
    const int length = info_.context_length;
    FeatureMatrix out(0, static_cast<std::size_t>(info_.embed_dim));
    if (texts.empty()) return out;
    std::lock_guard lock(mutex_);
    setThreads(config_.threads);
    torch::InferenceMode guard;
    const auto batch = static_cast<std::size_t>(config_.batch_size);
    for (std::size_t first = 0; first < texts.size(); first += batch) {
      const std::size_t n = std::min(batch, texts.size() - first);
      at::Tensor input = torch::empty({static_cast<int64_t>(n), length}, torch::kInt64);
      int64_t* p = input.data_ptr<int64_t>();
      for (std::size_t b = 0; b < n; ++b) {
        const auto ids = tokenizer_.tokenize(texts[first + b], length);
        std::copy(ids.begin(), ids.end(), p + b * static_cast<std::size_t>(length));
      }
      const at::Tensor rows = forwardRows(module_, input, info_.text_model, "tokens");
      checkRows(rows, static_cast<int64_t>(n), info_.embed_dim, info_.text_model,
                fmt::format("({},{}) tokens", n, length));
      const FeatureMatrix part = toFeatures(rows, true);  // TextEncoder rows are unit length
      for (std::size_t r = 0; r < part.rows(); ++r) out.appendRow(part.row(r));
    }
    return out;
  }

 private:
  ClipModelInfo info_;
  ClipRuntimeConfig config_;
  ClipTokenizer tokenizer_;
  mutable torch::jit::Module module_;
  mutable std::mutex mutex_;
};

// ---------------------------------------------------------------- mask models

class TorchScriptSegmenter : public Segmenter {
 public:
  TorchScriptSegmenter(std::filesystem::path file, int threads)
      : file_(std::move(file)), threads_(threads), module_(loadModule(file_)) {}

  std::string name() const override { return "torchscript:" + file_.filename().string(); }

  SegmentedMasks segment(const Frame& frame) override {
    SegmentedMasks out;
    const int w = frame.color.width(), h = frame.color.height();
    if (frame.color.empty()) return out;
    setThreads(threads_);
    torch::InferenceMode guard;
    at::Tensor input = torch::empty({1, 3, h, w}, torch::kUInt8);
    std::uint8_t* p = input.data_ptr<std::uint8_t>();
    const std::size_t plane = static_cast<std::size_t>(w) * h;
    const Rgb8* px = frame.color.data();
    for (std::size_t i = 0; i < plane; ++i) {
      p[i] = px[i].r;
      p[plane + i] = px[i].g;
      p[2 * plane + i] = px[i].b;
    }
    c10::IValue result;
    try {
      result = module_.forward({input});
    } catch (const std::exception& e) {
      throw InputError(file_, fmt::format("fails on uint8 (1,3,{},{}) input: {}", h, w, firstLine(e)));
    }
    if (!result.isTuple() || result.toTuple()->elements().size() != 2)
      throw InputError(file_, "forward must return a tuple (masks, scores)");
    const auto& elements = result.toTuple()->elements();
    if (!elements[0].isTensor() || !elements[1].isTensor())
      throw InputError(file_, "forward must return two tensors (masks, scores)");
    at::Tensor masks = elements[0].toTensor();
    at::Tensor scores = elements[1].toTensor().to(torch::kFloat32).contiguous();
    if (masks.dim() != 3 || masks.size(1) != h || masks.size(2) != w)
      throw InputError(file_, fmt::format("returns masks {} for a {}×{} image; expected (M,{},{})",
                                          shapeText(masks), w, h, h, w));
    if (scores.dim() != 1 || scores.size(0) != masks.size(0))
      throw InputError(file_, fmt::format("returns scores {} for {} masks", shapeText(scores),
                                          masks.size(0)));
    masks = (masks.scalar_type() == torch::kBool ? masks : masks.to(torch::kFloat32) > 0.5)
                .to(torch::kUInt8)
                .contiguous();
    const std::uint8_t* m = masks.data_ptr<std::uint8_t>();
    const float* s = scores.data_ptr<float>();
    for (int64_t k = 0; k < masks.size(0); ++k) {
      if (!std::isfinite(s[k])) throw InputError(file_, "returns a non-finite score");
      MaskImage mask(w, h);
      std::copy_n(m + static_cast<std::size_t>(k) * plane, plane, mask.data());
      if (std::none_of(mask.data(), mask.data() + plane, [](std::uint8_t v) { return v != 0; }))
        continue;  // empty masks carry nothing to lift
      out.masks.push_back(std::move(mask));
      out.scores.push_back(std::clamp(s[k], 0.0f, 1.0f));
    }
    return out;
  }

 private:
  std::filesystem::path file_;
  int threads_;
  torch::jit::Module module_;
};

}  // namespace
}  // namespace og

extern "C" __attribute__((visibility("default"))) void og_torch_backend(og::detail::TorchBackend* out) {
  out->image = [](const std::filesystem::path& dir, const og::ClipRuntimeConfig& config)
      -> std::unique_ptr<og::detail::ImageTower> {
    return std::make_unique<og::TorchImageTower>(dir, config);
  };
  out->text = [](const std::filesystem::path& dir, const og::ClipRuntimeConfig& config)
      -> std::unique_ptr<og::detail::TextTower> {
    return std::make_unique<og::TorchTextTower>(dir, config);
  };
  out->segmenter = [](const std::filesystem::path& file, int threads) -> std::unique_ptr<og::Segmenter> {
    return std::make_unique<og::TorchScriptSegmenter>(file, threads);
  };
}
