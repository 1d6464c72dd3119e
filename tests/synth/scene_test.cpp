// Composition rules of Scene: painter's order, point sampling at voxel centres, the smooth
// coverage ramp and the counter-based noise.

#include "synth/scene.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "synth/noise.h"

namespace svx::synth {
namespace {

Scene label_scene(Index3 dims) {
  Scene s;
  s.dims = dims;
  s.kind = ValueKind::kLabel;
  return s;
}

TEST(Scene, PaintersOrderNested) {
  Scene s = label_scene({32, 32, 32});
  s.shapes.push_back({Sphere{{16, 16, 16}, 12}, 1});
  s.shapes.push_back({Sphere{{16, 16, 16}, 6}, 2});
  EXPECT_EQ(s.shape_index_at({16, 16, 16}), 1);
  EXPECT_EQ(s.shape_index_at({16, 16, 26}), 0);
  EXPECT_EQ(s.shape_index_at({16, 16, 29}), -1);
  EXPECT_EQ(s.value_at(16, 16, 16), 2.0);
  EXPECT_EQ(s.value_at(16, 16, 26), 1.0);
  EXPECT_EQ(s.value_at(1, 1, 1), 0.0);

  // Reversed order: the big sphere paints over the small one, which disappears.
  std::swap(s.shapes[0], s.shapes[1]);
  EXPECT_EQ(s.value_at(16, 16, 16), 1.0);
  EXPECT_EQ(s.shape_index_at({16, 16, 16}), 1);
}

TEST(Scene, PaintersOrderIntersecting) {
  Scene s = label_scene({16, 16, 16});
  s.shapes.push_back({Box{{0, 0, 0}, {8, 8, 8}}, 3});
  s.shapes.push_back({Box{{4, 4, 4}, {12, 12, 12}}, 5});
  EXPECT_EQ(s.value_at(2, 2, 2), 3.0);     // first only
  EXPECT_EQ(s.value_at(6, 6, 6), 5.0);     // both: the later wins
  EXPECT_EQ(s.value_at(10, 10, 10), 5.0);  // second only
  EXPECT_EQ(s.value_at(2, 10, 2), 0.0);    // neither
  EXPECT_EQ(s.value_at(8, 8, 8), 5.0);     // shared corner: closed, the later wins
}

// A 4x3x2 volume computed by hand. Voxel centres are at i+0.5, so the box [1, 2.5]^x covers
// the centres x = 1.5 and 2.5 (the latter exactly on its face, hence inside).
TEST(Scene, LabelVoxelsByHand) {
  Scene s = label_scene({4, 3, 2});
  s.background = 7;
  s.shapes.push_back({Box{{1.0, 0.0, 0.0}, {2.5, 3.0, 1.0}}, 1});  // x in {1,2}, all y, z = 0
  s.shapes.push_back({Sphere{{3.5, 1.5, 1.5}, 1.0}, 2});  // (3,1,1) and its face neighbours
  const uint16_t expected[2][3][4] = {
      {{7, 1, 1, 7}, {7, 1, 1, 2}, {7, 1, 1, 7}},  // (3,1,0) is at distance 1: on the sphere
      {{7, 7, 7, 2}, {7, 7, 2, 2}, {7, 7, 7, 2}},
  };
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(s.voxel(i, j, k), expected[k][j][i]) << i << "," << j << "," << k;
      }
    }
  }
}

// A one-voxel shell of radius r about a voxel centre marks, on every axis line through the
// centre, exactly the voxels at distance r on both sides.
TEST(Scene, OneVoxelShellHitsEveryAxis) {
  Scene s = label_scene({41, 41, 41});
  s.shapes.push_back({Shell{{20.5, 20.5, 20.5}, 15.0}, 9});
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<int64_t> hits;
    for (int64_t t = 0; t < 41; ++t) {
      int64_t idx[3] = {20, 20, 20};
      idx[axis] = t;
      if (s.voxel(idx[0], idx[1], idx[2]) == 9) hits.push_back(t);
    }
    EXPECT_EQ(hits, (std::vector<int64_t>{5, 35})) << "axis " << axis;
  }
}

TEST(Scene, SmoothCoverageRamp) {
  Scene s;
  s.dims = {64, 8, 8};
  s.kind = ValueKind::kIntensity;
  s.background = 0;
  s.smooth_width = 2.0;
  s.shapes.push_back({Slab{{1, 0, 0}, 0.0, 60.0}, 200});  // inside for x <= 30
  EXPECT_DOUBLE_EQ(s.value_at(30, 4, 4), 100.0);          // on the surface: half
  EXPECT_DOUBLE_EQ(s.value_at(28, 4, 4), 200.0);          // sd = -w: coverage 1
  EXPECT_DOUBLE_EQ(s.value_at(29, 4, 4), 150.0);          // sd = -1: coverage 0.75
  EXPECT_DOUBLE_EQ(s.value_at(31, 4, 4), 50.0);
  EXPECT_DOUBLE_EQ(s.value_at(32, 4, 4), 0.0);
  EXPECT_EQ(s.voxel(29, 4, 4), 125);  // x = 29.5: coverage 0.625 -> 125
  // Sharp intensity: the label rule.
  s.smooth_width = 0.0;
  EXPECT_EQ(s.value_at(30, 4, 4), 200.0);
  EXPECT_EQ(s.value_at(30.01, 4, 4), 0.0);
}

TEST(Scene, NoiseIsDeterministicAndGaussian) {
  EXPECT_EQ(gaussian_noise(3, 1, 2, 3), gaussian_noise(3, 1, 2, 3));
  EXPECT_NE(gaussian_noise(3, 1, 2, 3), gaussian_noise(4, 1, 2, 3));
  EXPECT_NE(gaussian_noise(3, 1, 2, 3), gaussian_noise(3, 2, 1, 3));
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double g = gaussian_noise(11, i % 97, i / 97, 5);
    sum += g;
    sum2 += g * g;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);

  Scene s;
  s.dims = {8, 8, 8};
  s.kind = ValueKind::kIntensity;
  s.background = 100;
  s.noise_sigma = 10;
  s.seed = 5;
  const uint16_t v = s.voxel(1, 2, 3);
  EXPECT_EQ(v, quantize(100.0 + 10.0 * gaussian_noise(5, 1, 2, 3), 255));
  EXPECT_EQ(s.voxel(1, 2, 3), v);
}

TEST(Scene, QuantizeRoundsHalfUpAndClamps) {
  EXPECT_EQ(quantize(-3.0, 255), 0);
  EXPECT_EQ(quantize(0.49, 255), 0);
  EXPECT_EQ(quantize(0.5, 255), 1);
  EXPECT_EQ(quantize(254.5, 255), 255);
  EXPECT_EQ(quantize(1e9, 255), 255);
  EXPECT_EQ(quantize(70000.0, 65535), 65535);
  EXPECT_EQ(quantize(NAN, 255), 0);
}

TEST(Scene, CheckRejectsOutOfRangeValues) {
  Scene s = label_scene({4, 4, 4});
  s.shapes.push_back({Sphere{{2, 2, 2}, 1}, 256});
  auto p = s.check();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->shape, 0);
  EXPECT_EQ(p->key, "value");
  s.type = VoxelType::kU16;
  EXPECT_FALSE(s.check());
  s.shapes[0].value = 65536;
  EXPECT_TRUE(s.check());
  s.shapes[0].value = 1.5;  // labels are integers
  EXPECT_TRUE(s.check());
  s.shapes[0].value = 1;
  s.background = -1;
  EXPECT_EQ(s.check()->key, "background");
  s.background = 0;
  s.noise_sigma = 1;  // label data: no noise
  EXPECT_EQ(s.check()->key, "noise_sigma");
  s.noise_sigma = 0;
  s.dims = {0, 4, 4};
  EXPECT_EQ(s.check()->key, "dims");
  EXPECT_THROW(s.validate("test"), InputError);
}

}  // namespace
}  // namespace svx::synth
