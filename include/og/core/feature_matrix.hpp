#pragma once
// Rows of float features (vision-language embeddings).
#include <cstddef>
#include <span>
#include <vector>

namespace og {

/// rows × dim floats, row-major.
class FeatureMatrix {
 public:
  FeatureMatrix() = default;
  FeatureMatrix(std::size_t rows, std::size_t dim, float fill = 0.0f)
      : rows_(rows), dim_(dim), data_(rows * dim, fill) {}
  /// The rows in order (appendRow each); throws std::invalid_argument when lengths differ.
  static FeatureMatrix fromRows(std::span<const std::vector<float>> rows);

  std::size_t rows() const noexcept { return rows_; }
  std::size_t dim() const noexcept { return dim_; }
  bool empty() const noexcept { return rows_ == 0; }
  std::span<float> row(std::size_t i) { return {data_.data() + i * dim_, dim_}; }
  std::span<const float> row(std::size_t i) const { return {data_.data() + i * dim_, dim_}; }
  float* data() noexcept { return data_.data(); }
  const float* data() const noexcept { return data_.data(); }
  /// Appends one row; the first row fixes dim when the matrix is empty and dim is 0.
  void appendRow(std::span<const float> values);
  /// Scales every non-zero row to unit length.
  void normalizeRows();
  /// rows × other.rows matrix of dot products (cosines when both are normalised), row-major.
  std::vector<float> dotMatrix(const FeatureMatrix& other) const;
  friend bool operator==(const FeatureMatrix&, const FeatureMatrix&) = default;

 private:
  std::size_t rows_ = 0, dim_ = 0;
  std::vector<float> data_;
};

float dot(std::span<const float> a, std::span<const float> b);
float norm(std::span<const float> a);
/// Cosine similarity; 0 when either vector is zero.
float cosine(std::span<const float> a, std::span<const float> b);
/// Scales v to unit length in place (unchanged when zero).
void normalize(std::span<float> v);

}  // namespace og
