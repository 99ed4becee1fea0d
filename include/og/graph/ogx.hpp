#pragma once
// The .ogx Octree-Graph file: versioned little-endian binary, documented byte by byte in
// docs/octree-graph.md. Same graph and options → byte-identical file.
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "og/graph/octree_graph.hpp"

namespace og {

/// Newest format version this build reads and the one it writes.
/// 2 added the floor layer after the edges, 3 the volume layer after it; version 1 and 2 files
/// are still read.
inline constexpr std::uint32_t kOgxVersion = 3;
/// Size of the fixed header.
inline constexpr std::size_t kOgxHeaderBytes = 72;

/// Writer options.
struct OgxOptions {
  bool float16_features = true;  ///< features as IEEE half (else float32)
};

/// Bytes per part of an .ogx file.
struct OgxStorage {
  std::size_t header = 0;            ///< fixed header
  std::size_t metadata = 0;          ///< length + JSON text
  std::size_t node_records = 0;      ///< ids, counts, confidence, centre, bbox, lengths
  std::size_t text = 0;              ///< labels and captions
  std::size_t octrees = 0;           ///< encoded octrees
  std::size_t visual_features = 0;
  std::size_t caption_features = 0;
  std::size_t edges = 0;
  std::size_t floor_layer = 0;       ///< length + run-length encoded floor layer
  std::size_t volume_layer = 0;      ///< length + bit-packed volume layer
  std::size_t total() const {
    return header + metadata + node_records + text + octrees + visual_features +
           caption_features + edges + floor_layer + volume_layer;
  }
  nlohmann::json toJson() const;
};

/// The file's bytes.
std::vector<std::uint8_t> serializeOgx(const OctreeGraph& graph, const OgxOptions& options = {});
/// The graph from a file's bytes; `name` (the file) is named in every InputError: wrong magic,
/// newer version, truncation, checksum mismatch, inconsistent content.
OctreeGraph parseOgx(std::span<const std::uint8_t> bytes, const std::filesystem::path& name);
/// Writes atomically (whole file or none).
void saveOgx(const OctreeGraph& graph, const std::filesystem::path& file,
             const OgxOptions& options = {});
/// Reads the whole file with one read and parses it.
OctreeGraph loadOgx(const std::filesystem::path& file);
/// What each part of the file would take.
OgxStorage ogxStorage(const OctreeGraph& graph, const OgxOptions& options = {});

}  // namespace og
