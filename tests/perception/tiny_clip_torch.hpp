#pragma once
// CLIP-shaped TorchScript models with random weights, built with libtorch's C++ API for tests and
// benchmarks: a ViT image tower and a causal text tower, as open_clip's exported ones behave
// (image (B,3,S,S) float → (B,D); tokens (B,L) int64 → (B,D), features at the end token).
#include <fmt/format.h>
#include <torch/script.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

namespace og::testing {

struct TinyClipSpec {
  int image_size = 32, patch = 16, width = 32, layers = 1, heads = 2;
  int text_width = 32, text_layers = 1, text_heads = 2, context = 77, vocab = 49408;
  int embed_dim = 16;
};

using Weights = std::map<std::string, torch::Tensor>;

inline torch::Tensor randn(std::vector<int64_t> shape, double scale) {
  return torch::randn(shape) * scale;
}

/// Per-layer transformer weights stacked over layers (prefix-free names).
inline void addBlocks(Weights& w, int layers, int width) {
  const double s = 1.0 / std::sqrt(static_cast<double>(width));
  w["ln1_w"] = 1 + randn({layers, width}, 0.1);
  w["ln1_b"] = randn({layers, width}, 0.1);
  w["in_w"] = randn({layers, 3 * width, width}, s);
  w["in_b"] = randn({layers, 3 * width}, 0.1);
  w["out_w"] = randn({layers, width, width}, s);
  w["out_b"] = randn({layers, width}, 0.1);
  w["ln2_w"] = 1 + randn({layers, width}, 0.1);
  w["ln2_b"] = randn({layers, width}, 0.1);
  w["fc1_w"] = randn({layers, 4 * width, width}, s);
  w["fc1_b"] = randn({layers, 4 * width}, 0.1);
  w["fc2_w"] = randn({layers, width, 4 * width}, s / 2);
  w["fc2_b"] = randn({layers, width}, 0.1);
}

inline Weights imageWeights(const TinyClipSpec& c) {
  Weights w;
  const int grid = c.image_size / c.patch;
  w["conv_w"] = randn({c.width, 3, c.patch, c.patch}, 1.0 / (c.patch * std::sqrt(3.0)));
  w["cls"] = randn({c.width}, 0.5);
  w["pos"] = randn({grid * grid + 1, c.width}, 0.1);
  w["ln_pre_w"] = 1 + randn({c.width}, 0.1);
  w["ln_pre_b"] = randn({c.width}, 0.1);
  addBlocks(w, c.layers, c.width);
  w["ln_post_w"] = 1 + randn({c.width}, 0.1);
  w["ln_post_b"] = randn({c.width}, 0.1);
  w["proj"] = randn({c.width, c.embed_dim}, 1.0 / std::sqrt(static_cast<double>(c.width)));
  return w;
}

inline Weights textWeights(const TinyClipSpec& c) {
  Weights w;
  w["tok"] = randn({c.vocab, c.text_width}, 0.5);
  w["pos"] = randn({c.context, c.text_width}, 0.1);
  addBlocks(w, c.text_layers, c.text_width);
  w["ln_final_w"] = 1 + randn({c.text_width}, 0.1);
  w["ln_final_b"] = randn({c.text_width}, 0.1);
  w["proj"] = randn({c.text_width, c.embed_dim}, 1.0 / std::sqrt(static_cast<double>(c.text_width)));
  return w;
}

/// TorchScript source of one pre-norm residual block with QuickGELU (OpenAI CLIP's).
inline std::string blockSource(int width, int heads, bool causal) {
  return fmt::format(R"(
def block(self, x, i: int):
    B = x.size(0)
    T = x.size(1)
    h = torch.layer_norm(x, [{W}], self.ln1_w[i], self.ln1_b[i])
    qkv = torch.matmul(h, self.in_w[i].t()) + self.in_b[i]
    q, k, v = qkv.chunk(3, -1)
    q = q.reshape(B, T, {H}, {HD}).transpose(1, 2)
    k = k.reshape(B, T, {H}, {HD}).transpose(1, 2)
    v = v.reshape(B, T, {H}, {HD}).transpose(1, 2)
    a = torch.matmul(q, k.transpose(-2, -1)) * {SCALE}
    if {CAUSAL}:
        a = a + torch.full([T, T], float('-inf')).triu(1)
    a = torch.softmax(a, -1)
    o = torch.matmul(a, v).transpose(1, 2).reshape(B, T, {W})
    x = x + torch.matmul(o, self.out_w[i].t()) + self.out_b[i]
    h = torch.layer_norm(x, [{W}], self.ln2_w[i], self.ln2_b[i])
    h = torch.matmul(h, self.fc1_w[i].t()) + self.fc1_b[i]
    h = h * torch.sigmoid(1.702 * h)
    return x + torch.matmul(h, self.fc2_w[i].t()) + self.fc2_b[i]
)",
                     fmt::arg("W", width), fmt::arg("H", heads), fmt::arg("HD", width / heads),
                     fmt::arg("SCALE", 1.0 / std::sqrt(static_cast<double>(width / heads))),
                     fmt::arg("CAUSAL", causal ? "True" : "False"));
}

inline torch::jit::Module makeModule(const std::string& name, const Weights& w) {
  torch::jit::Module m(name);
  for (const auto& [key, value] : w) m.register_parameter(key, value, false);
  return m;
}

inline torch::jit::Module imageModule(const TinyClipSpec& c, const Weights& w) {
  torch::jit::Module m = makeModule("ImageTower", w);
  m.define(blockSource(c.width, c.heads, false) + fmt::format(R"(
def forward(self, x):
    x = torch.conv2d(x, self.conv_w, None, [{P}, {P}])
    B = x.size(0)
    x = x.flatten(2).transpose(1, 2)
    x = torch.cat([self.cls.reshape(1, 1, {W}).expand(B, 1, {W}), x], 1) + self.pos
    x = torch.layer_norm(x, [{W}], self.ln_pre_w, self.ln_pre_b)
    for i in range({L}):
        x = self.block(x, i)
    x = torch.layer_norm(x[:, 0, :], [{W}], self.ln_post_w, self.ln_post_b)
    return torch.matmul(x, self.proj)
)",
                                                           fmt::arg("P", c.patch),
                                                           fmt::arg("W", c.width),
                                                           fmt::arg("L", c.layers)));
  return m;
}

inline torch::jit::Module textModule(const TinyClipSpec& c, const Weights& w) {
  torch::jit::Module m = makeModule("TextTower", w);
  m.define(blockSource(c.text_width, c.text_heads, true) + fmt::format(R"(
def forward(self, tokens):
    x = torch.embedding(self.tok, tokens) + self.pos
    for i in range({L}):
        x = self.block(x, i)
    x = torch.layer_norm(x, [{W}], self.ln_final_w, self.ln_final_b)
    x = x[torch.arange(x.size(0)), tokens.argmax(-1)]
    return torch.matmul(x, self.proj)
)",
                                                                      fmt::arg("W", c.text_width),
                                                                      fmt::arg("L", c.text_layers)));
  return m;
}

/// The same computation written directly with tensor ops (the check of the loaded models).
inline torch::Tensor referenceBlock(const Weights& w, torch::Tensor x, int i, int width, int heads,
                                    bool causal) {
  const int64_t B = x.size(0), T = x.size(1), hd = width / heads;
  auto h = torch::layer_norm(x, {width}, w.at("ln1_w")[i], w.at("ln1_b")[i]);
  auto qkv = torch::matmul(h, w.at("in_w")[i].t()) + w.at("in_b")[i];
  auto parts = qkv.chunk(3, -1);
  auto split = [&](const torch::Tensor& t) { return t.reshape({B, T, heads, hd}).transpose(1, 2); };
  auto a = torch::matmul(split(parts[0]), split(parts[1]).transpose(-2, -1)) /
           std::sqrt(static_cast<double>(hd));
  if (causal) a = a + torch::full({T, T}, -INFINITY).triu(1);
  a = torch::softmax(a, -1);
  auto o = torch::matmul(a, split(parts[2])).transpose(1, 2).reshape({B, T, width});
  x = x + torch::matmul(o, w.at("out_w")[i].t()) + w.at("out_b")[i];
  h = torch::layer_norm(x, {width}, w.at("ln2_w")[i], w.at("ln2_b")[i]);
  h = torch::matmul(h, w.at("fc1_w")[i].t()) + w.at("fc1_b")[i];
  h = h * torch::sigmoid(1.702 * h);
  return x + torch::matmul(h, w.at("fc2_w")[i].t()) + w.at("fc2_b")[i];
}

inline torch::Tensor referenceImage(const TinyClipSpec& c, const Weights& w, torch::Tensor x) {
  x = torch::conv2d(x, w.at("conv_w"), {}, c.patch);
  const int64_t B = x.size(0);
  x = x.flatten(2).transpose(1, 2);
  x = torch::cat({w.at("cls").reshape({1, 1, c.width}).expand({B, 1, c.width}), x}, 1) + w.at("pos");
  x = torch::layer_norm(x, {c.width}, w.at("ln_pre_w"), w.at("ln_pre_b"));
  for (int i = 0; i < c.layers; ++i) x = referenceBlock(w, x, i, c.width, c.heads, false);
  x = torch::layer_norm(x.select(1, 0), {c.width}, w.at("ln_post_w"), w.at("ln_post_b"));
  return torch::matmul(x, w.at("proj"));
}

inline torch::Tensor referenceText(const TinyClipSpec& c, const Weights& w, torch::Tensor tokens) {
  auto x = torch::embedding(w.at("tok"), tokens) + w.at("pos");
  for (int i = 0; i < c.text_layers; ++i)
    x = referenceBlock(w, x, i, c.text_width, c.text_heads, true);
  x = torch::layer_norm(x, {c.text_width}, w.at("ln_final_w"), w.at("ln_final_b"));
  x = x.index({torch::arange(x.size(0)), tokens.argmax(-1)});
  return torch::matmul(x, w.at("proj"));
}

/// A model folder as tools/export_clip.py writes it: image.pt, text.pt, the vocabulary, clip.json.
struct TinyClip {
  TinyClipSpec spec;
  Weights image, text;
};

inline TinyClip makeTinyClip(const TinyClipSpec& spec = {}, std::uint64_t seed = 1) {
  torch::manual_seed(seed);
  return {spec, imageWeights(spec), textWeights(spec)};
}

inline void writeClipModelDir(const std::filesystem::path& dir, const TinyClip& model,
                              const std::filesystem::path& vocabulary) {
  std::filesystem::create_directories(dir);
  imageModule(model.spec, model.image).save((dir / "image.pt").string());
  textModule(model.spec, model.text).save((dir / "text.pt").string());
  std::filesystem::copy_file(vocabulary, dir / "bpe_simple_vocab_16e6.txt.gz",
                             std::filesystem::copy_options::overwrite_existing);
  std::ofstream(dir / "clip.json") << fmt::format(
      R"({{"name": "tiny-test", "image_model": "image.pt", "text_model": "text.pt",
"vocabulary": "bpe_simple_vocab_16e6.txt.gz", "image_size": {}, "context_length": {},
"embed_dim": {}, "mean": [0.48145466, 0.4578275, 0.40821073],
"std": [0.26862954, 0.26130258, 0.27577711], "normalize": true}})",
      model.spec.image_size, model.spec.context, model.spec.embed_dim);
}

}  // namespace og::testing
