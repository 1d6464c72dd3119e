#include "core/two_means.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace svx {
namespace {

// Exact fraction comparisons need 128 bits (GCC/Clang extension, as in every compiler we use).
__extension__ typedef unsigned __int128 uint128;

struct ClusterSums {
  uint64_t low_sum = 0, high_sum = 0;
  uint32_t low_count = 0, high_count = 0;
};

ClusterSums split_sums(std::span<const uint16_t> values, uint32_t high_from) {
  ClusterSums s;
  for (uint16_t v : values) {
    if (v >= high_from) {
      s.high_sum += v;
      ++s.high_count;
    } else {
      s.low_sum += v;
      ++s.low_count;
    }
  }
  return s;
}

// Values strictly above the midpoint go high: v > (a + b) / 2 ⇔ v ≥ floor((a + b) / 2) + 1.
uint32_t threshold_between(double low_mean, double high_mean) {
  return uint32_t(std::floor(0.5 * (low_mean + high_mean))) + 1u;
}

}  // namespace

TwoMeans lloyd_two_means(std::span<const uint16_t> values, uint16_t min_value, uint16_t max_value,
                         int max_iterations) {
  TwoMeans r;
  double low_mean = min_value, high_mean = max_value;
  uint32_t high_from = threshold_between(low_mean, high_mean);
  ClusterSums sums = split_sums(values, high_from);
  r.iterations = 1;
  r.converged = false;
  // Invariant: min < high_from ≤ max, so both clusters are non-empty (min < midpoint < max).
  while (true) {
    low_mean = double(sums.low_sum) / sums.low_count;
    high_mean = double(sums.high_sum) / sums.high_count;
    const uint32_t next = threshold_between(low_mean, high_mean);
    if (next == high_from) {
      r.converged = true;
      break;
    }
    if (r.iterations >= max_iterations) break;
    high_from = next;
    sums = split_sums(values, high_from);
    ++r.iterations;
  }
  r.high_from = high_from;
  r.low_mean = double(sums.low_sum) / sums.low_count;
  r.high_mean = double(sums.high_sum) / sums.high_count;
  r.low_count = sums.low_count;
  r.high_count = sums.high_count;
  return r;
}

TwoMeans exact_two_means(std::span<const uint16_t> values) {
  std::vector<uint16_t> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const uint64_t total = [&] {
    uint64_t t = 0;
    for (uint16_t v : sorted) t += v;
    return t;
  }();
  const uint64_t n = sorted.size();
  // Maximise the between-cluster term S_l²/n_l + S_h²/n_h (equivalent to minimising the SSE),
  // compared exactly as fractions (S_l²·n_h + S_h²·n_l) / (n_l·n_h) in 128-bit integers.
  uint128 best_num = 0, best_den = 1;
  uint64_t best_split = 0, prefix = 0, best_prefix = 0;
  for (uint64_t k = 1; k < n; ++k) {
    prefix += sorted[k - 1];
    if (sorted[k] == sorted[k - 1]) continue;
    const uint64_t nl = k, nh = n - k, sl = prefix, sh = total - prefix;
    const uint128 num =
        (uint128)sl * sl * nh + (uint128)sh * sh * nl;
    const uint128 den = (uint128)nl * nh;
    if (best_split == 0 || num * best_den > best_num * den) {
      best_num = num;
      best_den = den;
      best_split = k;
      best_prefix = prefix;
    }
  }
  TwoMeans r;
  r.high_from = sorted[best_split];
  r.low_count = uint32_t(best_split);
  r.high_count = uint32_t(n - best_split);
  r.low_mean = double(best_prefix) / double(r.low_count);
  r.high_mean = double(total - best_prefix) / double(r.high_count);
  r.iterations = 0;
  r.converged = true;
  return r;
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
