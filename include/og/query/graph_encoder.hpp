#pragma once
// Picking the text encoder whose space a graph's node features live in.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "og/graph/octree_graph.hpp"
#include "og/perception/default_text_encoder.hpp"

namespace og {

/// The text encoder name a graph's metadata records: the string at "encoder" or
/// "text_encoder", at the top level or under "perception" (e.g. "hash-512",
/// "table:scannet200_text_features_vitb", as TextEncoder::name() and oracle.json write it);
/// empty when none is recorded or the metadata is not JSON.
std::string recordedEncoderName(const OctreeGraph& graph);

/// The kind that builds an encoder of that name: "hash-…" → Hash, "table:…"/"clip…" →
/// ClipTable; nullopt for other names.
std::optional<TextEncoderKind> encoderKindFromName(const std::string& name);

/// An encoder for a graph and how it was chosen.
struct GraphEncoder {
  std::unique_ptr<TextEncoder> encoder;
  std::string reason;  ///< e.g. "recorded in the graph metadata"
};

/// The encoder for `graph`. `requested` other than Auto is built as asked. Auto: the encoder the
/// metadata records (a "torchscript:<model dir>" one loads that CLIP text tower); else, among the CLIP table (when data_dir has it) and the hash encoder,
/// those of the graph's feature dimension, the one whose embeddings of the node labels agree
/// best with the node features. Throws InputError when the chosen encoder's dimension differs
/// from the graph's, when the recorded name is unknown, or when none fits.
GraphEncoder textEncoderForGraph(const OctreeGraph& graph, TextEncoderKind requested,
                                 const std::filesystem::path& data_dir);

/// textEncoderForGraph over many graphs (a folder of build outputs): the encoder of a requested
/// kind, or of a name the graphs record, is built once and checked against each graph's
/// dimension, so a dataset built with one CLIP model loads it once. A graph that records no name
/// gets its own choice, as textEncoderForGraph makes it.
class GraphEncoderCache {
 public:
  GraphEncoderCache(TextEncoderKind requested, std::filesystem::path data_dir)
      : requested_(requested), data_dir_(std::move(data_dir)) {}
  /// The encoder for `graph`; valid until the next call.
  const GraphEncoder& forGraph(const OctreeGraph& graph);
  std::size_t built() const noexcept { return built_; }  ///< encoders made so far

 private:
  TextEncoderKind requested_;
  std::filesystem::path data_dir_;
  std::map<std::string, GraphEncoder> by_name_;
  GraphEncoder unnamed_;
  std::size_t built_ = 0;
};

}  // namespace og
