// The 4-byte plane code: error bounds stated in core/plane_codec.h, exact axis-aligned planes,
// the classification guarantee, and codes that stay valid for every direction.

#include "core/plane_codec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

namespace svx {
namespace {

constexpr double kPi = 3.14159265358979323846;

Plane random_plane(std::mt19937& rng, float max_offset) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  std::uniform_real_distribution<float> u(-max_offset, max_offset);
  float x = g(rng), y = g(rng), z = g(rng);
  const float len = std::sqrt(x * x + y * y + z * z);
  return {x / len, y / len, z / len, u(rng)};
}

double angle_between(const Plane& a, const Plane& b) {
  const double dot = double(a.nx) * b.nx + double(a.ny) * b.ny + double(a.nz) * b.nz;
  return std::acos(std::clamp(dot, -1.0, 1.0));
}

TEST(PlaneCodec, NormalAndOffsetErrorWithinStatedBound) {
  std::mt19937 rng(12345);
  double worst_angle = 0.0, worst_offset = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const Plane p = random_plane(rng, kMaxPlaneOffset);
    const Plane q = decode_plane(encode_plane(p));
    worst_angle = std::max(worst_angle, angle_between(p, q));
    worst_offset = std::max(worst_offset, double(std::fabs(p.d - q.d)));
    ASSERT_TRUE(std::isfinite(q.nx) && std::isfinite(q.ny) && std::isfinite(q.nz));
    ASSERT_NEAR(q.nx * q.nx + q.ny * q.ny + q.nz * q.nz, 1.0f, 1e-5f);
  }
  RecordProperty("worst_normal_error_degrees", std::to_string(worst_angle * 180.0 / kPi));
  RecordProperty("worst_offset_error", std::to_string(worst_offset));
  EXPECT_LE(worst_angle, kNormalErrorBoundRadians);
  EXPECT_LE(worst_offset, 0.5 * kOffsetStep + 1e-6);
}

TEST(PlaneCodec, AxisAlignedPlanesAreExact) {
  const float axes[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const auto& a : axes) {
    const Plane q = decode_plane(encode_plane({a[0], a[1], a[2], 0.0f}));
    EXPECT_EQ(q.nx, a[0]);
    EXPECT_EQ(q.ny, a[1]);
    EXPECT_EQ(q.nz, a[2]);
    EXPECT_EQ(q.d, 0.0f);
  }
}

TEST(PlaneCodec, OffsetsBeyondTheBlockAreClampedWithoutChangingClassification) {
  const Plane far{0.0f, 0.0f, 1.0f, 5.0f};  // the whole block is on the F side
  const Plane q = decode_plane(encode_plane(far));
  EXPECT_FLOAT_EQ(q.d, kMaxPlaneOffset);
  EXPECT_GT(q.signed_distance(-0.5f, -0.5f, -0.5f), 0.0f);
}

TEST(PlaneCodec, PointsFartherThanTheBoundAreClassifiedAsExact) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (int i = 0; i < 20000; ++i) {
    const Plane p = random_plane(rng, 0.6f);
    const Plane q = decode_plane(encode_plane(p));
    for (int k = 0; k < 16; ++k) {
      const float x = u(rng), y = u(rng), z = u(rng);
      const float exact = p.signed_distance(x, y, z);
      if (std::fabs(exact) <= kClassificationBound) continue;
      ASSERT_EQ(exact > 0.0f, q.signed_distance(x, y, z) > 0.0f);
    }
  }
}

TEST(PlaneCodec, PreservingEncoderKeepsTheSamplesOnTheirSides) {
  // Sample centres of a 2³ and a 4³ split voxel; planes placed right next to samples are the
  // hard case for plain rounding.
  for (int n : {2, 4}) {
    std::vector<float> qs;
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          qs.push_back((float(x) + 0.5f) / float(n) - 0.5f);
          qs.push_back((float(y) + 0.5f) / float(n) - 0.5f);
          qs.push_back((float(z) + 0.5f) / float(n) - 0.5f);
        }
    const int count = n * n * n;
    std::mt19937 rng(99 + n);
    std::uniform_int_distribution<int> pick(0, count - 1);
    std::uniform_real_distribution<float> eps(-2e-3f, 2e-3f);
    int flipped_plain = 0, flipped_kept = 0;
    for (int i = 0; i < 20000; ++i) {
      Plane p = random_plane(rng, 0.5f);
      const float* s = &qs[3 * pick(rng)];
      p.d = -(p.nx * s[0] + p.ny * s[1] + p.nz * s[2]) + eps(rng);  // through a sample
      const Plane plain = decode_plane(encode_plane(p));
      const Plane kept = decode_plane(encode_plane_preserving(p, qs.data(), count));
      for (int k = 0; k < count; ++k) {
        const float* c = &qs[3 * k];
        const float exact_distance = p.signed_distance(c[0], c[1], c[2]);
        const bool exact = exact_distance > 0.0f;
        flipped_plain += exact != (plain.signed_distance(c[0], c[1], c[2]) > 0.0f);
        if (exact != (kept.signed_distance(c[0], c[1], c[2]) > 0.0f)) {
          ++flipped_kept;
          // A flip the search cannot repair is one no code can: two samples on opposite sides
          // closer (along n) than the code resolution. It is always within the bound.
          ASSERT_LE(std::fabs(exact_distance), kClassificationBound) << "N=" << n << " plane " << i;
        }
      }
    }
    RecordProperty("plain_rounding_flips_N" + std::to_string(n), flipped_plain);
    RecordProperty("preserving_flips_N" + std::to_string(n), flipped_kept);
    std::printf(
        "N=%d: %d planes within 2e-3 of a sample: plain rounding flips %d samples, "
        "preserving encoder %d\n",
        n, 20000, flipped_plain, flipped_kept);
    EXPECT_LE(flipped_kept * 50, flipped_plain);
    EXPECT_GT(flipped_plain, 0) << "the adversarial planes should defeat plain rounding";
  }
}

TEST(PlaneCodec, DecodesEveryCodeToAFiniteUnitNormal) {
  for (uint32_t u = 0; u < 1023; u += 7) {
    for (uint32_t v = 0; v < 1023; v += 5) {
      const Plane q = decode_plane(pack_plane_code(u, v, 2047));
      ASSERT_TRUE(std::isfinite(q.nx + q.ny + q.nz + q.d));
      ASSERT_NEAR(q.nx * q.nx + q.ny * q.ny + q.nz * q.nz, 1.0f, 1e-5f);
    }
  }
}

}  // namespace
}  // namespace svx
