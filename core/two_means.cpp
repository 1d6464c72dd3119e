#include "core/two_means.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace svx {
namespace {

// Exact fraction comparisons need 128 bits (GCC/Clang extension, as in every compiler we use).
__extension__ typedef unsigned __int128 uint128;

// Values strictly above the midpoint go high: v > (a + b) / 2 ⇔ v ≥ floor((a + b) / 2) + 1.
uint32_t threshold_between(double low_mean, double high_mean) {
  return uint32_t(std::floor(0.5 * (low_mean + high_mean))) + 1u;
}

}  // namespace

void ValueHistogram::build(std::span<const uint16_t> values, uint16_t lo, uint16_t hi) {
  lo_ = lo;
  const int range = int(hi) - int(lo) + 1;
  dense_ = range <= kMaxDenseRange;
  if (dense_) {
    bins_ = range;
    // Counts land in cum_count_[v − lo + 1]; the prefix pass then turns them into cumulative
    // counts and sums in place.
    std::fill_n(cum_count_.begin(), std::size_t(range) + 1, 0u);
    for (uint16_t v : values) ++cum_count_[std::size_t(v - lo) + 1];
    cum_sum_[0] = 0;
    for (int b = 0; b < range; ++b) {
      const uint32_t c = cum_count_[std::size_t(b) + 1];
      cum_sum_[std::size_t(b) + 1] = cum_sum_[std::size_t(b)] + uint64_t(c) * uint64_t(lo + b);
      cum_count_[std::size_t(b) + 1] = cum_count_[std::size_t(b)] + c;
    }
    return;
  }
  std::array<uint16_t, kMaxSamples> sorted;
  std::copy(values.begin(), values.end(), sorted.begin());
  std::sort(sorted.begin(), sorted.begin() + std::ptrdiff_t(values.size()));
  bins_ = 0;
  cum_count_[0] = 0;
  cum_sum_[0] = 0;
  for (std::size_t i = 0; i < values.size();) {
    std::size_t j = i;
    while (j < values.size() && sorted[j] == sorted[i]) ++j;
    const std::size_t b = std::size_t(bins_++);
    value_[b] = sorted[i];
    cum_count_[b + 1] = cum_count_[b] + uint32_t(j - i);
    cum_sum_[b + 1] = cum_sum_[b] + uint64_t(j - i) * sorted[i];
    i = j;
  }
}

int ValueHistogram::first_bin_at_least(uint32_t v) const {
  if (dense_) return int(std::clamp<int64_t>(int64_t(v) - lo_, 0, bins_));
  return int(std::lower_bound(value_.begin(), value_.begin() + bins_, v) - value_.begin());
}

uint16_t ValueHistogram::value_at_rank(uint32_t rank) const {
  // First bin whose cumulative count passes the rank.
  const auto it = std::upper_bound(cum_count_.begin() + 1, cum_count_.begin() + bins_ + 1, rank);
  return bin_value(int(it - (cum_count_.begin() + 1)));
}

TwoMeans lloyd_two_means(const ValueHistogram& h, int max_iterations) {
  const uint32_t n = h.count();
  const uint64_t total = h.sum();
  TwoMeans r;
  uint32_t high_from = threshold_between(h.bin_value(0), h.bin_value(h.bins() - 1));
  int bin = h.first_bin_at_least(high_from);
  r.iterations = 1;
  r.converged = false;
  // Invariant: min < high_from ≤ max, so both clusters are non-empty.
  while (true) {
    const uint32_t k = h.count_below(bin);
    const double low_mean = double(h.sum_below(bin)) / double(k);
    const double high_mean = double(total - h.sum_below(bin)) / double(n - k);
    const uint32_t next = threshold_between(low_mean, high_mean);
    if (next == high_from) {
      r.converged = true;
      break;
    }
    if (r.iterations >= max_iterations) break;
    high_from = next;
    bin = h.first_bin_at_least(high_from);
    ++r.iterations;
  }
  const uint32_t k = h.count_below(bin);
  r.high_from = high_from;
  r.low_count = k;
  r.high_count = n - k;
  r.low_mean = double(h.sum_below(bin)) / double(k);
  r.high_mean = double(total - h.sum_below(bin)) / double(n - k);
  return r;
}

TwoMeans exact_two_means(const ValueHistogram& h) {
  const uint64_t n = h.count(), total = h.sum();
  // Maximise the between-cluster term S_l²/n_l + S_h²/n_h (equivalent to minimising the SSE),
  // compared exactly as fractions (S_l²·n_h + S_h²·n_l) / (n_l·n_h) in 128-bit integers; the
  // candidate thresholds are the occupied values above the minimum.
  uint128 best_num = 0, best_den = 1;
  int best_bin = 0;
  for (int b = 1; b < h.bins(); ++b) {
    if (h.bin_empty(b)) continue;
    const uint64_t nl = h.count_below(b), nh = n - nl, sl = h.sum_below(b), sh = total - sl;
    const uint128 num = (uint128)sl * sl * nh + (uint128)sh * sh * nl;
    const uint128 den = (uint128)nl * nh;
    if (best_bin == 0 || num * best_den > best_num * den) {
      best_num = num;
      best_den = den;
      best_bin = b;
    }
  }
  TwoMeans r;
  r.high_from = h.bin_value(best_bin);
  r.low_count = h.count_below(best_bin);
  r.high_count = uint32_t(n) - r.low_count;
  r.low_mean = double(h.sum_below(best_bin)) / double(r.low_count);
  r.high_mean = double(total - h.sum_below(best_bin)) / double(r.high_count);
  r.iterations = 0;
  r.converged = true;
  return r;
}

TwoMeans lloyd_two_means(std::span<const uint16_t> values, uint16_t min_value, uint16_t max_value,
                         int max_iterations) {
  ValueHistogram h;
  h.build(values, min_value, max_value);
  return lloyd_two_means(h, max_iterations);
}

TwoMeans exact_two_means(std::span<const uint16_t> values) {
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  ValueHistogram h;
  h.build(values, *lo, *hi);
  return exact_two_means(h);
}

uint16_t median_in_range(std::span<const uint16_t> values, uint16_t lo, uint16_t hi) {
  constexpr unsigned kCountingRange = 256;
  if (unsigned(hi - lo) < kCountingRange) {
    std::array<uint16_t, kCountingRange> counts{};
    uint32_t n = 0;
    for (uint16_t v : values) {
      if (v >= lo && v <= hi) {
        ++counts[v - lo];
        ++n;
      }
    }
    const uint32_t rank = (n - 1) / 2;
    uint32_t seen = 0;
    for (unsigned i = 0; i < kCountingRange; ++i) {
      seen += counts[i];
      if (seen > rank) return uint16_t(lo + i);
    }
    return hi;
  }
  std::vector<uint16_t> inside;
  inside.reserve(values.size());
  for (uint16_t v : values) {
    if (v >= lo && v <= hi) inside.push_back(v);
  }
  const auto mid = inside.begin() + std::ptrdiff_t((inside.size() - 1) / 2);
  std::nth_element(inside.begin(), mid, inside.end());
  return *mid;
}

}  // namespace svx
