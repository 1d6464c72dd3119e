// The split-voxel primitive: planes recovered on analytic half-spaces and spheres within the
// bounds stated here, and the hard cases of ARCHITECTURE §5 — constant blocks, label-frequency
// ties, coincident barycentres, one-voxel slivers, a single outlier, extreme values, every N and M
// — finite, correct and deterministic.

#include "core/split_construction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "core/dominant_value.h"
#include "core/plane_codec.h"

namespace svx {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Fills a block from f(x, y, z) evaluated at sample centres, in voxels from the split voxel's
// corner (the central N³ samples span [0, N)³).
std::vector<uint16_t> make_block(const SplitParams& p,
                                 const std::function<uint16_t(double, double, double)>& f) {
  const int e = p.samples_per_edge();
  std::vector<uint16_t> block;
  block.reserve(std::size_t(e) * e * e);
  for (int k = 0; k < e; ++k)
    for (int j = 0; j < e; ++j)
      for (int i = 0; i < e; ++i)
        block.push_back(f(i - p.overlap + 0.5, j - p.overlap + 0.5, k - p.overlap + 0.5));
  return block;
}

// The paper's construction (SplitChoice::kThreshold): these cases pin its rule — F and B are
// cluster medians, the threshold alone decides. The error-fitted default is covered by
// tests/stability (StabilityPrimitive.ErrorChoice*).
SplitParams params(int n, int m) {
  SplitParams p;
  p.block_width = n;
  p.overlap = m;
  p.choice = SplitChoice::kThreshold;
  return p;
}

bool finite(const SplitVoxel& v) {
  return std::isfinite(v.plane.nx) && std::isfinite(v.plane.ny) && std::isfinite(v.plane.nz) &&
         std::isfinite(v.plane.d);
}

// Angle between the recovered normal and the true one, in degrees.
double normal_error_degrees(const Plane& got, double nx, double ny, double nz) {
  const double dot = got.nx * nx + got.ny * ny + got.nz * nz;
  return std::acos(std::clamp(dot, -1.0, 1.0)) * 180.0 / kPi;
}

TEST(SplitConstruction, ConstantBlocksAreUniformForEveryNAndM) {
  for (int n : {2, 4}) {
    for (int m : {0, 1, 2}) {
      const SplitParams p = params(n, m);
      for (uint16_t value : {uint16_t(0), uint16_t(255), uint16_t(65535)}) {
        const auto block = make_block(p, [&](double, double, double) { return value; });
        const SplitResult l = construct_label_split(block, p);
        const SplitResult i = construct_intensity_split(block, p);
        EXPECT_EQ(l.outcome, SplitOutcome::kConstant);
        EXPECT_EQ(i.outcome, SplitOutcome::kConstant);
        EXPECT_TRUE(l.voxel.is_uniform());
        EXPECT_EQ(l.voxel.front, value);
        EXPECT_EQ(i.voxel.front, value);
        EXPECT_EQ(encode_split_plane(l.voxel, p), 0u);
      }
    }
  }
}

TEST(SplitConstruction, AxisAlignedHalfSpaceGivesTheExactPlane) {
  // Label 7 where x > 1 (voxels), label 3 elsewhere: the boundary is the plane x = 1, the
  // middle of a 2-wide split voxel, i.e. q_x = 0.
  for (int m : {0, 1, 2}) {
    const SplitParams p = params(2, m);
    const auto block = make_block(p, [](double x, double, double) { return x > 1.0 ? 7 : 3; });
    const SplitResult r = construct_label_split(block, p);
    ASSERT_EQ(r.outcome, SplitOutcome::kSplit) << "M=" << m;
    EXPECT_EQ(r.voxel.front + r.voxel.back, 10);
    const float sign = r.voxel.front == 7 ? 1.0f : -1.0f;
    EXPECT_NEAR(r.voxel.plane.nx * sign, 1.0f, 1e-6f);
    EXPECT_NEAR(r.voxel.plane.ny, 0.0f, 1e-6f);
    EXPECT_NEAR(r.voxel.plane.nz, 0.0f, 1e-6f);
    EXPECT_NEAR(r.voxel.plane.d, 0.0f, 1e-6f);
  }
}

// Planes through the central block at random orientations: the barycentre construction is an
// approximation (the two sides of a cut cube are not symmetric about the plane), so the bound
// is measured, stated and pinned here.
struct RecoveryStats {
  double worst_angle = 0, mean_angle = 0;
  int misclassified_far = 0;  // central samples > 0.5 voxel from the true plane on the wrong side
  int trials = 0;
};

RecoveryStats recover_random_half_spaces(const SplitParams& p, bool intensities, double noise) {
  std::mt19937 rng(2024 + p.block_width * 10 + p.overlap);
  std::normal_distribution<double> g(0.0, 1.0);
  const double n = p.block_width;
  std::uniform_real_distribution<double> offset(-0.35 * n, 0.35 * n);
  RecoveryStats s;
  for (int t = 0; t < 2000; ++t) {
    double nx = g(rng), ny = g(rng), nz = g(rng);
    const double len = std::sqrt(nx * nx + ny * ny + nz * nz);
    nx /= len, ny /= len, nz /= len;
    const double c = 0.5 * n, off = offset(rng);  // plane n·(x − centre) = off
    auto dist = [&](double x, double y, double z) {
      return nx * (x - c) + ny * (y - c) + nz * (z - c) - off;
    };
    std::normal_distribution<double> ng(0.0, noise);
    const auto block = make_block(p, [&](double x, double y, double z) -> uint16_t {
      const bool inside = dist(x, y, z) > 0;
      if (!intensities) return inside ? 2 : 1;
      return uint16_t(std::clamp(std::lround((inside ? 180.0 : 60.0) + ng(rng)), 0L, 255L));
    });
    const SplitResult r =
        intensities ? construct_intensity_split(block, p) : construct_label_split(block, p);
    if (r.outcome != SplitOutcome::kSplit) continue;  // plane barely touching the block
    ++s.trials;
    // F is the majority label, which may be either side: orient the true normal towards F.
    const uint16_t inside_value = intensities ? r.voxel.front : 2;
    const double sign = r.voxel.front == inside_value ? 1.0 : -1.0;
    const double a = normal_error_degrees(r.voxel.plane, sign * nx, sign * ny, sign * nz);
    s.worst_angle = std::max(s.worst_angle, a);
    s.mean_angle += a;
    const Plane coded = decode_plane(encode_split_plane(r.voxel, p));
    for (int k = 0; k < p.block_width; ++k)
      for (int j = 0; j < p.block_width; ++j)
        for (int i = 0; i < p.block_width; ++i) {
          const double x = i + 0.5, y = j + 0.5, z = k + 0.5;
          const double d = dist(x, y, z);
          if (std::fabs(d) < 0.5) continue;
          const SplitVoxel coded_voxel{r.voxel.front, r.voxel.back, coded};
          const bool got_inside = coded_voxel.sharp_value(float(x / n - 0.5), float(y / n - 0.5),
                                                          float(z / n - 0.5)) == inside_value;
          s.misclassified_far += got_inside != (d > 0);
        }
  }
  s.mean_angle /= std::max(1, s.trials);
  return s;
}

TEST(SplitConstruction, RandomHalfSpacesAreRecoveredWithinBounds) {
  for (int n : {2, 4}) {
    for (int m : {0, 1, 2}) {
      const SplitParams p = params(n, m);
      const RecoveryStats labels = recover_random_half_spaces(p, false, 0.0);
      const RecoveryStats noisy = recover_random_half_spaces(p, true, 8.0);
      char tag_text[16];
      std::snprintf(tag_text, sizeof tag_text, "N%dM%d", n,
                    m);  // not "N" + to_string: GCC 12 -Wrestrict false positive
      const std::string tag = tag_text;
      std::printf(
          "%s: labels mean %.2f° worst %.2f°, noisy intensities mean %.2f° worst %.2f°, "
          "far samples misclassified %d / %d\n",
          tag.c_str(), labels.mean_angle, labels.worst_angle, noisy.mean_angle, noisy.worst_angle,
          labels.misclassified_far, noisy.misclassified_far);
      RecordProperty("label_mean_angle_" + tag, std::to_string(labels.mean_angle));
      RecordProperty("noisy_mean_angle_" + tag, std::to_string(noisy.mean_angle));
      EXPECT_GT(labels.trials, 1500) << tag;
      // Stated bounds (docs/ACCURACY.md): with overlap (M ≥ 1) the mean normal error stays under
      // 6° and no central sample more than half a voxel from the true boundary lands on the
      // wrong side; without overlap only the N³ samples inform the plane, so the bound is 25°
      // and a few far samples (noise) may flip.
      const double mean_bound = m == 0 ? 25.0 : 6.0;
      EXPECT_LT(labels.mean_angle, mean_bound) << tag;
      EXPECT_LT(noisy.mean_angle, mean_bound) << tag;
      if (m == 0) {
        EXPECT_LE(labels.misclassified_far, 5) << tag;
        EXPECT_LE(noisy.misclassified_far, 200) << tag;
        continue;
      }
      EXPECT_EQ(labels.misclassified_far, 0) << tag;
      EXPECT_EQ(noisy.misclassified_far, 0) << tag;
    }
  }
}

TEST(SplitConstruction, SphereNormalsPointOutwardFromTheCentre) {
  // A block on the surface of a sphere of radius 20 voxels centred far from the block: the
  // normal into the sphere (front = inside label) must point towards the centre.
  const SplitParams p = params(2, 2);
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  double worst = 0;
  for (int t = 0; t < 500; ++t) {
    double dx = g(rng), dy = g(rng), dz = g(rng);
    const double len = std::sqrt(dx * dx + dy * dy + dz * dz);
    dx /= len, dy /= len, dz /= len;
    const double r = 20.0, cx = 1.0 - dx * r, cy = 1.0 - dy * r, cz = 1.0 - dz * r;
    const auto block = make_block(p, [&](double x, double y, double z) -> uint16_t {
      const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz);
      return d2 < r * r ? 9 : 4;
    });
    const SplitResult s = construct_label_split(block, p);
    if (s.outcome != SplitOutcome::kSplit) continue;
    const double sign = s.voxel.front == 9 ? 1.0 : -1.0;
    worst =
        std::max(worst, normal_error_degrees(s.voxel.plane, -dx * sign, -dy * sign, -dz * sign));
  }
  RecordProperty("sphere_r20_worst_angle", std::to_string(worst));
  EXPECT_LT(worst, 20.0);
}

TEST(SplitConstruction, LabelFrequencyTiesPickTheSmallerLabelFirst) {
  // Three labels, 72 samples each (6³ = 216): the two smallest labels win, 2 before 5.
  const SplitParams p = params(2, 2);
  const auto block = make_block(
      p, [](double x, double, double) -> uint16_t { return x < 0 ? 5 : (x < 2 ? 2 : 8); });
  const SplitResult r = construct_label_split(block, p);
  EXPECT_EQ(r.voxel.front, 2);
  EXPECT_EQ(r.voxel.back, 5);
  // The same block again gives identical bits.
  const SplitResult again = construct_label_split(block, p);
  EXPECT_EQ(encode_split_plane(r.voxel, p), encode_split_plane(again.voxel, p));
  EXPECT_EQ(r.voxel.plane.d, again.voxel.plane.d);
}

TEST(SplitConstruction, CoincidentBarycentresGiveUniform) {
  // A 3-D checkerboard: both labels have their barycentre at the block centre.
  for (int n : {2, 4}) {
    for (int m : {0, 1, 2}) {
      const SplitParams p = params(n, m);
      const auto block = make_block(p, [](double x, double y, double z) -> uint16_t {
        return (int(std::floor(x)) + int(std::floor(y)) + int(std::floor(z))) & 1 ? 1 : 0;
      });
      const SplitResult r = construct_label_split(block, p);
      EXPECT_EQ(r.outcome, SplitOutcome::kCoincidentBarycentres) << n << m;
      EXPECT_TRUE(r.voxel.is_uniform());
      const SplitResult i = construct_intensity_split(block, p);
      EXPECT_TRUE(i.voxel.is_uniform()) << "intensity checkerboard 0/1 is below the threshold";
    }
  }
}

TEST(SplitConstruction, OneVoxelSliverAtTheFaceIsSplit) {
  // One layer of label 1 along z = 0 of the central block, label 0 elsewhere.
  for (int m : {0, 1, 2}) {
    const SplitParams p = params(2, m);
    const auto block =
        make_block(p, [](double, double, double z) -> uint16_t { return z > 0 && z < 1 ? 1 : 0; });
    const SplitResult r = construct_label_split(block, p);
    ASSERT_EQ(r.outcome, SplitOutcome::kSplit);
    ASSERT_TRUE(finite(r.voxel));
    const SplitVoxel v = r.voxel;
    // The sliver's samples (z = 0.5) get label 1, the others 0.
    const Plane coded = decode_plane(encode_split_plane(v, p));
    const SplitVoxel c{v.front, v.back, coded};
    EXPECT_EQ(c.sharp_value(0.0f, 0.0f, -0.25f), 1);
    if (m == 0) {
      EXPECT_EQ(c.sharp_value(0.0f, 0.0f, 0.25f), 0);
    }
  }
}

TEST(SplitConstruction, SingleOutlierVoxelIsAbsorbedOrSplitFinitely) {
  for (int n : {2, 4}) {
    for (int m : {0, 1, 2}) {
      const SplitParams p = params(n, m);
      const int e = p.samples_per_edge();
      for (int pos = 0; pos < e * e * e; pos += 7) {
        std::vector<uint16_t> block(std::size_t(e) * e * e, 40);
        block[pos] = 250;
        const SplitResult l = construct_label_split(block, p);
        const SplitResult i = construct_intensity_split(block, p);
        ASSERT_TRUE(finite(l.voxel) && finite(i.voxel));
        // The majority label always survives somewhere: as front or as back.
        EXPECT_TRUE(l.voxel.front == 40 || l.voxel.back == 40);
        if (l.voxel.is_uniform()) {
          EXPECT_EQ(l.voxel.front, 40);
        }
        if (!i.voxel.is_uniform()) {
          EXPECT_EQ(i.voxel.front, 250);
          EXPECT_EQ(i.voxel.back, 40);
        }
      }
    }
  }
}

TEST(SplitConstruction, ExtremeValuesSplitCleanly) {
  const SplitParams p = params(2, 2);
  const std::pair<uint16_t, uint16_t> pairs[] = {
      {0, 255}, {0, 65535}, {65534, 65535}, {255, 65535}};
  for (const auto& pair : pairs) {
    const uint16_t lo = pair.first, hi = pair.second;  // captured below: no structured binding
    const auto block = make_block(p, [&](double, double y, double) { return y > 1 ? hi : lo; });
    const SplitResult l = construct_label_split(block, p);
    EXPECT_EQ(l.outcome, SplitOutcome::kSplit);
    EXPECT_EQ(l.voxel.front == hi ? l.voxel.back : l.voxel.front, lo);
    const SplitResult i = construct_intensity_split(block, p);
    if (hi - lo >= p.separation_threshold) {
      ASSERT_EQ(i.outcome, SplitOutcome::kSplit) << lo << " " << hi;
      EXPECT_EQ(i.voxel.front, hi);
      EXPECT_EQ(i.voxel.back, lo);
      EXPECT_NEAR(i.voxel.plane.ny, 1.0f, 1e-6f);
    } else {
      EXPECT_EQ(i.outcome, SplitOutcome::kInseparableValues);
    }
  }
}

TEST(SplitConstruction, SeparationThresholdDecidesUniformity) {
  SplitParams p = params(2, 2);
  const auto block =
      make_block(p, [](double x, double, double) -> uint16_t { return x > 1 ? 109 : 100; });
  p.separation_threshold = 10.0;
  EXPECT_EQ(construct_intensity_split(block, p).outcome, SplitOutcome::kInseparableValues);
  p.separation_threshold = 9.0;
  EXPECT_EQ(construct_intensity_split(block, p).outcome, SplitOutcome::kSplit);
}

TEST(SplitConstruction, LloydAndExactAgreeOnCleanData) {
  SplitParams lloyd = params(2, 2), exact = params(2, 2);
  exact.solver = TwoMeansSolver::kExact;
  const auto block = make_block(
      lloyd, [](double x, double y, double) -> uint16_t { return x + 0.3 * y > 1.2 ? 200 : 30; });
  const SplitResult a = construct_intensity_split(block, lloyd);
  const SplitResult b = construct_intensity_split(block, exact);
  EXPECT_EQ(a.voxel.front, b.voxel.front);
  EXPECT_EQ(a.voxel.back, b.voxel.back);
  EXPECT_EQ(encode_split_plane(a.voxel, lloyd), encode_split_plane(b.voxel, exact));
}

TEST(SplitConstruction, DeterministicAcrossRepeatedRuns) {
  const SplitParams p = params(4, 1);
  std::mt19937 rng(77);
  std::uniform_int_distribution<int> v(0, 255);
  const int count = p.sample_count();
  for (int t = 0; t < 200; ++t) {
    std::vector<uint16_t> block(count);
    for (auto& x : block) x = uint16_t(v(rng) < 128 ? 20 + v(rng) % 5 : 200 + v(rng) % 9);
    const SplitResult a = construct_intensity_split(block, p);
    const SplitResult b = construct_intensity_split(block, p);
    ASSERT_EQ(encode_split_plane(a.voxel, p), encode_split_plane(b.voxel, p));
    ASSERT_EQ(a.voxel.front, b.voxel.front);
    ASSERT_TRUE(finite(a.voxel));
  }
}

TEST(DominantValue, MajorityOfTheRegion) {
  const SplitVoxel v{5, 9, Plane{1, 0, 0, -0.25f}};  // F where q_x > 0.25: a quarter
  EXPECT_EQ(dominant_value(v), 9);
  const float lo[3] = {0.0f, -0.5f, -0.5f}, hi[3] = {0.5f, 0.5f, 0.5f};
  EXPECT_EQ(dominant_value(v, lo, hi), 9);  // half of this half is F: 3 of 3 x-samples? no: 1/3
  const float lo2[3] = {0.25f, -0.5f, -0.5f};
  EXPECT_EQ(dominant_value(v, lo2, hi), 5);
  EXPECT_EQ(dominant_value(SplitVoxel::uniform(65535)), 65535);
}

// The overlap per axis in world units (issue 15): spacing 1 : 1 : 5 leaves z none, 1 : 1 : 1.5
// one layer, unit spacing every layer; never more than the block holds.
TEST(SplitConstruction, WorldOverlapFollowsTheSpacing) {
  using A = std::array<int, 3>;
  EXPECT_EQ(world_overlap(2, {1.0, 1.0, 5.0}), (A{2, 2, 0}));
  EXPECT_EQ(world_overlap(2, {1.0, 1.0, 1.5}), (A{2, 2, 1}));
  EXPECT_EQ(world_overlap(2, {1.0, 1.0, 1.0}), (A{2, 2, 2}));
  EXPECT_EQ(world_overlap(2, {0.5, 2.0, 0.5}), (A{2, 1, 2}));
  EXPECT_EQ(world_overlap(1, {3.0, 3.0, 3.0}), (A{1, 1, 1}));
  EXPECT_EQ(world_overlap(0, {1.0, 1.0, 5.0}), (A{0, 0, 0}));
}

// An axis without overlap (axis_overlap 0) ignores the block's overlap layers along it: the
// split voxel is the same whatever they hold, for labels and intensities; along the other axes
// they still count. A thin plate along z (one layer of label 2 in the own samples, label 2 in
// the layers above and below too) is split between the own layers, not lost to the window.
TEST(SplitConstruction, AnAxisWithoutOverlapIgnoresItsOverlapLayers) {
  for (bool labels : {true, false}) {
    SplitParams p;
    p.block_width = 2;
    p.overlap = 2;
    p.axis_overlap = {2, 2, 0};
    const auto plate = [&](double x, double, double z) -> uint16_t {
      const uint16_t on = labels ? 2 : 200;
      if (z > 0.0 && z < 1.0) return x + 0.3 * z < 0.6 ? 0 : on;  // the own lower layer
      if (z > 1.0 && z < 2.0) return 0;                           // the own upper layer
      return on;  // overlap layers along z: the plate's material on both sides
    };
    const auto other = [&](double x, double y, double z) -> uint16_t {
      return (z > 0.0 && z < 2.0) ? plate(x, y, z) : 0;
    };
    auto construct = [&](const std::vector<uint16_t>& b) {
      return labels ? construct_label_split(b, p) : construct_intensity_split(b, p);
    };
    const SplitResult a = construct(make_block(p, plate));
    const SplitResult b = construct(make_block(p, other));
    ASSERT_EQ(a.outcome, SplitOutcome::kSplit) << (labels ? "labels" : "intensities");
    EXPECT_EQ(a.voxel.front, b.voxel.front);
    EXPECT_EQ(a.voxel.back, b.voxel.back);
    EXPECT_EQ(a.voxel.plane.nx, b.voxel.plane.nx);
    EXPECT_EQ(a.voxel.plane.ny, b.voxel.plane.ny);
    EXPECT_EQ(a.voxel.plane.nz, b.voxel.plane.nz);
    EXPECT_EQ(a.voxel.plane.d, b.voxel.plane.d);
    // Both own layers keep their material: the plane parts z = 0.5 from z = 1.5.
    const auto side = [&](double x, double y, double z) {
      const Plane& pl = a.voxel.plane;
      return pl.nx * (x / 2 - 0.5) + pl.ny * (y / 2 - 0.5) + pl.nz * (z / 2 - 0.5) + pl.d > 0;
    };
    EXPECT_NE(side(1.5, 1.0, 0.5), side(1.5, 1.0, 1.5)) << (labels ? "labels" : "intensities");
    // The same block with the z overlap counted: its layers make a difference.
    SplitParams all = p;
    all.axis_overlap = {2, 2, 2};
    const SplitResult c = labels ? construct_label_split(make_block(all, plate), all)
                                 : construct_intensity_split(make_block(all, plate), all);
    EXPECT_FALSE(c.voxel.front == a.voxel.front && c.voxel.back == a.voxel.back &&
                 c.voxel.plane.nz == a.voxel.plane.nz && c.voxel.plane.d == a.voxel.plane.d)
        << (labels ? "labels" : "intensities");
  }
}

}  // namespace
}  // namespace svx
