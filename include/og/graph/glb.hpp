#pragma once
// Binary glTF 2.0 (.glb) of one vertex-coloured triangle mesh, laid out as documented in
// docs/octree-graph.md ("GLB export"): a 12-byte header, a JSON chunk padded with spaces and a
// BIN chunk padded with zeros, both 4-byte aligned; accessors POSITION, NORMAL, COLOR_0 and
// indices, each in its own tightly packed buffer view. Little-endian on every host.
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "og/core/image.hpp"

namespace og {

/// A triangle mesh with one normal and one colour per vertex.
struct GlbMesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;  ///< unit length, one per position
  std::vector<Rgb8> colours;             ///< sRGB, one per position
  std::vector<std::uint32_t> indices;    ///< triangles, counter-clockwise seen from the front
};

/// How the mesh is wrapped.
struct GlbOptions {
  std::string name = "mesh";  ///< the node's and the mesh's name
  /// Positions are z-up (world frame): the node gets the rotation −90° about x that shows them
  /// upright in y-up glTF viewers. The buffer keeps the world coordinates either way.
  bool z_up = true;
  nlohmann::json extras;  ///< the node's "extras" (omitted when null)
};

/// The .glb bytes. COLOR_0 is RGBA unsigned bytes, normalised, holding the linear values of the
/// sRGB colours (glTF vertex colours are linear). Indices are u16 when there are at most 65 535
/// vertices, else u32. An empty mesh gives a file with one node and no mesh or buffer. Throws
/// std::invalid_argument when the arrays differ in length, the index count is not a multiple
/// of 3, an index is out of range or a position or normal is not finite.
std::vector<std::uint8_t> encodeGlb(const GlbMesh& mesh, const GlbOptions& options = {});
/// Writes encodeGlb atomically.
void writeGlb(const GlbMesh& mesh, const std::filesystem::path& file,
              const GlbOptions& options = {});

/// sRGB byte → linear byte (the sRGB transfer: c/12.92 below 0.04045, else
/// ((c + 0.055)/1.055)^2.4).
std::uint8_t srgbToLinearByte(std::uint8_t srgb);

}  // namespace og
