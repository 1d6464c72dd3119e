#pragma once
// 1-D 2-means clustering of a block's sample values (ARCHITECTURE §1, intensities).
//
// In one dimension every 2-means partition is a threshold: a value belongs to the high cluster
// iff v ≥ high_from. Two solvers:
//   * lloyd_two_means: the paper's iteration — means start at the block's min and max, values
//     go to the nearest mean (a value exactly halfway goes low), means are recomputed, until the
//     assignment stops changing or `max_iterations` assignment steps have run;
//   * exact_two_means: the global optimum (least within-cluster sum of squares) over all
//     thresholds, on the sorted values, with exact integer arithmetic (ties → lowest threshold).
// Both are deterministic: integer sums, IEEE double means, fixed tie rules.

#include <array>
#include <cstdint>
#include <span>

namespace svx {

struct TwoMeans {
  uint32_t high_from = 0;  // v ≥ high_from → high cluster; both clusters are non-empty
  double low_mean = 0.0;
  double high_mean = 0.0;
  uint32_t low_count = 0;
  uint32_t high_count = 0;
  int iterations = 0;     // assignment steps run (Lloyd); 0 for the exact solver
  bool converged = true;  // false when Lloyd stopped at its cap
};

// Requires at least two distinct values (callers handle constant blocks first).
TwoMeans lloyd_two_means(std::span<const uint16_t> values, uint16_t min_value, uint16_t max_value,
                         int max_iterations);
TwoMeans exact_two_means(std::span<const uint16_t> values);

// The block's values as a cumulative histogram: a Lloyd step is then a lookup, not a pass, and
// every median a binary search. Bins are every value of [lo, hi] when that range is narrow
// (counting, no sort), else the distinct values (sorted). Results are identical to the
// functions above: the same integer sums.
class ValueHistogram {
 public:
  static constexpr int kMaxDenseRange = 4096;
  static constexpr int kMaxSamples = 512;  // (4 + 2·2)³

  // Requires values.size() ≤ kMaxSamples and lo / hi the minimum and maximum.
  void build(std::span<const uint16_t> values, uint16_t lo, uint16_t hi);

  uint32_t count() const { return cum_count_[std::size_t(bins_)]; }
  uint64_t sum() const { return cum_sum_[std::size_t(bins_)]; }
  // Index of the first bin whose value is ≥ v (bins_ if none).
  int first_bin_at_least(uint32_t v) const;
  uint32_t count_below(int bin) const { return cum_count_[std::size_t(bin)]; }
  uint64_t sum_below(int bin) const { return cum_sum_[std::size_t(bin)]; }
  int bins() const { return bins_; }
  uint16_t bin_value(int bin) const {
    return dense_ ? uint16_t(lo_ + bin) : value_[std::size_t(bin)];
  }
  bool bin_empty(int bin) const {
    return cum_count_[std::size_t(bin) + 1] == cum_count_[std::size_t(bin)];
  }
  // The value of rank r (0-based) in ascending order.
  uint16_t value_at_rank(uint32_t rank) const;

 private:
  int bins_ = 0;
  uint16_t lo_ = 0;
  bool dense_ = true;
  std::array<uint16_t, kMaxSamples> value_{};  // sparse bins only
  std::array<uint32_t, kMaxDenseRange + 1> cum_count_{};
  std::array<uint64_t, kMaxDenseRange + 1> cum_sum_{};
};

TwoMeans lloyd_two_means(const ValueHistogram& histogram, int max_iterations);
TwoMeans exact_two_means(const ValueHistogram& histogram);

// Lower median (element (n−1)/2 of the sorted values) of the values in [lo, hi]; `values` may
// contain others, which are ignored. Counting when the range is narrow, selection otherwise.
uint16_t median_in_range(std::span<const uint16_t> values, uint16_t lo, uint16_t hi);

}  // namespace svx
