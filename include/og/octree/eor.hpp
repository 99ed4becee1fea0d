#pragma once
// Effective occupancy ratio (docs/algorithm.md §4): how much of an octree's occupied volume is near
// the points it was built from.
//
// O_pc = points dilated by `dilation`; O_oct = union of occupied leaves;
// EOR = vol(O_oct ∩ O_pc) / vol(O_oct). Estimated by stratified Monte Carlo with the leaves as
// strata (all of equal volume): every round draws the same number of uniform samples in each
// leaf, a sample counts when a point lies within `dilation` (k-d tree), and the per-leaf
// fractions are averaged. Rounds double the samples until the standard error is below
// relative_error × EOR or the sample cap is reached. Deterministic for a given seed.
#include <Eigen/Core>
#include <cstdint>
#include <span>

#include "og/core/config.hpp"
#include "og/octree/octree.hpp"

namespace og {

/// EOR estimation settings.
struct EorConfig {
  double dilation = 0.005;          ///< Δr (m)
  double relative_error = 0.02;     ///< stop when standard error < this × estimate
  int initial_samples_per_leaf = 16;
  std::int64_t max_samples = 4'000'000;  ///< cap on samples per octree
  std::uint64_t seed = 1;

  template <class V>
  void fields(V& v) {
    v("dilation", dilation);
    v("relative_error", relative_error);
    v("initial_samples_per_leaf", initial_samples_per_leaf);
    v("max_samples", max_samples);
    v("seed", seed);
  }
  void validate() const {
    configCheck(dilation > 0, "eor.dilation must be > 0");
    configCheck(relative_error > 0, "eor.relative_error must be > 0");
    configCheck(initial_samples_per_leaf >= 2, "eor.initial_samples_per_leaf must be >= 2");
    configCheck(max_samples >= 1, "eor.max_samples must be >= 1");
  }
};

/// An EOR estimate.
struct EorEstimate {
  double eor = 0;             ///< estimate of vol(O_oct ∩ O_pc) / vol(O_oct)
  double standard_error = 0;  ///< of the estimate (stratified, per-leaf binomial variances)
  std::int64_t samples = 0;   ///< samples drawn
  bool converged = false;     ///< standard_error < relative_error × eor reached before the cap
};

/// EOR of `octree` against `points` (usually the points it was built from). An empty octree
/// gives eor 0. Throws std::invalid_argument on a bad config.
EorEstimate effectiveOccupancyRatio(const Octree& octree, std::span<const Eigen::Vector3f> points,
                                    const EorConfig& config = {});

}  // namespace og
