#pragma once
// 1-D 2-means clustering of a block's sample values (DESIGN §1, intensities).
//
// In one dimension every 2-means partition is a threshold: a value belongs to the high cluster
// iff v ≥ high_from. Two solvers:
//   * lloyd_two_means: the paper's iteration — means start at the block's min and max, values
//     go to the nearest mean (a value exactly halfway goes low), means are recomputed, until the
//     assignment stops changing or `max_iterations` assignment steps have run;
//   * exact_two_means: the global optimum (least within-cluster sum of squares) over all
//     thresholds, on the sorted values, with exact integer arithmetic (ties → lowest threshold).
// Both are deterministic: integer sums, IEEE double means, fixed tie rules.

#include <cstdint>
#include <span>

namespace svx {

struct TwoMeans {
  uint32_t high_from = 0;   // v ≥ high_from → high cluster; both clusters are non-empty
  double low_mean = 0.0;
  double high_mean = 0.0;
  uint32_t low_count = 0;
  uint32_t high_count = 0;
  int iterations = 0;       // assignment steps run (Lloyd); 0 for the exact solver
  bool converged = true;    // false when Lloyd stopped at its cap
};

// Requires at least two distinct values (callers handle constant blocks first).
TwoMeans lloyd_two_means(std::span<const uint16_t> values, uint16_t min_value, uint16_t max_value,
                         int max_iterations);
TwoMeans exact_two_means(std::span<const uint16_t> values);

// Lower median (element (n−1)/2 of the sorted values) of the values in [lo, hi]; `values` may
// contain others, which are ignored. Counting when the range is narrow, selection otherwise.
uint16_t median_in_range(std::span<const uint16_t> values, uint16_t lo, uint16_t hi);

}  // namespace svx
