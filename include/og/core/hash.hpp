#pragma once
// Stable, platform-independent hashes (seeds, config fingerprints).
#include <cstdint>
#include <string_view>

namespace og {

/// FNV-1a 64-bit hash of bytes.
inline std::uint64_t hashBytes(const void* data, std::size_t n,
                               std::uint64_t h = 0xcbf29ce484222325ULL) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}
inline std::uint64_t hashString(std::string_view s) { return hashBytes(s.data(), s.size()); }

}  // namespace og
