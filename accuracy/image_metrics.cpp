#include "accuracy/image_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace svx::accuracy {

namespace {
constexpr float kFar = 1.0e20f;

// One row of the separable transform: f holds squared distances along the other axis; the
// result is min_q (p − q)² + f(q), by the lower envelope of the parabolas rooted at each q.
void envelope_1d(const float* f, int n, float* out, std::vector<int>& v, std::vector<float>& z) {
  v.assign(std::size_t(n), 0);
  z.assign(std::size_t(n) + 1, 0.0f);
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] >= kFar) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -std::numeric_limits<float>::infinity();
      z[1] = std::numeric_limits<float>::infinity();
      continue;
    }
    auto cross = [&](int r) {
      return ((f[q] + float(q) * float(q)) - (f[r] + float(r) * float(r))) / (2.0f * float(q - r));
    };
    float s = cross(v[std::size_t(k)]);
    while (s <= z[std::size_t(k)]) {  // z[0] = −inf: never below k = 0
      --k;
      s = cross(v[std::size_t(k)]);
    }
    ++k;
    v[std::size_t(k)] = q;
    z[std::size_t(k)] = s;
    z[std::size_t(k) + 1] = std::numeric_limits<float>::infinity();
  }
  if (k < 0) {
    for (int p = 0; p < n; ++p) out[p] = kFar;
    return;
  }
  int j = 0;
  for (int p = 0; p < n; ++p) {
    while (z[std::size_t(j) + 1] < float(p)) ++j;
    const float d = float(p - v[std::size_t(j)]);
    out[p] = d * d + f[v[std::size_t(j)]];
  }
}

}  // namespace

std::vector<float> squared_distance_transform(const std::vector<uint8_t>& seeds, int w, int h) {
  std::vector<float> grid(std::size_t(w) * std::size_t(h));
  for (std::size_t i = 0; i < grid.size(); ++i) grid[i] = seeds[i] ? 0.0f : kFar;
  std::vector<int> v;
  std::vector<float> z;
  std::vector<float> col(static_cast<std::size_t>(h)),
      res(static_cast<std::size_t>(std::max(w, h)));
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y)
      col[std::size_t(y)] = grid[std::size_t(y) * std::size_t(w) + std::size_t(x)];
    envelope_1d(col.data(), h, res.data(), v, z);
    for (int y = 0; y < h; ++y)
      grid[std::size_t(y) * std::size_t(w) + std::size_t(x)] = res[std::size_t(y)];
  }
  for (int y = 0; y < h; ++y) {
    float* row = grid.data() + std::size_t(y) * std::size_t(w);
    std::vector<float> in(row, row + w);
    envelope_1d(in.data(), w, row, v, z);
  }
  return grid;
}

std::vector<uint8_t> silhouette_boundary(const std::vector<render::Rgba>& img, int w, int h,
                                         float t) {
  auto in = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h &&
           img[std::size_t(y) * std::size_t(w) + std::size_t(x)].a > t;
  };
  std::vector<uint8_t> b(std::size_t(w) * std::size_t(h), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (in(x, y) && (!in(x - 1, y) || !in(x + 1, y) || !in(x, y - 1) || !in(x, y + 1)))
        b[std::size_t(y) * std::size_t(w) + std::size_t(x)] = 1;
  return b;
}

Distribution distribution(const std::vector<double>& values) {
  Distribution d;
  if (values.empty()) return d;
  double s = 0.0, s2 = 0.0;
  for (double x : values) {
    s += x;
    s2 += x * x;
    d.max = std::max(d.max, x);
  }
  d.mean = s / double(values.size());
  d.rms = std::sqrt(s2 / double(values.size()));
  d.p95 = percentile(values, 0.95);
  return d;
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double pos = std::ceil(q * double(values.size())) - 1.0;
  const std::size_t i = std::size_t(std::clamp(pos, 0.0, double(values.size() - 1)));
  return values[i];
}

ImageError compare_images(const std::vector<render::Rgba>& got,
                          const std::vector<render::Rgba>& want, int w, int h,
                          const ImageErrorOptions& options) {
  ImageError e;
  double sum = 0.0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double d[4] = {double(got[i].r) - want[i].r, double(got[i].g) - want[i].g,
                         double(got[i].b) - want[i].b, double(got[i].a) - want[i].a};
    for (double x : d) {
      sum += x * x;
      e.max_abs = std::max(e.max_abs, std::abs(x));
    }
    const bool a = got[i].a > options.alpha_threshold, b = want[i].a > options.alpha_threshold;
    if (a != b) ++e.silhouette_xor;
  }
  const double mse = got.empty() ? 0.0 : sum / double(4 * got.size());
  e.rmse = std::sqrt(mse);
  e.psnr = mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : 999.0;

  const auto bg = silhouette_boundary(got, w, h, options.alpha_threshold);
  const auto bw = silhouette_boundary(want, w, h, options.alpha_threshold);
  const bool any_g = std::any_of(bg.begin(), bg.end(), [](uint8_t v) { return v != 0; });
  const bool any_w = std::any_of(bw.begin(), bw.end(), [](uint8_t v) { return v != 0; });
  if (!any_g && !any_w) return e;
  if (any_g != any_w) {
    e.silhouette_mean = e.silhouette_p95 = e.silhouette_max = std::hypot(double(w), double(h));
    return e;
  }
  const auto dg = squared_distance_transform(bg, w, h);
  const auto dw = squared_distance_transform(bw, w, h);
  std::vector<double> d;
  for (std::size_t i = 0; i < bg.size(); ++i) {
    if (bg[i]) d.push_back(std::sqrt(double(dw[i])));
    if (bw[i]) d.push_back(std::sqrt(double(dg[i])));
  }
  const Distribution dist = distribution(d);
  e.silhouette_mean = dist.mean;
  e.silhouette_p95 = dist.p95;
  e.silhouette_max = dist.max;
  return e;
}

uint64_t bleeding_pixels(const std::vector<render::Rgba>& image, int channel, float eps) {
  uint64_t n = 0;
  for (const render::Rgba& p : image) {
    const float c = channel == 0 ? p.r : (channel == 1 ? p.g : p.b);
    if (c > eps) ++n;
  }
  return n;
}

ReferenceError compare_to_reference(const std::vector<render::Rgba>& got,
                                    const std::vector<ReferencePixel>& want) {
  ReferenceError e;
  double sum = 0;
  std::size_t bad = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double d[4] = {got[i].r - want[i].r, got[i].g - want[i].g, got[i].b - want[i].b,
                         got[i].a - want[i].a};
    double m = 0;
    for (double x : d) {
      sum += x * x;
      m = std::max(m, std::abs(x));
    }
    e.max_abs = std::max(e.max_abs, m);
    if (m > 0.1) ++bad;
  }
  e.rmse = std::sqrt(sum / double(4 * got.size()));
  e.bad_fraction = double(bad) / double(got.size());
  return e;
}

}  // namespace svx::accuracy
