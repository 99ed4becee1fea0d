#pragma once
// Small helpers the mapping tests share.
#include <vector>

#include "og/core/feature_matrix.hpp"

namespace og::testing {

/// A feature matrix from literal rows.
inline FeatureMatrix rowsOf(const std::vector<std::vector<float>>& rows) {
  return FeatureMatrix::fromRows(rows);
}

}  // namespace og::testing
