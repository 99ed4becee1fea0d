#pragma once
// What the lifting pass saw, kept for IFA: each frame's visible vertices and their pixels.
// IFA then finds an instance's view by intersecting instead of decoding the depth image again.
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "og/core/vertex_set.hpp"
#include "og/mapping/lifting.hpp"

namespace og {

/// Per-frame visibility (FrameVisibility), vertex ids delta-coded (≈ 1 byte each) beside
/// 4-byte pixels, within a byte budget. Not thread-safe for add(); restrict() is const.
class VisibilityStore {
 public:
  /// max_bytes = 0 keeps nothing.
  explicit VisibilityStore(std::size_t max_bytes = 0) : max_bytes_(max_bytes) {}

  /// Keeps frame's visibility; false (and nothing kept) when it would exceed the budget.
  bool add(std::uint32_t frame, const FrameVisibility& vis);
  bool has(std::uint32_t frame) const { return frames_.count(frame) != 0; }
  /// The visible vertices of `subset` in the frame with their pixels, ascending: exactly what
  /// projectVisible(points, subset, …) gives on the frame's depth, when the stored visibility
  /// came from projectVisible(points, …) with the same tolerance. The frame must be stored.
  FrameVisibility restrict(std::uint32_t frame, const VertexSet& subset) const;
  std::size_t bytes() const noexcept { return bytes_; }
  std::size_t frames() const noexcept { return frames_.size(); }

 private:
  struct Stored {
    int width = 0, height = 0;
    std::size_t count = 0;
    std::vector<std::uint8_t> ids;  ///< LEB128 deltas of the ascending ids
    std::vector<std::uint32_t> pixels;
  };
  std::size_t max_bytes_ = 0, bytes_ = 0;
  std::unordered_map<std::uint32_t, Stored> frames_;
};

}  // namespace og
