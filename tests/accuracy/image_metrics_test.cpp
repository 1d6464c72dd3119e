// The accuracy study's image metrics (accuracy/image_metrics.h) against brute-force
// computations on small images.

#include "accuracy/image_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace svx::accuracy {
namespace {

using render::Rgba;

std::vector<Rgba> disc(int w, int h, double cx, double cy, double r) {
  std::vector<Rgba> img(std::size_t(w) * std::size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::hypot(x + 0.5 - cx, y + 0.5 - cy) < r) img[std::size_t(y * w + x)] = {1, 1, 1, 1};
  return img;
}

TEST(ImageMetrics, DistanceTransformEqualsBruteForce) {
  const int w = 23, h = 17;
  std::mt19937 rng(3);
  std::vector<uint8_t> seeds(std::size_t(w * h));
  for (auto& s : seeds) s = (rng() % 13) == 0;
  const std::vector<float> d2 = squared_distance_transform(seeds, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double best = std::numeric_limits<double>::infinity();
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u)
          if (seeds[std::size_t(v * w + u)])
            best = std::min(best, double((x - u) * (x - u) + (y - v) * (y - v)));
      EXPECT_FLOAT_EQ(d2[std::size_t(y * w + x)], float(best)) << x << "," << y;
    }
}

TEST(ImageMetrics, IdenticalImagesHaveNoError) {
  const auto a = disc(40, 30, 20, 15, 9);
  const ImageError e = compare_images(a, a, 40, 30);
  EXPECT_EQ(e.rmse, 0.0);
  EXPECT_EQ(e.psnr, 999.0);
  EXPECT_EQ(e.silhouette_mean, 0.0);
  EXPECT_EQ(e.silhouette_xor, 0u);
}

TEST(ImageMetrics, ConcentricDiscsAreTheirRadiusDifferenceApart) {
  const int w = 64, h = 64;
  const auto a = disc(w, h, 32, 32, 12), b = disc(w, h, 32, 32, 15);
  const ImageError e = compare_images(a, b, w, h);
  // Boundary pixels of concentric discs are ≈ 3 pixels apart (pixel-centre sampling: ±1).
  EXPECT_GT(e.silhouette_mean, 2.0);
  EXPECT_LT(e.silhouette_mean, 4.0);
  uint64_t xor_count = 0;
  for (std::size_t i = 0; i < a.size(); ++i) xor_count += (a[i].a > 0.5f) != (b[i].a > 0.5f);
  EXPECT_EQ(e.silhouette_xor, xor_count);
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += 4.0 * (a[i].a - b[i].a) * (a[i].a - b[i].a);
  EXPECT_NEAR(e.rmse, std::sqrt(sum / double(4 * a.size())), 1e-12);
}

TEST(ImageMetrics, OneEmptyMaskCostsTheDiagonal) {
  const auto a = disc(30, 40, 15, 20, 8);
  const ImageError e = compare_images(std::vector<Rgba>(a.size()), a, 30, 40);
  EXPECT_DOUBLE_EQ(e.silhouette_mean, 50.0);
}

TEST(ImageMetrics, BleedingCountsGuardChannelPixels) {
  std::vector<Rgba> img(10);
  img[2].g = 0.5f;
  img[7].g = 1e-5f;  // below the epsilon
  img[9].g = 0.01f;
  EXPECT_EQ(bleeding_pixels(img, 1), 2u);
  EXPECT_EQ(bleeding_pixels(img, 0), 0u);
}

TEST(ImageMetrics, PercentileAndDistribution) {
  EXPECT_EQ(percentile({}, 0.5), 0.0);
  EXPECT_EQ(percentile({5, 1, 3, 2, 4}, 0.0), 1.0);
  EXPECT_EQ(percentile({5, 1, 3, 2, 4}, 1.0), 5.0);
  EXPECT_EQ(percentile({5, 1, 3, 2, 4}, 0.5), 3.0);
  const Distribution d = distribution({3, 4});
  EXPECT_DOUBLE_EQ(d.mean, 3.5);
  EXPECT_DOUBLE_EQ(d.rms, std::sqrt(12.5));
  EXPECT_DOUBLE_EQ(d.max, 4.0);
}

TEST(ImageMetrics, CompareToReferenceCountsBadPixels) {
  std::vector<Rgba> got(4);
  std::vector<ReferencePixel> want(4);
  want[1].r = 0.5;   // off by 0.5: bad
  want[2].a = 0.05;  // off by 0.05: not bad
  const ReferenceError e = compare_to_reference(got, want);
  EXPECT_DOUBLE_EQ(e.max_abs, 0.5);
  EXPECT_DOUBLE_EQ(e.bad_fraction, 0.25);
  EXPECT_NEAR(e.rmse, std::sqrt((0.25 + 0.0025) / 16.0), 1e-12);
}

}  // namespace
}  // namespace svx::accuracy
