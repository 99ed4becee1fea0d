#include <fmt/format.h>

#include <map>

#include "og/core/error.hpp"
#include "og/perception/hash_text_encoder.hpp"
#include "og/perception/table_text_encoder.hpp"
#include "og/query/graph_encoder.hpp"

namespace og {

namespace {

std::string stringAt(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

void checkDim(const OctreeGraph& graph, const TextEncoder& encoder, const std::string& how) {
  const std::size_t d = graph.visualDim();
  if (d > 0 && d != encoder.dim())
    throw InputError(fmt::format(
        "the graph's node features are {}-d but the text encoder '{}' ({}) gives {}-d vectors: "
        "use the encoder the graph was built with",
        d, encoder.name(), how, encoder.dim()));
}

// Mean cosine between the node features and the encoder's embedding of the node labels
// (labels it cannot encode are skipped); nullopt when it encodes none.
std::optional<double> labelAgreement(const OctreeGraph& graph, const TextEncoder& encoder) {
  std::map<std::string, std::optional<std::vector<float>>> cache;
  double sum = 0;
  std::size_t count = 0;
  for (const GraphNode& n : graph.nodes) {
    if (n.label.empty() || n.visual_feature.empty()) continue;
    auto it = cache.find(n.label);
    if (it == cache.end()) {
      std::optional<std::vector<float>> f;
      try {
        const FeatureMatrix m = encoder.encode({n.label});
        f.emplace(m.row(0).begin(), m.row(0).end());
      } catch (const InputError&) {
      }
      it = cache.emplace(n.label, std::move(f)).first;
    }
    if (!it->second) continue;
    sum += cosine(*it->second, n.visual_feature);
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / static_cast<double>(count);
}

}  // namespace

std::string recordedEncoderName(const OctreeGraph& graph) {
  const auto meta = nlohmann::json::parse(graph.metadata, nullptr, false);
  if (!meta.is_object()) return {};
  for (const char* key : {"encoder", "text_encoder"})
    if (auto s = stringAt(meta, key); !s.empty()) return s;
  const auto p = meta.find("perception");
  if (p != meta.end() && p->is_object())
    for (const char* key : {"encoder", "text_encoder"})
      if (auto s = stringAt(*p, key); !s.empty()) return s;
  return {};
}

std::optional<TextEncoderKind> encoderKindFromName(const std::string& name) {
  if (name.rfind("hash", 0) == 0) return TextEncoderKind::Hash;
  if (name.rfind("table:", 0) == 0 || name.rfind("clip", 0) == 0) return TextEncoderKind::ClipTable;
  return std::nullopt;
}

GraphEncoder textEncoderForGraph(const OctreeGraph& graph, TextEncoderKind requested,
                                 const std::filesystem::path& data_dir) {
  GraphEncoder out;
  if (requested != TextEncoderKind::Auto) {
    out.encoder = makeTextEncoder(requested, data_dir);
    out.reason = "as requested";
    checkDim(graph, *out.encoder, out.reason);
    return out;
  }
  const std::string recorded = recordedEncoderName(graph);
  if (recorded.rfind("torchscript:", 0) == 0) {
    out.encoder = makeTextEncoderNamed(recorded, data_dir);
    out.reason = "recorded in the graph metadata";
    checkDim(graph, *out.encoder, "recorded in the graph metadata as '" + recorded + "'");
    return out;
  }
  if (!recorded.empty()) {
    const auto kind = encoderKindFromName(recorded);
    if (!kind)
      throw InputError("the graph was built with the text encoder '" + recorded +
                       "', which this program cannot build: choose one with --encoder");
    if (*kind == TextEncoderKind::Hash && recorded.size() > 5 && recorded[4] == '-') {
      HashTextEncoderConfig config;
      try {
        config.dim = std::stoul(recorded.substr(5));
      } catch (const std::exception&) {
        throw InputError("the graph metadata names the text encoder '" + recorded +
                         "', whose dimension cannot be read");
      }
      out.encoder = std::make_unique<HashTextEncoder>(config);
    } else {
      out.encoder = makeTextEncoder(*kind, data_dir);
    }
    out.reason = "recorded in the graph metadata";
    checkDim(graph, *out.encoder, "recorded in the graph metadata as '" + recorded + "'");
    return out;
  }
  if (graph.visualDim() == 0) {
    out.encoder = makeTextEncoder(TextEncoderKind::Auto, data_dir);
    out.reason = "the graph has no features; nodes are scored by their labels' embeddings";
    return out;
  }
  // Not recorded: the candidates of the right dimension, judged by their label embeddings.
  std::vector<std::unique_ptr<TextEncoder>> candidates;
  if (TableTextEncoder::haveClipScanNet200(data_dir))
    candidates.push_back(makeTextEncoder(TextEncoderKind::ClipTable, data_dir));
  candidates.push_back(makeTextEncoder(TextEncoderKind::Hash, data_dir));
  std::string tried;
  std::optional<double> best;
  std::string others;
  for (auto& c : candidates) {
    tried += fmt::format("{}{} ({}-d)", tried.empty() ? "" : ", ", c->name(), c->dim());
    if (c->dim() != graph.visualDim()) continue;
    const auto agreement = labelAgreement(graph, *c);
    const double a = agreement.value_or(-2.0);
    if (!out.encoder || a > *best) {
      if (out.encoder) others += fmt::format(", {:.2f} for {}", *best, out.encoder->name());
      out.encoder = std::move(c);
      best = a;
    } else {
      others += fmt::format(", {:.2f} for {}", a, c->name());
    }
  }
  if (!out.encoder)
    throw InputError(fmt::format(
        "the graph's node features are {}-d and its metadata records no text encoder; none of "
        "{} fits: choose one with --encoder",
        graph.visualDim(), tried));
  out.reason = *best < -1.0
                   ? "not recorded in the graph metadata; the only encoder of its dimension"
                   : fmt::format(
                         "not recorded in the graph metadata; its node features agree best with "
                         "this encoder's label embeddings (mean cosine {:.2f}{})",
                         *best, others);
  return out;
}

const GraphEncoder& GraphEncoderCache::forGraph(const OctreeGraph& graph) {
  const std::string key = requested_ != TextEncoderKind::Auto ? "requested" : recordedEncoderName(graph);
  if (key.empty()) {
    unnamed_ = textEncoderForGraph(graph, requested_, data_dir_);
    ++built_;
    return unnamed_;
  }
  if (const auto it = by_name_.find(key); it != by_name_.end()) {
    checkDim(graph, *it->second.encoder, it->second.reason);
    return it->second;
  }
  GraphEncoder e = textEncoderForGraph(graph, requested_, data_dir_);
  ++built_;
  return by_name_.emplace(key, std::move(e)).first->second;
}

}  // namespace og
