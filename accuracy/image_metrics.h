#pragma once
// Image error of a rendered frame against a reference frame (docs/ACCURACY.md §"Metrics").
//
//  * rmse: over the four premultiplied RGBA channels of every pixel; psnr = 10·log10(1 / mse)
//    (peak 1; +inf for identical images, reported as 999).
//  * silhouette: each image's mask is alpha > alpha_threshold; its boundary pixels are mask
//    pixels with a 4-neighbour outside the mask (the image border counts as outside). Every
//    boundary pixel of one image takes its Euclidean distance (pixels, exact distance
//    transform) to the nearest boundary pixel of the other; mean, 95th percentile and maximum
//    of the pooled distances of both directions (the symmetric boundary distance). 0 when both
//    masks are empty; the image diagonal when only one is.
//  * bleeding: pixels whose guard channel (the colour channel the transfer function gives only
//    to values that occur nowhere in the volume) exceeds guard_epsilon: a value was invented.

#include <cstdint>
#include <vector>

#include "accuracy/analytic_render.h"
#include "render/vec_math.h"

namespace svx::accuracy {

struct ImageError {
  double rmse = 0.0;
  double psnr = 0.0;
  double max_abs = 0.0;
  double silhouette_mean = 0.0;  // pixels
  double silhouette_p95 = 0.0;
  double silhouette_max = 0.0;
  uint64_t silhouette_xor = 0;  // pixels inside exactly one of the two masks
};

// A frame against the exact reference (accuracy/analytic_render.h), in double precision.
struct ReferenceError {
  double rmse = 0;          // over all RGBA channels of all pixels
  double max_abs = 0;       // largest channel difference
  double bad_fraction = 0;  // pixels with some channel off by more than 0.1
};
ReferenceError compare_to_reference(const std::vector<render::Rgba>& got,
                                    const std::vector<ReferencePixel>& want);

struct ImageErrorOptions {
  float alpha_threshold = 0.5f;
};

ImageError compare_images(const std::vector<render::Rgba>& got,
                          const std::vector<render::Rgba>& want, int width, int height,
                          const ImageErrorOptions& options = {});

// Squared Euclidean distance (pixels²) from every pixel to the nearest pixel with
// `seeds[i] != 0`; +inf (as a large float) when there is none. Exact (separable lower envelope
// of parabolas, two passes).
std::vector<float> squared_distance_transform(const std::vector<uint8_t>& seeds, int width,
                                              int height);

// Boundary pixels (see above) of the mask alpha > threshold.
std::vector<uint8_t> silhouette_boundary(const std::vector<render::Rgba>& image, int width,
                                         int height, float alpha_threshold);

// channel: 0 = r, 1 = g, 2 = b.
uint64_t bleeding_pixels(const std::vector<render::Rgba>& image, int channel,
                         float guard_epsilon = 1e-4f);

// Value at fraction q ∈ [0, 1] of the sorted values (nearest rank); 0 for none.
double percentile(std::vector<double> values, double q);

// Mean, root mean square, 95th percentile and maximum of a sample (all 0 when empty).
struct Distribution {
  double mean = 0.0, rms = 0.0, p95 = 0.0, max = 0.0;
};
Distribution distribution(const std::vector<double>& values);

}  // namespace svx::accuracy
