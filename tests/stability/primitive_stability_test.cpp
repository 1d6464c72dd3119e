// Hard cases of the primitive (ARCHITECTURE §5): degenerate and adversarial blocks through split
// construction, the plane codec, 2-means and dominant-value resampling, and the value mapping
// of extreme and non-finite inputs (io/value_mapping.h). Every case asserts finite, correct and
// deterministic output. tests/core covers the nominal behaviour; these are the edges.

#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <span>
#include <vector>

#include "core/cube_partitions.h"
#include "core/dominant_value.h"
#include "core/plane_codec.h"
#include "core/split_construction.h"
#include "core/two_means.h"
#include "io/value_mapping.h"

namespace svx {
namespace {

SplitParams params(int n, int m) {
  SplitParams p;
  p.block_width = n;
  p.overlap = m;
  return p;
}

// f(x, y, z) at sample centres, in voxels from the split voxel's corner.
std::vector<uint16_t> block_of(const SplitParams& p,
                               const std::function<uint16_t(double, double, double)>& f) {
  const int e = p.samples_per_edge();
  std::vector<uint16_t> b;
  for (int k = 0; k < e; ++k)
    for (int j = 0; j < e; ++j)
      for (int i = 0; i < e; ++i)
        b.push_back(f(i - p.overlap + 0.5, j - p.overlap + 0.5, k - p.overlap + 0.5));
  return b;
}

bool finite_unit(const Plane& pl) {
  const double len =
      std::sqrt(double(pl.nx) * pl.nx + double(pl.ny) * pl.ny + double(pl.nz) * pl.nz);
  return std::isfinite(pl.nx) && std::isfinite(pl.ny) && std::isfinite(pl.nz) &&
         std::isfinite(pl.d) && std::abs(len - 1.0) < 1e-4;
}

bool same(const SplitResult& a, const SplitResult& b) {
  return a.outcome == b.outcome && a.voxel.front == b.voxel.front && a.voxel.back == b.voxel.back &&
         std::memcmp(&a.voxel.plane, &b.voxel.plane, sizeof(Plane)) == 0;
}

// The N³ central samples of a block, in block-local coordinates, and their values.
struct Central {
  std::vector<float> q;
  std::vector<uint16_t> v;
};
Central central(const SplitParams& p, const std::vector<uint16_t>& block) {
  Central c;
  const int n = p.block_width, e = p.samples_per_edge(), m = p.overlap;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const float fn = float(n);
        c.q.insert(c.q.end(), {(float(i) + 0.5f) / fn - 0.5f, (float(j) + 0.5f) / fn - 0.5f,
                               (float(k) + 0.5f) / fn - 0.5f});
        c.v.push_back(block[std::size_t((i + m) + e * ((j + m) + e * (k + m)))]);
      }
  return c;
}

// The split voxel, with its *encoded* plane, reproduces every central sample.
void expect_reproduces(const SplitParams& p, const std::vector<uint16_t>& block,
                       const SplitResult& r) {
  const uint32_t code = encode_split_plane(r.voxel, p);
  const SplitVoxel dec{r.voxel.front, r.voxel.back,
                       r.voxel.is_uniform() ? Plane{} : decode_plane(code)};
  const Central c = central(p, block);
  for (std::size_t i = 0; i < c.v.size(); ++i)
    EXPECT_EQ(dec.sharp_value(c.q[3 * i], c.q[3 * i + 1], c.q[3 * i + 2]), c.v[i])
        << "sample " << i;
}

TEST(StabilityPrimitive, ConstantLabelBlocksAreUniform) {
  for (int n : {2, 4})
    for (int m : {0, 1, 2})
      for (uint16_t v : {uint16_t(0), uint16_t(1), uint16_t(255), uint16_t(65535)}) {
        const SplitParams p = params(n, m);
        const auto b = block_of(p, [&](double, double, double) { return v; });
        const SplitResult r = construct_label_split(b, p);
        EXPECT_EQ(r.outcome, SplitOutcome::kConstant);
        EXPECT_TRUE(r.voxel.is_uniform());
        EXPECT_EQ(r.voxel.front, v);
        EXPECT_EQ(encode_split_plane(r.voxel, p), 0u);
      }
}

TEST(StabilityPrimitive, ConstantIntensityBlocksAreUniformAtTheExtremes) {
  for (int n : {2, 4})
    for (int m : {0, 2})
      for (uint16_t v : {uint16_t(0), uint16_t(255), uint16_t(32768), uint16_t(65535)}) {
        const SplitParams p = params(n, m);
        const auto b = block_of(p, [&](double, double, double) { return v; });
        const SplitResult r = construct_intensity_split(b, p);
        EXPECT_TRUE(r.voxel.is_uniform());
        EXPECT_EQ(r.voxel.front, v);
      }
}

TEST(StabilityPrimitive, NearConstantIntensityBelowThresholdIsUniform) {
  const SplitParams p = params(2, 2);
  std::mt19937 rng(3);
  for (int t = 0; t < 200; ++t) {
    // Range 9 < threshold 10: uniform, with a value inside the range.
    const auto b = block_of(p, [&](double, double, double) { return uint16_t(100 + rng() % 10); });
    const SplitResult r = construct_intensity_split(b, p);
    ASSERT_TRUE(r.voxel.is_uniform());
    EXPECT_GE(r.voxel.front, 100);
    EXPECT_LE(r.voxel.front, 109);
  }
}

TEST(StabilityPrimitive, MeansExactlyAtTheThresholdAreDeterministic) {
  // Two values exactly `threshold` apart: the means are 10 apart. Either outcome is allowed by
  // the rule, but it must be finite, reproducible and identical for Lloyd and exact 2-means.
  SplitParams p = params(2, 1);
  const auto b = block_of(p, [](double x, double, double) { return uint16_t(x < 2.0 ? 50 : 60); });
  const SplitResult a = construct_intensity_split(b, p);
  const SplitResult a2 = construct_intensity_split(b, p);
  p.solver = TwoMeansSolver::kExact;
  const SplitResult e = construct_intensity_split(b, p);
  EXPECT_TRUE(same(a, a2));
  EXPECT_EQ(a.outcome, e.outcome);
  if (!a.voxel.is_uniform()) {
    EXPECT_TRUE(finite_unit(a.voxel.plane));
  }
}

TEST(StabilityPrimitive, LabelFrequencyTiesGoToTheSmallerLabel) {
  const SplitParams p = params(2, 0);
  // Four voxels of label 7 (x = 0), four of label 3 (x = 1): F = 3 (tie → smaller first).
  const auto b = block_of(p, [](double x, double, double) { return uint16_t(x < 1 ? 7 : 3); });
  const SplitResult r = construct_label_split(b, p);
  EXPECT_EQ(r.outcome, SplitOutcome::kSplit);
  EXPECT_EQ(r.voxel.front, 3);
  EXPECT_EQ(r.voxel.back, 7);
  EXPECT_TRUE(finite_unit(r.voxel.plane));
  expect_reproduces(p, b, r);
}

TEST(StabilityPrimitive, ThreeWayLabelTieIsDeterministic) {
  const SplitParams p = params(4, 0);
  // 64 samples: labels 9, 4, 6 in slabs of z (16, 16, 32 → 6 first, then the 4/9 tie → 4).
  const auto b =
      block_of(p, [](double, double, double z) { return uint16_t(z < 1 ? 9 : (z < 2 ? 4 : 6)); });
  const SplitResult r = construct_label_split(b, p);
  EXPECT_EQ(r.voxel.front, 6);
  EXPECT_EQ(r.voxel.back, 4);
  EXPECT_TRUE(finite_unit(r.voxel.plane));
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(same(r, construct_label_split(b, p)));
}

TEST(StabilityPrimitive, CoincidentBarycentresCheckerboardIsUniform) {
  for (int n : {2, 4}) {
    const SplitParams p = params(n, 0);
    const auto b = block_of(p, [](double x, double y, double z) {
      return uint16_t((int(x) + int(y) + int(z)) % 2 == 0 ? 1 : 2);
    });
    const SplitResult r = construct_label_split(b, p);
    EXPECT_EQ(r.outcome, SplitOutcome::kCoincidentBarycentres) << n;
    EXPECT_TRUE(r.voxel.is_uniform());
    EXPECT_EQ(r.voxel.front, 1);  // tie in frequency → smaller label
  }
}

TEST(StabilityPrimitive, CoincidentBarycentresIntensityIsUniformWithAMedian) {
  SplitParams p = params(2, 0);
  p.choice = SplitChoice::kThreshold;  // the paper's rule (kError: the mean, below)
  // Two opposite corners high, the rest low: symmetric about the centre.
  const auto b = block_of(p, [](double x, double y, double z) {
    return uint16_t((x < 1 && y < 1 && z < 1) || (x > 1 && y > 1 && z > 1) ? 200 : 20);
  });
  const SplitResult r = construct_intensity_split(b, p);
  EXPECT_EQ(r.outcome, SplitOutcome::kCoincidentBarycentres);
  EXPECT_EQ(r.voxel.front, 20);  // median of the larger cluster
}

TEST(StabilityPrimitive, OneVoxelSliverLabelIsReproduced) {
  for (int n : {2, 4})
    for (int m : {0, 1, 2}) {
      const SplitParams p = params(n, m);
      // One voxel of label 5 in the central corner sample (0, 0, 0), 0 elsewhere.
      const auto b = block_of(p, [](double x, double y, double z) {
        return uint16_t(x > 0 && x < 1 && y > 0 && y < 1 && z > 0 && z < 1 ? 5 : 0);
      });
      const SplitResult r = construct_label_split(b, p);
      ASSERT_EQ(r.outcome, SplitOutcome::kSplit) << n << " " << m;
      EXPECT_TRUE(finite_unit(r.voxel.plane));
      expect_reproduces(p, b, r);
    }
}

TEST(StabilityPrimitive, OneVoxelThinSliverIntensityIsSplit) {
  SplitParams p = params(4, 2);
  p.choice = SplitChoice::kThreshold;  // F and B are cluster medians only under the paper's rule
  // A one-voxel plane x ∈ [1, 2) of 240 in 10.
  const auto b =
      block_of(p, [](double x, double, double) { return uint16_t(x > 1 && x < 2 ? 240 : 10); });
  const SplitResult r = construct_intensity_split(b, p);
  EXPECT_TRUE(r.voxel.is_uniform() || finite_unit(r.voxel.plane));
  EXPECT_TRUE(r.voxel.front == 240 || r.voxel.front == 10);
  EXPECT_TRUE(r.voxel.back == 240 || r.voxel.back == 10);
}

TEST(StabilityPrimitive, PlaneThroughSampleCentresKeepsEverySample) {
  // Samples exactly on the exact plane go to B (n·q + d > 0 is strict); the encoder must keep
  // them there. Half-spaces x ≥ 1 (between samples) and through sample centres on diagonals.
  for (int n : {2, 4}) {
    const SplitParams p = params(n, 0);
    const auto b =
        block_of(p, [](double x, double y, double) { return uint16_t(x + y > 2.0 ? 1 : 0); });
    const SplitResult r = construct_label_split(b, p);
    ASSERT_FALSE(r.voxel.is_uniform());
    expect_reproduces(p, b, r);
  }
}

TEST(StabilityPrimitive, PlaneThroughTheBlockCornerKeepsTheCornerSample) {
  const SplitParams p = params(4, 0);
  // Only the far corner sample (3, 3, 3) is label 2.
  const auto b = block_of(
      p, [](double x, double y, double z) { return uint16_t(x > 3 && y > 3 && z > 3 ? 2 : 1); });
  const SplitResult r = construct_label_split(b, p);
  ASSERT_EQ(r.outcome, SplitOutcome::kSplit);
  expect_reproduces(p, b, r);
}

TEST(StabilityPrimitive, AxisAlignedNormalsAndZeroOffsetEncodeExactly) {
  const float axes[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& a : axes) {
    const Plane d = decode_plane(encode_plane(Plane{a[0], a[1], a[2], 0.0f}));
    EXPECT_EQ(d.nx, a[0]);
    EXPECT_EQ(d.ny, a[1]);
    EXPECT_EQ(d.nz, a[2]);
    EXPECT_EQ(d.d, 0.0f);
  }
}

TEST(StabilityPrimitive, DenormalAndTinyNormalComponentsEncodeFinitely) {
  const float tiny[] = {std::numeric_limits<float>::denorm_min(), FLT_MIN, 1e-30f, 1e-20f, 1e-7f};
  for (float t : tiny) {
    for (const Plane& pl :
         {Plane{1.0f, t, -t, 0.1f}, Plane{t, t, 1.0f, -0.3f}, Plane{-t, -1.0f, t, 0.0f}}) {
      const uint32_t code = encode_plane(pl);
      const Plane d = decode_plane(code);
      EXPECT_TRUE(finite_unit(d)) << t;
      EXPECT_NEAR(d.nx * pl.nx + d.ny * pl.ny + d.nz * pl.nz, 1.0, 1e-4);
    }
  }
}

TEST(StabilityPrimitive, OffsetsFarOutsideTheBlockClampWithoutChangingClassification) {
  for (float off : {-1e30f, -10.0f, -0.8661f, 0.8661f, 10.0f, 1e30f}) {
    const Plane pl{0.6f, 0.0f, 0.8f, off};
    const Plane d = decode_plane(encode_plane(pl));
    EXPECT_TRUE(finite_unit(d));
    for (float q : {-0.5f, 0.0f, 0.5f})
      EXPECT_EQ(d.signed_distance(q, q, q) > 0.0f, pl.signed_distance(q, q, q) > 0.0f) << off;
  }
}

TEST(StabilityPrimitive, ExtremeSixteenBitValuesSplitCleanly) {
  for (int n : {2, 4}) {
    SplitParams p = params(n, 1);
    p.choice = SplitChoice::kThreshold;  // F and B: cluster medians (the paper's rule)
    const auto b = block_of(p, [](double x, double y, double z) {
      return uint16_t(x + 0.3 * y - 0.2 * z > 1.0 ? 65535 : 0);
    });
    const SplitResult r = construct_intensity_split(b, p);
    ASSERT_EQ(r.outcome, SplitOutcome::kSplit);
    EXPECT_EQ(r.voxel.front, 65535);
    EXPECT_EQ(r.voxel.back, 0);
    EXPECT_TRUE(finite_unit(r.voxel.plane));
    // As labels: the barycentre plane of an oblique boundary need not separate every sample
    // (the method's approximation, not a stability issue); F, B and the plane stay exact/finite.
    const SplitResult l = construct_label_split(b, p);
    ASSERT_EQ(l.outcome, SplitOutcome::kSplit);
    EXPECT_TRUE(l.voxel.front == 0 || l.voxel.front == 65535);
    EXPECT_EQ(uint32_t(l.voxel.front) + l.voxel.back, 65535u);
    EXPECT_TRUE(finite_unit(l.voxel.plane));
    EXPECT_TRUE(finite_unit(decode_plane(encode_split_plane(l.voxel, p))));
  }
}

TEST(StabilityPrimitive, TwoMeansOnExtremesAndTiesIsExactInIntegers) {
  std::vector<uint16_t> v(512, 0);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = i % 2 ? 65535 : 0;
  const TwoMeans l = lloyd_two_means(v, 0, 65535, 32);
  const TwoMeans e = exact_two_means(v);
  // Any threshold in (0, 65535] is the same partition; the clusters must be identical.
  EXPECT_EQ(l.low_count, e.low_count);
  EXPECT_EQ(l.high_count, e.high_count);
  EXPECT_EQ(e.low_mean, 0.0);
  EXPECT_EQ(e.high_mean, 65535.0);
  EXPECT_EQ(l.low_mean, 0.0);
  EXPECT_EQ(l.high_mean, 65535.0);
  EXPECT_EQ(l.low_count + l.high_count, 512u);
  // Three equally spaced values: 0, 100, 200, equal counts — the middle is halfway on the
  // first step and goes low; both solvers stay finite with non-empty clusters.
  std::vector<uint16_t> w;
  for (int i = 0; i < 30; ++i) w.push_back(uint16_t((i % 3) * 100));
  for (int cap : {1, 2, 32}) {
    const TwoMeans t = lloyd_two_means(w, 0, 200, cap);
    EXPECT_GT(t.low_count, 0u);
    EXPECT_GT(t.high_count, 0u);
    EXPECT_TRUE(std::isfinite(t.low_mean) && std::isfinite(t.high_mean));
  }
}

TEST(StabilityPrimitive, LloydIterationCapOneStaysFiniteOnAdversarialRamps) {
  SplitParams p = params(4, 2);
  p.max_iterations = 1;
  std::mt19937 rng(11);
  for (int t = 0; t < 300; ++t) {
    // A skewed ramp: one far outlier and a dense cluster, where one Lloyd step is far from the
    // optimum.
    const uint16_t lo = uint16_t(rng() % 1000), hi = uint16_t(lo + 50 + rng() % 60000);
    const auto b = block_of(p, [&](double x, double y, double z) {
      return uint16_t(x + y + z > 11.5 ? hi : lo + uint16_t(rng() % 40));
    });
    const SplitResult r = construct_intensity_split(b, p);
    EXPECT_LE(r.iterations, 1);
    if (!r.voxel.is_uniform()) {
      ASSERT_TRUE(finite_unit(r.voxel.plane));
    }
  }
}

TEST(StabilityPrimitive, RandomBlocksAreFiniteForEveryNAndM) {
  std::mt19937 rng(5);
  for (int n : {2, 4})
    for (int m : {0, 1, 2})
      for (int t = 0; t < 300; ++t) {
        const SplitParams p = params(n, m);
        const int labels = 2 + int(rng() % 3);
        const auto b =
            block_of(p, [&](double, double, double) { return uint16_t(rng() % labels); });
        const SplitResult l = construct_label_split(b, p);
        if (!l.voxel.is_uniform()) {
          ASSERT_TRUE(finite_unit(l.voxel.plane));
          ASSERT_TRUE(finite_unit(decode_plane(encode_split_plane(l.voxel, p))));
        }
        const auto bi =
            block_of(p, [&](double, double, double) { return uint16_t(rng() % 65536); });
        const SplitResult i = construct_intensity_split(bi, p);
        if (!i.voxel.is_uniform()) {
          ASSERT_TRUE(finite_unit(i.voxel.plane));
        }
      }
}

TEST(StabilityPrimitive, ConstructionIsIdenticalForAnyThreadCount) {
  const SplitParams p = params(2, 2);
  std::vector<std::vector<uint16_t>> blocks;
  std::mt19937 rng(9);
  for (int t = 0; t < 2000; ++t) {
    const double a = double(rng() % 1000) / 500.0 - 1, c = double(rng() % 1000) / 500.0 - 1;
    blocks.push_back(block_of(p, [&](double x, double y, double z) {
      return uint16_t((a * x + c * y + z > 1.0 ? 180 : 30) + rng() % 9);
    }));
  }
  auto run = [&](int threads) {
    std::vector<SplitResult> out(blocks.size());
    tbb::task_arena arena(threads);
    arena.execute([&] {
      tbb::parallel_for(std::size_t(0), blocks.size(),
                        [&](std::size_t i) { out[i] = construct_intensity_split(blocks[i], p); });
    });
    return out;
  };
  const auto one = run(1), two = run(2);
  for (std::size_t i = 0; i < one.size(); ++i) ASSERT_TRUE(same(one[i], two[i])) << i;
}

// --- SplitChoice::kError (issue 15): the split voxel fitted to the block's own samples. ---

// Σ (v − reconstruction)² over the N³ own samples, with the encoded plane.
int64_t own_error(const SplitParams& p, const std::vector<uint16_t>& block, const SplitVoxel& v) {
  const Central c = central(p, block);
  const SplitVoxel dec{v.front, v.back,
                       v.is_uniform() ? Plane{} : decode_plane(encode_split_plane(v, p))};
  int64_t e = 0;
  for (std::size_t i = 0; i < c.v.size(); ++i) {
    const int64_t r = dec.sharp_value(c.q[3 * i], c.q[3 * i + 1], c.q[3 * i + 2]);
    e += (r - c.v[i]) * (r - c.v[i]);
  }
  return e;
}

// The uniform alternative: the rounded mean of the own samples, and its error.
std::pair<uint16_t, int64_t> own_uniform(const SplitParams& p, const std::vector<uint16_t>& block) {
  const Central c = central(p, block);
  int64_t sum = 0;
  for (uint16_t v : c.v) sum += v;
  const int64_t n = int64_t(c.v.size());
  const uint16_t mean = uint16_t((2 * sum + n) / (2 * n));
  return {mean, own_error(p, block, SplitVoxel::uniform(mean))};
}

// What every kError result must satisfy: finite, deterministic, and a split only where it beats
// the uniform voxel on the own samples by the margin (with the plane as encoded).
void expect_error_rule(const SplitParams& p, const std::vector<uint16_t>& block,
                       const SplitResult& r) {
  EXPECT_TRUE(same(r, construct_intensity_split(block, p)));
  const auto [mean, uniform_error] = own_uniform(p, block);
  if (r.voxel.is_uniform()) {
    EXPECT_EQ(r.voxel.front, mean);
    return;
  }
  ASSERT_TRUE(finite_unit(r.voxel.plane));
  ASSERT_TRUE(finite_unit(decode_plane(encode_split_plane(r.voxel, p))));
  EXPECT_LT(double(own_error(p, block, r.voxel)), (1.0 - p.split_margin) * double(uniform_error));
}

TEST(StabilityPrimitive, ErrorChoiceFlatGradientsAreUniformOrBetterThanUniform) {
  // Linear ramps in many directions and slopes, 8- and 16-bit ranges: shallow ones (range under
  // the threshold) are uniform with the mean; steep ones split only where that helps.
  std::mt19937 rng(21);
  for (int n : {2, 4})
    for (int m : {0, 1, 2})
      for (int t = 0; t < 200; ++t) {
        const SplitParams p = params(n, m);
        const double gx = double(int(rng() % 2001) - 1000) / 1000.0,
                     gy = double(int(rng() % 2001) - 1000) / 1000.0,
                     gz = double(int(rng() % 2001) - 1000) / 1000.0;
        const double slope = t % 4 == 0 ? 1.0 : double(1 + rng() % 3000) / 10.0;  // per voxel
        const double base = double(rng() % 2) == 0 ? 128.0 : 30000.0;
        const auto b = block_of(p, [&](double x, double y, double z) {
          return uint16_t(std::lround(base + slope * (gx * x + gy * y + gz * z)));
        });
        const SplitResult r = construct_intensity_split(b, p);
        expect_error_rule(p, b, r);
      }
}

TEST(StabilityPrimitive, ErrorChoiceExactRampIsUniformWithTheMeanBelowTheThreshold) {
  const SplitParams p = params(2, 2);
  // Range 7 over the 6³ block (below 10): uniform with the own samples' rounded mean.
  const auto b =
      block_of(p, [](double x, double, double) { return uint16_t(100 + std::floor(x + 2.0)); });
  const SplitResult r = construct_intensity_split(b, p);
  ASSERT_TRUE(r.voxel.is_uniform());
  EXPECT_EQ(r.voxel.front, own_uniform(p, b).first);
}

TEST(StabilityPrimitive, ErrorChoicePureNoiseSplitsOnlyWhereItPays) {
  std::mt19937 rng(22);
  std::normal_distribution<double> g(0.0, 1.0);
  int splits = 0, blocks = 0;
  for (int n : {2, 4})
    for (int m : {0, 2})
      for (double sigma : {3.0, 40.0, 3000.0})
        for (int t = 0; t < 150; ++t, ++blocks) {
          const SplitParams p = params(n, m);
          const auto b = block_of(p, [&](double, double, double) {
            return uint16_t(std::clamp(std::lround(32768.0 + sigma * g(rng)), 0L, 65535L));
          });
          const SplitResult r = construct_intensity_split(b, p);
          expect_error_rule(p, b, r);
          splits += r.voxel.is_uniform() ? 0 : 1;
        }
  // Noise below the threshold never splits; the rest may, but only by the rule above.
  EXPECT_LT(splits, blocks);
}

TEST(StabilityPrimitive, ErrorChoiceOneVoxelFeatureIsReproducedExactly) {
  for (int n : {2, 4})
    for (int m : {0, 1, 2})
      for (uint16_t hi : {uint16_t(200), uint16_t(65535)}) {
        const SplitParams p = params(n, m);
        // One voxel (the central block's corner sample) of `hi` in 10.
        const auto b = block_of(p, [&](double x, double y, double z) {
          return uint16_t(x > 0 && x < 1 && y > 0 && y < 1 && z > 0 && z < 1 ? hi : 10);
        });
        const SplitResult r = construct_intensity_split(b, p);
        ASSERT_EQ(r.outcome, SplitOutcome::kSplit) << n << " " << m;
        expect_error_rule(p, b, r);
        expect_reproduces(p, b, r);  // F = hi, B = 10, the plane cuts that one sample off
      }
}

// Every way a plane can part the eight own samples of an N = 2 split voxel (core/
// cube_partitions.h), as a two-valued block: the fitted split voxel reproduces each exactly —
// with the overlap repeating the nearest own sample, and with an overlap of a third value.
TEST(StabilityPrimitive, ErrorChoiceReproducesEveryPlanePartitionOfTwoCubed) {
  for (int m : {0, 1, 2})
    for (bool third_value : {false, true})
      for (const CubePartition& part : cube_partitions())
        for (const auto& values : {std::pair<uint16_t, uint16_t>{1000, 3000}, {65535, 0}}) {
          if (third_value && m == 0) continue;
          const uint16_t lower = values.first, upper = values.second;  // captured below
          const SplitParams p = params(2, m);
          const auto b = block_of(p, [&](double x, double y, double z) {
            const bool own = x > 0 && x < 2 && y > 0 && y < 2 && z > 0 && z < 2;
            if (third_value && !own) return uint16_t((lower + upper) / 2 + 7);
            const int i = (x > 1 ? 1 : 0) + (y > 1 ? 2 : 0) + (z > 1 ? 4 : 0);
            return (part.lower_mask >> i) & 1u ? lower : upper;
          });
          const SplitResult r = construct_intensity_split(b, p);
          ASSERT_EQ(r.outcome, SplitOutcome::kSplit)
              << int(part.lower_mask) << " M " << m << " third " << third_value;
          expect_error_rule(p, b, r);
          expect_reproduces(p, b, r);
          ASSERT_FALSE(::testing::Test::HasFailure())
              << int(part.lower_mask) << " M " << m << " third " << third_value;
        }
}

// N = 2 on noisy and random blocks: a kept split voxel fits its own samples as well as the
// best of all 51 plane partitions with rounded side means, up to the search's ranking by
// least squares (within 2: each side's rounded mean is at most ½ from its mean), with the
// plane as encoded. The candidate normals alone miss that optimum: with the partitions' search
// switched off, 40 of these blocks fail.
TEST(StabilityPrimitive, ErrorChoiceFitsTheBestPlanePartitionOfTwoCubed) {
  std::mt19937 rng(15);
  std::normal_distribution<double> g(0.0, 1.0);
  int splits = 0;
  for (int m : {0, 2})
    for (int t = 0; t < 600; ++t) {
      const SplitParams p = params(2, m);
      const auto& parts = cube_partitions();
      const CubePartition& part = parts[rng() % parts.size()];
      const double sigma = t % 3 == 0 ? 20.0 : 400.0;
      const double lower = double(1000 + rng() % 20000), upper = double(1000 + rng() % 20000);
      const auto b = block_of(p, [&](double x, double y, double z) {
        const int i = (x > 1 ? 1 : 0) + (y > 1 ? 2 : 0) + (z > 1 ? 4 : 0);
        const double v = ((part.lower_mask >> i) & 1u ? lower : upper) + sigma * g(rng);
        return uint16_t(std::clamp(std::lround(v), 0L, 65535L));
      });
      const SplitResult r = construct_intensity_split(b, p);
      expect_error_rule(p, b, r);
      if (r.voxel.is_uniform()) continue;
      ++splits;
      const Central c = central(p, b);
      int64_t best = INT64_MAX;
      for (const CubePartition& q : parts) {
        int64_t sum[2] = {0, 0}, count[2] = {0, 0};
        for (int i = 0; i < 8; ++i) {
          sum[(q.lower_mask >> i) & 1u] += c.v[std::size_t(i)];
          ++count[(q.lower_mask >> i) & 1u];
        }
        int64_t e = 0;
        for (int i = 0; i < 8; ++i) {
          const int side = (q.lower_mask >> i) & 1u;
          const int64_t mean = (2 * sum[side] + count[side]) / (2 * count[side]);
          e += (c.v[std::size_t(i)] - mean) * (c.v[std::size_t(i)] - mean);
        }
        best = std::min(best, e);
      }
      EXPECT_LE(own_error(p, b, r.voxel), best + 2) << "M " << m << " block " << t;
    }
  EXPECT_GT(splits, 1000);
}

TEST(StabilityPrimitive, ErrorChoiceExtremeValuesSplitExactlyWithoutOverflow) {
  for (int n : {2, 4})
    for (int m : {0, 2}) {
      const SplitParams p = params(n, m);
      // 0 and 65535 on either side of an oblique plane through the block: the fit along the
      // barycentre normal need not separate every sample (F or B may be a mean), but it must
      // follow the rule, in range, without overflow.
      const auto b = block_of(p, [&](double x, double y, double z) {
        return uint16_t(x + 0.5 * y - 0.3 * z > 0.5 * n ? 65535 : 0);
      });
      const SplitResult r = construct_intensity_split(b, p);
      ASSERT_EQ(r.outcome, SplitOutcome::kSplit) << n << " " << m;
      expect_error_rule(p, b, r);
      EXPECT_GT(r.voxel.front, 32767);
      EXPECT_LT(r.voxel.back, 32768);
      // Along an axis the fit is exact.
      const auto a =
          block_of(p, [&](double x, double, double) { return uint16_t(x > 0.5 * n ? 65535 : 0); });
      const SplitResult ra = construct_intensity_split(a, p);
      ASSERT_EQ(ra.outcome, SplitOutcome::kSplit) << n << " " << m;
      EXPECT_EQ(ra.voxel.front, 65535);
      EXPECT_EQ(ra.voxel.back, 0);
      EXPECT_EQ(own_error(p, a, ra.voxel), 0) << n << " " << m;
    }
}

TEST(StabilityPrimitive, ErrorChoicePartialVolumeEdgePlacesThePlaneInTheGap) {
  // A sharp edge at x = 2.25 of a 4-wide split voxel, box-filtered: samples at 0.5 and 1.5 are
  // 0, the one at 2.5 is 75 % of 150 (112), the one at 3.5 is 150. The cut goes between 1.5
  // and 2.5, and the plane sits where 0 → 112 crosses (F + B) / 2: nearer the true edge than
  // the middle of the gap (2.0).
  SplitParams p = params(4, 0);
  const auto b = block_of(
      p, [](double x, double, double) { return uint16_t(x < 2.0 ? 0 : (x < 3.0 ? 112 : 150)); });
  const SplitResult r = construct_intensity_split(b, p);
  ASSERT_EQ(r.outcome, SplitOutcome::kSplit);
  EXPECT_EQ(r.voxel.front, 131);
  EXPECT_EQ(r.voxel.back, 0);
  ASSERT_NEAR(r.voxel.plane.nx, 1.0, 1e-6);
  const double cut = 4.0 * (0.5 - double(r.voxel.plane.d));  // in voxels from the corner
  EXPECT_GT(cut, 2.0);
  EXPECT_LT(cut, 2.25);
  expect_error_rule(p, b, r);
  p.partial_volume = false;
  const SplitResult mid = construct_intensity_split(b, p);
  EXPECT_NEAR(4.0 * (0.5 - double(mid.voxel.plane.d)), 2.0, 1e-5);
}

TEST(StabilityPrimitive, ErrorChoiceIsIdenticalForAnyThreadCount) {
  const SplitParams p = params(2, 2);
  std::vector<std::vector<uint16_t>> blocks;
  std::mt19937 rng(23);
  for (int t = 0; t < 2000; ++t) {
    const double a = double(rng() % 1000) / 500.0 - 1, c = double(rng() % 1000) / 500.0 - 1;
    const double slope = double(rng() % 40);
    blocks.push_back(block_of(p, [&](double x, double y, double z) {
      // Clamped: the overlap's samples have x < 0, where 30 + slope · x goes below 0 (a negative
      // double to uint16_t is undefined behaviour; UBSan's sanitized suite found it).
      const double v = (a * x + c * y + z > 1.0 ? 180 : 30) + slope * x + double(rng() % 9);
      return uint16_t(std::clamp(v, 0.0, 65535.0));
    }));
  }
  auto run = [&](int threads) {
    std::vector<SplitResult> out(blocks.size());
    tbb::task_arena arena(threads);
    arena.execute([&] {
      tbb::parallel_for(std::size_t(0), blocks.size(),
                        [&](std::size_t i) { out[i] = construct_intensity_split(blocks[i], p); });
    });
    return out;
  };
  const auto one = run(1), two = run(2);
  for (std::size_t i = 0; i < one.size(); ++i) ASSERT_TRUE(same(one[i], two[i])) << i;
}

TEST(StabilityPrimitive, CoveredMeanValueIsABoxFilterOfTheSharpValue) {
  // Half-space x > 0 of a split voxel: the whole voxel is half F, half B... with 27 lattice
  // points that is 9 F-votes of 27 for the plane x = 0.5/3 (one lattice column).
  const SplitVoxel v{65535, 0, Plane{1.0f, 0.0f, 0.0f, -1.0f / 6.0f}};
  const float lo[3] = {-0.5f, -0.5f, -0.5f}, hi[3] = {0.5f, 0.5f, 0.5f};
  EXPECT_EQ(covered_mean_value(v, lo, hi), uint16_t((2u * 9u * 65535u + 27u) / 54u));
  EXPECT_EQ(covered_mean_value(SplitVoxel::uniform(65535), lo, hi), 65535);
  EXPECT_EQ(dominant_value(v, lo, hi), 0);
}

TEST(StabilityPrimitive, DominantValueOnAPlaneThroughTheLatticeIsDecided) {
  // The plane n = x passes through the middle lattice column: 9 of 27 samples on it (→ B),
  // 9 on F's side: B dominates, decided without a tie and the same every time.
  const SplitVoxel v{7, 3, Plane{1, 0, 0, 0}};
  EXPECT_EQ(dominant_value(v), 3);
  const SplitVoxel w{7, 3, Plane{1, 0, 0, -1e-7f}};
  EXPECT_EQ(dominant_value(w), 3);
  const SplitVoxel u{7, 3, Plane{1, 0, 0, 1e-7f}};
  EXPECT_EQ(dominant_value(u), 7);  // the middle column moves to F: 18 of 27
  // Degenerate regions (zero width) stay defined.
  const float lo[3] = {0.1f, 0.1f, 0.1f}, hi[3] = {0.1f, 0.1f, 0.1f};
  EXPECT_EQ(dominant_value(v, lo, hi), 7);
}

// io/value_mapping.h: NaN → 0, ±Inf → ends, out-of-range clamps, denormals not flushed.
std::vector<uint16_t> map_f32(const std::vector<float>& in, float lo, float hi, int bits) {
  const ValueMapping m = ValueMapping::for_type(VoxelType::kF32, std::pair{lo, hi}, bits);
  std::vector<uint16_t> out(in.size());
  map_to_samples(m, std::as_bytes(std::span(in)), out);
  return out;
}

TEST(StabilityPrimitive, FloatNaNAndInfinitiesMapAsDocumented) {
  const float nan = std::numeric_limits<float>::quiet_NaN(),
              inf = std::numeric_limits<float>::infinity();
  const float snan = std::numeric_limits<float>::signaling_NaN();
  for (int bits : {8, 16}) {
    const uint16_t top = uint16_t((1u << bits) - 1);
    const auto s = map_f32({nan, -nan, snan, inf, -inf, 0.0f, 1.0f}, 0.0f, 1.0f, bits);
    EXPECT_EQ(s[0], 0);
    EXPECT_EQ(s[1], 0);
    EXPECT_EQ(s[2], 0);
    EXPECT_EQ(s[3], top);
    EXPECT_EQ(s[4], 0);
    EXPECT_EQ(s[5], 0);
    EXPECT_EQ(s[6], top);
  }
}

TEST(StabilityPrimitive, FloatExtremesClampAndDenormalsAreNotFlushed) {
  const float dn = std::numeric_limits<float>::denorm_min();
  const auto s =
      map_f32({FLT_MAX, -FLT_MAX, FLT_MIN, -FLT_MIN, dn, -dn, 0.0f, -0.0f}, -1.0f, 1.0f, 16);
  EXPECT_EQ(s[0], 65535);
  EXPECT_EQ(s[1], 0);
  // Tiny numbers map to the sample of 0: round(0.5 · 65535) = 32768 (ties up).
  for (int i = 2; i < 8; ++i) EXPECT_EQ(s[std::size_t(i)], 32768) << i;
  // With lo = 0, a denormal is an ordinary tiny positive number → 0; with a denormal range
  // [0, 2·dn] it is the midpoint (not flushed to zero).
  EXPECT_EQ(map_f32({dn}, 0.0f, 1.0f, 8)[0], 0);
  EXPECT_EQ(map_f32({dn}, 0.0f, 2 * dn, 8)[0], 128);
  // Huge ranges stay finite.
  const auto h = map_f32({0.0f, FLT_MAX, -FLT_MAX}, -FLT_MAX, FLT_MAX, 16);
  EXPECT_EQ(h[0], 32768);
  EXPECT_EQ(h[1], 65535);
  EXPECT_EQ(h[2], 0);
}

TEST(StabilityPrimitive, SignedSixteenBitExtremesMapLosslessly) {
  const std::vector<int16_t> in{-32768, -1, 0, 1, 32767};
  const ValueMapping m = ValueMapping::for_type(VoxelType::kI16);
  std::vector<uint16_t> out(in.size());
  map_to_samples(m, std::as_bytes(std::span(in)), out);
  EXPECT_EQ(out, (std::vector<uint16_t>{0, 32767, 32768, 32769, 65535}));
  for (std::size_t i = 0; i < in.size(); ++i) EXPECT_EQ(m.to_source(out[i]), double(in[i]));
}

TEST(StabilityPrimitive, UnsignedExtremesMapByIdentity) {
  const std::vector<uint16_t> in{0, 1, 255, 256, 65534, 65535};
  const ValueMapping m = ValueMapping::for_type(VoxelType::kU16);
  std::vector<uint16_t> out(in.size());
  map_to_samples(m, std::as_bytes(std::span(in)), out);
  EXPECT_EQ(out, in);
  const std::vector<uint8_t> b{0, 255};
  std::vector<uint16_t> ob(2);
  map_to_samples(ValueMapping::for_type(VoxelType::kU8), std::as_bytes(std::span(b)), ob);
  EXPECT_EQ(ob, (std::vector<uint16_t>{0, 255}));
}

}  // namespace
}  // namespace svx
