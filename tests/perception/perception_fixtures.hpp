#pragma once
// Small helpers the perception tests share.
#include <algorithm>
#include <cstddef>

#include "og/core/image.hpp"

namespace og::testing {

/// Pixels set in a mask.
inline std::size_t maskArea(const MaskImage& m) {
  return static_cast<std::size_t>(std::count(m.pixels().begin(), m.pixels().end(), 1));
}

}  // namespace og::testing
