#pragma once
// Picking the text encoder whose space a graph's node features live in.
#include <filesystem>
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

}  // namespace og
