// Exact signed distances and inside tests of every shape at hand-computed points. Surface
// points are INSIDE (shapes are closed) and have distance exactly 0 where the arithmetic is
// exact.

#include "synth/shape.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace svx::synth {
namespace {

TEST(Sphere, DistanceAndInside) {
  const Shape s = Sphere{{10, 10, 10}, 5};
  EXPECT_DOUBLE_EQ(signed_distance(s, {10, 10, 10}), -5.0);
  EXPECT_DOUBLE_EQ(signed_distance(s, {18, 10, 10}), 3.0);
  EXPECT_DOUBLE_EQ(signed_distance(s, {13, 14, 10}), 0.0);  // 3-4-5: on the surface
  EXPECT_TRUE(contains(s, {13, 14, 10}));
  EXPECT_TRUE(contains(s, {10, 10, 15}));
  EXPECT_FALSE(contains(s, {10, 10, 15.000001}));
  EXPECT_TRUE(contains(s, {10, 10, 10}));
  EXPECT_EQ(bounds(s), (Aabb{{5, 5, 5}, {15, 15, 15}}));
}

TEST(Box, DistanceInsideAndCorners) {
  const Shape b = Box{{0, 0, 0}, {4, 2, 6}};
  EXPECT_DOUBLE_EQ(signed_distance(b, {2, 1, 3}), -1.0);    // nearest face is y
  EXPECT_DOUBLE_EQ(signed_distance(b, {7, 1, 3}), 3.0);     // face
  EXPECT_DOUBLE_EQ(signed_distance(b, {7, 6, 3}), 5.0);     // edge: (3, 4) -> 5
  EXPECT_DOUBLE_EQ(signed_distance(b, {-1, -2, -2}), 3.0);  // corner: (1, 2, 2) -> 3
  EXPECT_DOUBLE_EQ(signed_distance(b, {4, 1, 3}), 0.0);
  EXPECT_TRUE(contains(b, {4, 2, 6}));  // corner belongs to the box
  EXPECT_TRUE(contains(b, {0, 0, 0}));
  EXPECT_FALSE(contains(b, {4.0000001, 1, 1}));
  EXPECT_EQ(bounds(b), (Aabb{{0, 0, 0}, {4, 2, 6}}));
}

TEST(Slab, DistanceAndInside) {
  const double r = 1.0 / std::sqrt(2.0);
  const Shape s = Slab{{r, r, 0}, 0.0, 2.0};  // |x + y| / sqrt 2 <= 1
  EXPECT_NEAR(signed_distance(s, {0, 0, 5}), -1.0, 1e-15);
  EXPECT_NEAR(signed_distance(s, {3, 3, 0}), 3.0 * std::sqrt(2.0) - 1.0, 1e-12);
  EXPECT_NEAR(signed_distance(s, {-3, -3, 0}), 3.0 * std::sqrt(2.0) - 1.0, 1e-12);
  EXPECT_TRUE(contains(s, {100, -100, 7}));
  EXPECT_FALSE(contains(s, {1, 1, 0}));

  // Axis-aligned: exact arithmetic, the faces z = 2 and z = 4 are inside.
  const Shape z = Slab{{0, 0, 1}, 3.0, 2.0};
  EXPECT_DOUBLE_EQ(signed_distance(z, {9, 9, 4}), 0.0);
  EXPECT_TRUE(contains(z, {9, 9, 4}));
  EXPECT_TRUE(contains(z, {9, 9, 2}));
  EXPECT_FALSE(contains(z, {9, 9, 4.5}));
  const Aabb b = bounds(z);
  EXPECT_EQ(b.min.z, 2.0);
  EXPECT_EQ(b.max.z, 4.0);
  EXPECT_TRUE(std::isinf(b.min.x) && std::isinf(b.max.y));
  EXPECT_TRUE(std::isinf(bounds(s).max.x));  // oblique: unbounded
}

TEST(Torus, DistanceAndInside) {
  const Shape t = Torus{{0, 0, 0}, {0, 0, 1}, 10.0, 2.0};
  EXPECT_DOUBLE_EQ(signed_distance(t, {10, 0, 0}), -2.0);  // tube centre
  EXPECT_DOUBLE_EQ(signed_distance(t, {0, 0, 0}), 8.0);    // hole centre
  EXPECT_DOUBLE_EQ(signed_distance(t, {0, 15, 0}), 3.0);
  EXPECT_DOUBLE_EQ(signed_distance(t, {13, 0, 4}), 3.0);  // (3, 4) from the tube circle
  EXPECT_DOUBLE_EQ(signed_distance(t, {0, 12, 0}), 0.0);
  EXPECT_TRUE(contains(t, {0, 12, 0}));  // outer equator
  EXPECT_TRUE(contains(t, {8, 0, 0}));   // inner equator
  EXPECT_TRUE(contains(t, {10, 0, 2}));  // top
  EXPECT_FALSE(contains(t, {10, 0, 2.0001}));
  EXPECT_FALSE(contains(t, {0, 0, 0}));
  EXPECT_FALSE(contains(t, {7.9999, 0, 0}));
  EXPECT_EQ(bounds(t), (Aabb{{-12, -12, -2}, {12, 12, 2}}));

  // Tilted axis: the tube centre circle is in the plane x = 5.
  const Shape x = Torus{{5, 0, 0}, {1, 0, 0}, 4.0, 1.0};
  EXPECT_DOUBLE_EQ(signed_distance(x, {5, 4, 0}), -1.0);
  EXPECT_DOUBLE_EQ(signed_distance(x, {6, 0, 4}), 0.0);
  EXPECT_TRUE(contains(x, {6, 0, 4}));
  EXPECT_EQ(bounds(x), (Aabb{{4, -5, -5}, {6, 5, 5}}));
}

TEST(Shell, DistanceAndInside) {
  const Shape s = Shell{{0, 0, 0}, 10.0, 1.0};  // 9.5 <= |p| <= 10.5
  EXPECT_DOUBLE_EQ(signed_distance(s, {10, 0, 0}), -0.5);
  EXPECT_DOUBLE_EQ(signed_distance(s, {0, 0, 0}), 9.5);
  EXPECT_DOUBLE_EQ(signed_distance(s, {0, 12, 0}), 1.5);
  EXPECT_DOUBLE_EQ(signed_distance(s, {0, 0, 10.5}), 0.0);
  EXPECT_TRUE(contains(s, {0, 0, 10.5}));  // outer surface
  EXPECT_TRUE(contains(s, {9.5, 0, 0}));   // inner surface
  EXPECT_FALSE(contains(s, {9.49, 0, 0}));
  EXPECT_FALSE(contains(s, {0, 0, 0}));
  EXPECT_EQ(bounds(s), (Aabb{{-10.5, -10.5, -10.5}, {10.5, 10.5, 10.5}}));
}

TEST(ShapeCheck, RejectsBadParameters) {
  EXPECT_EQ(check_shape(Sphere{{0, 0, 0}, 0.0})->key, "radius");
  EXPECT_EQ(check_shape(Sphere{{0, NAN, 0}, 1.0})->key, "center");
  EXPECT_EQ(check_shape(Box{{0, 0, 0}, {1, -1, 1}})->key, "max");
  EXPECT_EQ(check_shape(Slab{{0, 0, 2}, 0, 1})->key, "normal");
  EXPECT_EQ(check_shape(Slab{{0, 0, 1}, 0, 0})->key, "thickness");
  EXPECT_EQ(check_shape(Torus{{0, 0, 0}, {0, 0, 1}, 1.0, 2.0})->key, "minor_radius");
  EXPECT_EQ(check_shape(Shell{{0, 0, 0}, 1.0, 3.0})->key, "thickness");
  EXPECT_FALSE(check_shape(Torus{{0, 0, 0}, {0, 0, 1}, 2.0, 2.0}));  // horn torus is fine
  EXPECT_FALSE(check_shape(Shell{{0, 0, 0}, 0.5, 1.0}));
  EXPECT_NE(check_shape(Sphere{{0, 0, 0}, -1.0})->message.find("positive"), std::string::npos);
}

// x_extent must be conservative: every point with signed distance <= margin on the line lies
// in the range. Checked on random lines through random shapes.
TEST(XExtent, IsConservative) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-20.0, 20.0);
  const Shape shapes[] = {
      Sphere{{1, 2, 3}, 7.5},
      Box{{-5, -3, -8}, {4, 6, 2}},
      Slab{normalized({1, 2, -3}), 1.5, 2.0},
      Slab{{0, 0, 1}, 2.0, 1.0},
      Torus{{0, 1, -1}, normalized({1, -1, 2}), 8.0, 2.5},
      Shell{{-2, 0, 1}, 9.0, 1.0},
  };
  for (const Shape& s : shapes) {
    for (double margin : {0.0, 1.5}) {
      int inside = 0;
      for (int line = 0; line < 400; ++line) {
        const double y = u(rng), z = u(rng);
        const auto extent = x_extent(s, y, z, margin);
        for (double x = -30.0; x <= 30.0; x += 0.25) {
          if (signed_distance(s, {x, y, z}) > margin && !contains(s, {x, y, z})) continue;
          ++inside;
          ASSERT_TRUE(extent) << shape_type_name(s) << " y=" << y << " z=" << z << " x=" << x;
          ASSERT_GE(x, extent->lo) << shape_type_name(s);
          ASSERT_LE(x, extent->hi) << shape_type_name(s);
        }
      }
      EXPECT_GT(inside, 0) << shape_type_name(s);
    }
  }
}

}  // namespace
}  // namespace svx::synth
