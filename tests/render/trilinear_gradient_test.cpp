// The trilinear march's gradient (render/ray_caster.h): the interpolant's own derivative from
// the sample's eight cells, and the footprint rule that picks it over the central difference.

#include <gtest/gtest.h>

#include <random>

#include "render/camera.h"
#include "render/ray_caster.h"

namespace svx::render {
namespace {

// The trilinear interpolant in double, written independently of TrilinearCell.
double trilinear(const float (&c)[8], double fx, double fy, double fz) {
  double v = 0.0;
  for (int i = 0; i < 8; ++i) {
    const double wx = (i & 1) ? fx : 1.0 - fx;
    const double wy = (i & 2) ? fy : 1.0 - fy;
    const double wz = (i & 4) ? fz : 1.0 - fz;
    v += wx * wy * wz * double(c[i]);
  }
  return v;
}

TEST(TrilinearCell, GradientIsTheInterpolantsDerivative) {
  std::mt19937 rng{7};
  std::uniform_real_distribution<float> value(0.0f, 65535.0f), weight(0.0f, 1.0f);
  for (int trial = 0; trial < 2000; ++trial) {
    TrilinearCell cell{};
    for (float& c : cell.c) c = trial % 3 == 0 ? float(int(value(rng))) : value(rng);
    cell.fx = weight(rng);
    cell.fy = weight(rng);
    cell.fz = weight(rng);
    EXPECT_NEAR(cell.value(), trilinear(cell.c, cell.fx, cell.fy, cell.fz), 0.02);
    // The interpolant is linear along each axis: the derivative is the difference across the cell.
    const Float3 g = cell.gradient();
    const double dx =
        trilinear(cell.c, 1.0, cell.fy, cell.fz) - trilinear(cell.c, 0.0, cell.fy, cell.fz);
    const double dy =
        trilinear(cell.c, cell.fx, 1.0, cell.fz) - trilinear(cell.c, cell.fx, 0.0, cell.fz);
    const double dz =
        trilinear(cell.c, cell.fx, cell.fy, 1.0) - trilinear(cell.c, cell.fx, cell.fy, 0.0);
    ASSERT_NEAR(g.x, dx, 0.05) << "trial " << trial;
    ASSERT_NEAR(g.y, dy, 0.05) << "trial " << trial;
    ASSERT_NEAR(g.z, dz, 0.05) << "trial " << trial;
  }
}

TEST(TrilinearCell, ALinearFieldHasItsSlopeEverywhere) {
  // v = 3x − 5y + 7z + 100 at the corners: the same gradient at every weight, as the central
  // difference of the field also gives inside a brick.
  TrilinearCell cell{};
  for (int i = 0; i < 8; ++i)
    cell.c[i] = float(3 * (i & 1) - 5 * ((i >> 1) & 1) + 7 * ((i >> 2) & 1) + 100);
  for (float f : {0.0f, 0.25f, 0.5f, 0.999f}) {
    cell.fx = f;
    cell.fy = 1.0f - f;
    cell.fz = 0.5f * f;
    const Float3 g = cell.gradient();
    EXPECT_FLOAT_EQ(g.x, 3.0f);
    EXPECT_FLOAT_EQ(g.y, -5.0f);
    EXPECT_FLOAT_EQ(g.z, 7.0f);
  }
}

TEST(TrilinearGradient, FollowsThePixelFootprint) {
  const CameraView cam =
      make_camera({0.0f, 0.0f, -100.0f}, {0.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, 30.0f, 512, 512);
  const Float3 centre = cam.forward;  // the ray through the image centre
  const float cell = 1.0f;
  // A cell at depth z covers cell · focal_px / z pixels.
  const float two_pixels = cell * cam.focal_px / kSmoothGradientPixels;
  EXPECT_TRUE(smooth_gradient(cam, centre, 0.5f * two_pixels, cell));   // 4 pixels: smooth
  EXPECT_FALSE(smooth_gradient(cam, centre, 2.0f * two_pixels, cell));  // 1 pixel: its own
  EXPECT_TRUE(smooth_gradient(cam, centre, 0.0f, cell));                // at the eye
  // Off-centre rays reach the same depth at a larger t.
  const Float3 corner = cam.ray(0, 0).dir;
  const float t = 1.01f * two_pixels / dot(corner, cam.forward);
  EXPECT_FALSE(smooth_gradient(cam, corner, t, cell));
  EXPECT_TRUE(smooth_gradient(cam, corner, 0.98f * two_pixels / dot(corner, cam.forward), cell));
}

}  // namespace
}  // namespace svx::render
