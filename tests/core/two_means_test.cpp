// 1-D 2-means: Lloyd from min/max against the exact optimum, caps, ties, medians.

#include "core/two_means.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace svx {
namespace {

double sse_for_threshold(const std::vector<uint16_t>& v, uint32_t high_from) {
  double sl = 0, sh = 0, nl = 0, nh = 0;
  for (uint16_t x : v) (x >= high_from ? (sh += x, nh += 1) : (sl += x, nl += 1));
  if (nl == 0 || nh == 0) return 1e300;
  const double ml = sl / nl, mh = sh / nh;
  double e = 0;
  for (uint16_t x : v) e += x >= high_from ? (x - mh) * (x - mh) : (x - ml) * (x - ml);
  return e;
}

TEST(TwoMeans, SeparatesTwoClearClusters) {
  std::vector<uint16_t> v(216, 20);
  std::fill(v.begin() + 100, v.end(), 200);
  const auto mm = std::minmax_element(v.begin(), v.end());
  const TwoMeans r = lloyd_two_means(v, *mm.first, *mm.second, 32);
  EXPECT_TRUE(r.converged);
  EXPECT_DOUBLE_EQ(r.low_mean, 20.0);
  EXPECT_DOUBLE_EQ(r.high_mean, 200.0);
  EXPECT_EQ(r.low_count, 100u);
  EXPECT_EQ(r.high_count, 116u);
  const TwoMeans e = exact_two_means(v);
  EXPECT_EQ(e.high_from, 200u);
  EXPECT_DOUBLE_EQ(e.low_mean, 20.0);
}

TEST(TwoMeans, ExactSolverIsTheGlobalOptimum) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 300; ++trial) {
    std::uniform_int_distribution<int> size(2, 216), value(0, trial % 2 ? 255 : 65535);
    std::vector<uint16_t> v(size(rng));
    for (auto& x : v) x = uint16_t(value(rng));
    v[0] = 0;
    v[1] = 1;  // at least two distinct values
    const TwoMeans e = exact_two_means(v);
    double best = 1e300;
    for (uint32_t t = 1; t <= 65535; t = t < 300 ? t + 1 : t + 97) {
      best = std::min(best, sse_for_threshold(v, t));
    }
    // thresholds at the distinct values are the only ones that matter
    for (uint16_t x : v) best = std::min(best, sse_for_threshold(v, x));
    EXPECT_LE(sse_for_threshold(v, e.high_from), best * (1 + 1e-12) + 1e-9) << "trial " << trial;
    const auto mm = std::minmax_element(v.begin(), v.end());
    const TwoMeans l = lloyd_two_means(v, *mm.first, *mm.second, 1000);
    EXPECT_GE(sse_for_threshold(v, l.high_from), sse_for_threshold(v, e.high_from) - 1e-6);
  }
}

TEST(TwoMeans, IterationCapStopsLloyd) {
  // A long ramp with one far outlier converges slowly from min/max initialisation.
  std::vector<uint16_t> v;
  for (int i = 0; i < 200; ++i) v.push_back(uint16_t(i));
  v.push_back(60000);
  const TwoMeans capped = lloyd_two_means(v, 0, 60000, 1);
  EXPECT_EQ(capped.iterations, 1);
  EXPECT_FALSE(capped.converged);
  const TwoMeans free_run = lloyd_two_means(v, 0, 60000, 1000);
  EXPECT_TRUE(free_run.converged);
  EXPECT_GT(free_run.iterations, 1);
}

TEST(TwoMeans, MidpointValuesGoLowDeterministically) {
  // min 0, max 10: the value 5 is exactly halfway and must go to the low cluster.
  std::vector<uint16_t> v = {0, 5, 10};
  const TwoMeans r = lloyd_two_means(v, 0, 10, 1);
  EXPECT_EQ(r.high_from, 6u);
  EXPECT_EQ(r.low_count, 2u);
}

TEST(TwoMeans, ExtremeValuesDoNotOverflow) {
  std::vector<uint16_t> v(512, 65535);
  for (int i = 0; i < 256; ++i) v[i] = 0;
  const TwoMeans l = lloyd_two_means(v, 0, 65535, 32);
  EXPECT_DOUBLE_EQ(l.high_mean, 65535.0);
  EXPECT_DOUBLE_EQ(l.low_mean, 0.0);
  const TwoMeans e = exact_two_means(v);
  EXPECT_EQ(e.high_from, 65535u);
}

TEST(Median, LowerMedianInRange) {
  std::vector<uint16_t> v = {5, 1, 9, 3, 7, 100, 2000};
  EXPECT_EQ(median_in_range(v, 0, 10), 5);    // 1 3 5 7 9
  EXPECT_EQ(median_in_range(v, 4, 2000), 9);  // 5 7 9 100 2000 → 9
  std::vector<uint16_t> even = {1, 2, 3, 4};
  EXPECT_EQ(median_in_range(even, 0, 65535), 2);
  std::vector<uint16_t> wide = {0, 65535, 30000, 40000};
  EXPECT_EQ(median_in_range(wide, 0, 65535), 30000);
}

}  // namespace
}  // namespace svx
