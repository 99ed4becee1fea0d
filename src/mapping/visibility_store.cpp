#include "og/mapping/visibility_store.hpp"

#include <stdexcept>
#include <string>

namespace og {

bool VisibilityStore::add(std::uint32_t frame, const FrameVisibility& vis) {
  if (frames_.count(frame)) throw std::logic_error("VisibilityStore: frame stored twice");
  Stored s;
  s.width = vis.width;
  s.height = vis.height;
  s.count = vis.size();
  s.ids.reserve(vis.size() + vis.size() / 4);
  VertexId last = 0;
  for (VertexId id : vis.vertices) {
    std::uint32_t d = id - last;
    last = id;
    while (d >= 0x80) {
      s.ids.push_back(static_cast<std::uint8_t>(d | 0x80));
      d >>= 7;
    }
    s.ids.push_back(static_cast<std::uint8_t>(d));
  }
  const std::size_t cost = s.ids.size() + vis.pixels.size() * sizeof(std::uint32_t) + 64;
  if (bytes_ + cost > max_bytes_) return false;
  s.ids.shrink_to_fit();
  s.pixels = vis.pixels;
  bytes_ += cost;
  frames_.emplace(frame, std::move(s));
  return true;
}

FrameVisibility VisibilityStore::restrict(std::uint32_t frame, const VertexSet& subset) const {
  const auto it = frames_.find(frame);
  if (it == frames_.end())
    throw std::logic_error("VisibilityStore: frame " + std::to_string(frame) + " not stored");
  const Stored& s = it->second;
  FrameVisibility out;
  out.width = s.width;
  out.height = s.height;
  if (subset.empty() || s.count == 0) return out;
  const auto ids = subset.ids();
  std::size_t q = 0, pos = 0;
  VertexId id = 0;
  for (std::size_t k = 0; k < s.count && q < ids.size(); ++k) {
    std::uint32_t d = 0;
    int shift = 0;
    std::uint8_t b;
    do {
      b = s.ids[pos++];
      d |= static_cast<std::uint32_t>(b & 0x7f) << shift;
      shift += 7;
    } while (b & 0x80);
    id += d;
    while (q < ids.size() && ids[q] < id) ++q;
    if (q < ids.size() && ids[q] == id) {
      out.vertices.push_back(id);
      out.pixels.push_back(s.pixels[k]);
      ++q;
    }
  }
  return out;
}

}  // namespace og
