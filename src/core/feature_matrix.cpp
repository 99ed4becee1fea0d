#include "og/core/feature_matrix.hpp"

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>

namespace og {

void FeatureMatrix::appendRow(std::span<const float> values) {
  if (rows_ == 0 && dim_ == 0) dim_ = values.size();
  if (values.size() != dim_)
    throw std::invalid_argument("FeatureMatrix::appendRow: row has " +
                                std::to_string(values.size()) + " values, expected " +
                                std::to_string(dim_));
  data_.insert(data_.end(), values.begin(), values.end());
  ++rows_;
}

FeatureMatrix FeatureMatrix::fromRows(std::span<const std::vector<float>> rows) {
  FeatureMatrix m;
  for (const auto& r : rows) m.appendRow(r);
  return m;
}

void FeatureMatrix::normalizeRows() {
  for (std::size_t i = 0; i < rows_; ++i) normalize(row(i));
}

std::vector<float> FeatureMatrix::dotMatrix(const FeatureMatrix& other) const {
  if (dim_ != other.dim_ && rows_ > 0 && other.rows_ > 0)
    throw std::invalid_argument("FeatureMatrix::dotMatrix: dimensions differ");
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<float> out(rows_ * other.rows_, 0.0f);
  if (out.empty()) return out;
  Eigen::Map<const RowMajor> a(data_.data(), static_cast<Eigen::Index>(rows_),
                               static_cast<Eigen::Index>(dim_));
  Eigen::Map<const RowMajor> b(other.data_.data(), static_cast<Eigen::Index>(other.rows_),
                               static_cast<Eigen::Index>(dim_));
  Eigen::Map<RowMajor> c(out.data(), static_cast<Eigen::Index>(rows_),
                         static_cast<Eigen::Index>(other.rows_));
  c.noalias() = a * b.transpose();
  return out;
}

float dot(std::span<const float> a, std::span<const float> b) {
  float s = 0.0f;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

float norm(std::span<const float> a) { return std::sqrt(dot(a, a)); }

float cosine(std::span<const float> a, std::span<const float> b) {
  const float na = norm(a), nb = norm(b);
  if (na == 0.0f || nb == 0.0f) return 0.0f;
  return dot(a, b) / (na * nb);
}

void normalize(std::span<float> v) {
  const float n = norm(v);
  if (n == 0.0f) return;
  for (float& x : v) x /= n;
}

}  // namespace og
