#include "core/split_construction.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <vector>

#include "core/cube_partitions.h"
#include "core/plane_codec.h"
#include "core/two_means.h"

namespace svx {
namespace {

constexpr int kMaxSamples = (4 + 2 * 2) * (4 + 2 * 2) * (4 + 2 * 2);

// The samples of a block that take part: the N own ones plus m[a] overlap layers either side
// along axis a, e[a] = N + 2·m[a] per axis, x fastest.
struct Window {
  int e[3];
  int m[3];
};

Window window_of(const SplitParams& p) {
  Window w{};
  for (int a = 0; a < 3; ++a) {
    w.m[a] = p.overlap_along(a);
    w.e[a] = p.block_width + 2 * w.m[a];
  }
  return w;
}

// The window's samples of the (N + 2M)³ block: the block itself where every axis uses all M
// layers, else copied into `buffer`.
std::span<const uint16_t> windowed(std::span<const uint16_t> block, const SplitParams& p,
                                   const Window& w, std::array<uint16_t, kMaxSamples>& buffer) {
  const int m = p.overlap, e = p.samples_per_edge();
  if (w.m[0] == m && w.m[1] == m && w.m[2] == m) return block;
  std::size_t i = 0;
  for (int z = 0; z < w.e[2]; ++z) {
    for (int y = 0; y < w.e[1]; ++y) {
      const std::size_t row =
          std::size_t(m - w.m[0]) + std::size_t(e) * (std::size_t(y + m - w.m[1]) +
                                                      std::size_t(e) * std::size_t(z + m - w.m[2]));
      for (int x = 0; x < w.e[0]; ++x) buffer[i++] = block[row + std::size_t(x)];
    }
  }
  return std::span<const uint16_t>(buffer.data(), i);
}

// Integer coordinate sums of one class, in sample indices (centre offset added at the end).
struct ClassMoments {
  uint64_t count = 0;
  int64_t sx = 0, sy = 0, sz = 0;
};

// Builds the plane from two classes' moments; returns false when the barycentres coincide.
bool plane_from_moments(const ClassMoments& f, const ClassMoments& b, const Window& w,
                        const SplitParams& p, Plane& plane) {
  // Barycentres in voxels from the split voxel's corner: index − m + 0.5 per axis.
  const double ox = 0.5 - w.m[0], oy = 0.5 - w.m[1], oz = 0.5 - w.m[2];
  const double fx = double(f.sx) / double(f.count) + ox;
  const double fy = double(f.sy) / double(f.count) + oy;
  const double fz = double(f.sz) / double(f.count) + oz;
  const double bx = double(b.sx) / double(b.count) + ox;
  const double by = double(b.sy) / double(b.count) + oy;
  const double bz = double(b.sz) / double(b.count) + oz;
  const double dx = fx - bx, dy = fy - by, dz = fz - bz;
  const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(dist >= p.min_barycentre_distance) || dist == 0.0) return false;
  const double nx = dx / dist, ny = dy / dist, nz = dz / dist;
  const double t = double(b.count) / double(f.count + b.count);
  const double px = bx + dx * t, py = by + dy * t, pz = bz + dz * t;
  // n·x − n·p in voxels; with x = N(q + 0.5): N·[n·q + 0.5(nx + ny + nz) − n·p / N].
  const double d = 0.5 * (nx + ny + nz) - (nx * px + ny * py + nz * pz) / p.block_width;
  plane = Plane{float(nx), float(ny), float(nz), float(d)};
  return true;
}

// Coordinate sums of the samples in F and in B (a sample in both counts as F). Branch-free:
// the classes of neighbouring samples are unpredictable at a boundary.
template <typename InF, typename InB>
void accumulate_classes(std::span<const uint16_t> block, const Window& w, InF in_front, InB in_back,
                        ClassMoments& f, ClassMoments& b) {
  std::size_t i = 0;
  int64_t fc = 0, fx = 0, fy = 0, fz = 0, bc = 0, bx = 0, by = 0, bz = 0;
  for (int z = 0; z < w.e[2]; ++z) {
    for (int y = 0; y < w.e[1]; ++y) {
      for (int x = 0; x < w.e[0]; ++x, ++i) {
        const uint16_t v = block[i];
        const int64_t mf = in_front(v) ? 1 : 0;
        const int64_t mb = (1 - mf) * (in_back(v) ? 1 : 0);
        fc += mf, fx += mf * x, fy += mf * y, fz += mf * z;
        bc += mb, bx += mb * x, by += mb * y, bz += mb * z;
      }
    }
  }
  f = {uint64_t(fc), fx, fy, fz};
  b = {uint64_t(bc), bx, by, bz};
}

// The N³ samples a split voxel stands for (the centre of the block), with their integer sums.
struct OwnSamples {
  int count = 0;
  std::array<uint16_t, 64> value{};
  std::array<uint8_t, 64> x{}, y{}, z{};  // sample indices within the split voxel, 0..N−1
  int64_t sum = 0;
  int64_t sum_squares = 0;
};

OwnSamples own_samples(std::span<const uint16_t> block, const Window& w, const SplitParams& p) {
  OwnSamples o;
  const int n = p.block_width;
  for (int z = 0; z < n; ++z) {
    for (int y = 0; y < n; ++y) {
      const uint16_t* row =
          &block[std::size_t(w.m[0]) +
                 std::size_t(w.e[0]) *
                     (std::size_t(y + w.m[1]) + std::size_t(w.e[1]) * std::size_t(z + w.m[2]))];
      for (int x = 0; x < n; ++x, ++o.count) {
        const uint16_t v = row[x];
        o.value[std::size_t(o.count)] = v;
        o.x[std::size_t(o.count)] = uint8_t(x);
        o.y[std::size_t(o.count)] = uint8_t(y);
        o.z[std::size_t(o.count)] = uint8_t(z);
        o.sum += v;
        o.sum_squares += int64_t(v) * v;
      }
    }
  }
  return o;
}

// Rounded mean (half up) of `count` values summing to `sum`.
uint16_t rounded_mean(int64_t sum, int64_t count) {
  return uint16_t((2 * sum + count) / (2 * count));
}

// Σ (v − c)² of values with sum s and sum of squares q: exact in 64 bits (≤ 64 · 65535²).
int64_t squared_error(int64_t count, int64_t s, int64_t q, int64_t c) {
  return q - 2 * c * s + count * c * c;
}

// A unit normal of the least-squares linear fit of the block's values (the direction in which
// they grow), from integer moments; false for a block with no linear trend.
bool gradient_normal(std::span<const uint16_t> block, const Window& w, Plane& out) {
  int64_t s = 0, sx = 0, sy = 0, sz = 0;
  std::size_t i = 0;
  for (int z = 0; z < w.e[2]; ++z) {
    for (int y = 0; y < w.e[1]; ++y) {
      for (int x = 0; x < w.e[0]; ++x, ++i) {
        const int64_t v = block[i];
        s += v, sx += v * x, sy += v * y, sz += v * z;
      }
    }
  }
  // Σ v·(x − x̄) = Σ v·x − S·(e − 1)/2 per axis, times 2 to stay in integers.
  double gx = double(2 * sx - s * (w.e[0] - 1)), gy = double(2 * sy - s * (w.e[1] - 1)),
         gz = double(2 * sz - s * (w.e[2] - 1));
  // The least-squares slope divides by Σ (x − x̄)² per axis, ∝ e² − 1: a common factor of a
  // cubic window (left out, as before), not of a box.
  if (w.e[0] != w.e[1] || w.e[1] != w.e[2]) {
    gx /= double(w.e[0] * w.e[0] - 1);
    gy /= double(w.e[1] * w.e[1] - 1);
    gz /= double(w.e[2] * w.e[2] - 1);
  }
  const double len = std::sqrt(gx * gx + gy * gy + gz * gz);
  if (!(len > 0.0)) return false;
  out = Plane{float(gx / len), float(gy / len), float(gz / len), 0.0f};
  return true;
}

// SplitChoice::kError (core/split_construction.h): fits F, B and the plane offset to the
// block's own N³ samples along each candidate normal, and keeps the best split only if it is
// better than uniform by the margin. Candidates in order (ties → the earlier one): the 2-means
// barycentre normal, the values' gradient, the three axes.
SplitResult fit_to_own_samples(const OwnSamples& o, std::span<const Plane> candidates,
                               const SplitParams& p, int iterations) {
  const int64_t n = o.count;
  const uint16_t mean = rounded_mean(o.sum, n);
  const int64_t uniform_error = squared_error(n, o.sum, o.sum_squares, mean);
  const SplitResult uniform{SplitVoxel::uniform(mean), SplitOutcome::kNotBetter, iterations};
  if (uniform_error == 0) return uniform;
  // eps keeps the plane farther from every own sample than the plane code's rounding can move
  // it (kClassificationBound, in block units), so the encoded plane classifies them as chosen.
  const double eps = 1.5 * double(kClassificationBound) * double(p.block_width);
  // Cuts are ranked by their least-squares error with side means, Q − S_B²/c_B − S_F²/c_F:
  // with Q fixed, by the gain S_B²/c_B + S_F²/c_F (exact integers in double, below 2^53;
  // ties → the earlier cut). The winner's exact error with rounded means decides below.
  static const std::array<double, 65> inverse = [] {
    std::array<double, 65> r{};
    for (std::size_t c = 1; c < r.size(); ++c) r[c] = 1.0 / double(c);
    return r;
  }();
  const double total = double(o.sum);
  double best_gain = -1.0;
  Plane best_normal;
  double best_lo = 0, best_hi = 0;
  uint16_t best_vl = 0, best_vh = 0;
  int best_cut = 0;
  int64_t best_below_sum = 0;
  std::array<uint8_t, 64> best_order{};
  std::array<double, 64> proj;
  std::array<uint8_t, 64> order;
  // Own sample k projected on a normal, in voxels from the split voxel's corner (centre i + 0.5).
  const auto project = [&o](const Plane& normal, std::size_t k) {
    return double(normal.nx) * (o.x[k] + 0.5) + double(normal.ny) * (o.y[k] + 0.5) +
           double(normal.nz) * (o.z[k] + 0.5);
  };
  for (const Plane& normal : candidates) {
    for (int i = 0; i < o.count; ++i) {
      proj[std::size_t(i)] = project(normal, std::size_t(i));
      order[std::size_t(i)] = uint8_t(i);
    }
    // By projection, ties by index: a total order, so the result does not depend on the sort.
    std::sort(order.begin(), order.begin() + o.count, [&](uint8_t l, uint8_t r) {
      return proj[l] < proj[r] || (proj[l] == proj[r] && l < r);
    });
    // Every cut between projections at least 2·eps apart: [0, c) is B (below), [c, n) is F.
    int64_t below_sum = 0;
    bool improved = false;
    for (int c = 1; c < o.count; ++c) {
      below_sum += o.value[order[std::size_t(c - 1)]];
      const double lo = proj[order[std::size_t(c - 1)]], hi = proj[order[std::size_t(c)]];
      if (!(hi - lo > 2.0 * eps)) continue;
      const double sb = double(below_sum), sf = total - sb;
      const double gain = sb * sb * inverse[std::size_t(c)] + sf * sf * inverse[std::size_t(n - c)];
      if (gain > best_gain) {
        best_gain = gain;
        best_normal = normal;
        best_lo = lo;
        best_hi = hi;
        best_vl = o.value[order[std::size_t(c - 1)]];
        best_vh = o.value[order[std::size_t(c)]];
        best_cut = c;
        best_below_sum = below_sum;
        improved = true;
      }
    }
    if (improved) best_order = order;
  }
  // N = 2: the candidate normals miss some of the ways a plane can part the eight own samples
  // (a corner with two of its neighbours, an edge across a face's diagonal). Every such
  // partition (core/cube_partitions.h) is ranked the same way, its lower side's sum the sum of
  // two nibble-subset sums; one that gains strictly more than every candidate cut wins, with
  // its integer normal (ties → the candidates').
  if (o.count == 8) {
    std::array<double, 16> low{}, high{};
    for (int m = 1; m < 16; ++m) {
      const int bit = std::countr_zero(unsigned(m));
      low[std::size_t(m)] = low[std::size_t(m & (m - 1))] + o.value[std::size_t(bit)];
      high[std::size_t(m)] = high[std::size_t(m & (m - 1))] + o.value[std::size_t(bit + 4)];
    }
    const CubePartition* better = nullptr;
    for (const CubePartition& part : cube_partitions()) {
      const double sb = low[part.lower_mask & 15u] + high[part.lower_mask >> 4], sf = total - sb;
      const double gain =
          sb * sb * inverse[part.lower_count] + sf * sf * inverse[8u - part.lower_count];
      if (gain > best_gain) {
        best_gain = gain;
        better = &part;
      }
    }
    if (better) {
      const auto& w = better->normal;
      const double len = std::sqrt(double(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
      best_normal = Plane{float(w[0] / len), float(w[1] / len), float(w[2] / len), 0.0f};
      // The samples next to the gap: the lower side's highest projection and the upper side's
      // lowest, ties → as the sorted order above would have them (higher index below, lower
      // index above). The order lists the lower side, then the upper, each by index.
      best_lo = -1e30;
      best_hi = 1e30;
      best_cut = better->lower_count;
      best_below_sum = 0;
      int lower_at = 0, upper_at = best_cut;
      for (int i = 0; i < 8; ++i) {
        const auto k = std::size_t(i);
        const double pr = project(best_normal, k);
        if ((better->lower_mask >> i) & 1u) {
          best_order[std::size_t(lower_at++)] = uint8_t(i);
          best_below_sum += o.value[k];
          if (pr >= best_lo) {
            best_lo = pr;
            best_vl = o.value[k];
          }
        } else {
          best_order[std::size_t(upper_at++)] = uint8_t(i);
          if (pr < best_hi) {
            best_hi = pr;
            best_vh = o.value[k];
          }
        }
      }
    }
  }
  // The two sides' values: rounded means (least squares), or lower medians
  // (SplitValues::kMedian); then their exact error for the decision.
  const bool found = best_gain >= 0.0;
  uint16_t best_f = 0, best_b = 0;
  int64_t best_error = 0;
  if (found) {
    if (p.side_values == SplitValues::kMedian) {
      auto side_median = [&](int begin, int end) {
        std::array<uint16_t, 64> v;
        const int count = end - begin;
        for (int i = 0; i < count; ++i)
          v[std::size_t(i)] = o.value[best_order[std::size_t(begin + i)]];
        std::sort(v.begin(), v.begin() + count);
        return v[std::size_t((count - 1) / 2)];
      };
      best_b = side_median(0, best_cut);
      best_f = side_median(best_cut, o.count);
    } else {
      best_b = rounded_mean(best_below_sum, best_cut);
      best_f = rounded_mean(o.sum - best_below_sum, n - best_cut);
    }
    for (int i = 0; i < o.count; ++i) {
      const int64_t r = i < best_cut ? best_b : best_f;
      const int64_t v = o.value[best_order[std::size_t(i)]];
      best_error += (v - r) * (v - r);
    }
  }
  // Keep the split only where it is better than uniform by the margin (exact in double: the
  // errors are integers below 2^53).
  if (!found || best_f == best_b ||
      !(double(best_error) < (1.0 - p.split_margin) * double(uniform_error))) {
    return uniform;
  }
  // The plane inside the gap [lo, hi] next to the cut: where the values of those two samples
  // cross (F + B) / 2, else the middle; within the middle 80 % and eps of both samples.
  double t = 0.5;
  if (p.partial_volume) {
    const double mid = 0.5 * (double(best_f) + double(best_b));
    const double vl = best_vl, vh = best_vh;
    if ((vl - mid) * (vh - mid) < 0.0) t = (mid - vl) / (vh - vl);
    t = std::clamp(t, 0.1, 0.9);
  }
  const double cut = std::clamp(best_lo + t * (best_hi - best_lo), best_lo + eps, best_hi - eps);
  const Plane& nn = best_normal;
  const double d =
      0.5 * (double(nn.nx) + double(nn.ny) + double(nn.nz)) - cut / double(p.block_width);
  return {SplitVoxel{best_f, best_b, Plane{nn.nx, nn.ny, nn.nz, float(d)}}, SplitOutcome::kSplit,
          iterations};
}

bool all_equal(std::span<const uint16_t> block) {
  const uint16_t first = block[0];
  bool equal = true;
  for (uint16_t v : block) equal &= v == first;
  return equal;
}

}  // namespace

SplitResult construct_label_split(std::span<const uint16_t> cube, const SplitParams& params) {
  assert(cube.size() == std::size_t(params.sample_count()));
  const Window w = window_of(params);
  std::array<uint16_t, kMaxSamples> buffer;
  const std::span<const uint16_t> block = windowed(cube, params, w, buffer);
  if (all_equal(block)) return {SplitVoxel::uniform(block[0]), SplitOutcome::kConstant, 0};

  // Most non-constant blocks hold exactly two labels: find them in one branch-free pass.
  const uint16_t a = block[0];
  uint16_t b = a;
  uint32_t count_a = 0;
  bool more = false;
  for (uint16_t v : block) {
    const bool is_a = v == a;
    count_a += is_a ? 1u : 0u;
    b = (b == a && !is_a) ? v : b;
    more |= !is_a && v != b;
  }
  uint16_t front, back;
  if (!more) {
    const uint32_t count_b = uint32_t(block.size()) - count_a;
    const bool a_first = count_a > count_b || (count_a == count_b && a < b);
    front = a_first ? a : b;
    back = a_first ? b : a;
  } else {
    // Three or more labels: a short list of distinct labels with counts beats a map.
    std::array<uint16_t, kMaxSamples> labels;
    std::array<uint16_t, kMaxSamples> counts;
    int distinct = 0;
    for (uint16_t v : block) {
      int k = 0;
      while (k < distinct && labels[k] != v) ++k;
      if (k == distinct) {
        labels[distinct] = v;
        counts[distinct] = 0;
        ++distinct;
      }
      ++counts[k];
    }
    auto ranks_before = [&](int x, int y) {
      return counts[x] > counts[y] || (counts[x] == counts[y] && labels[x] < labels[y]);
    };
    int first = 0, second = -1;
    for (int k = 1; k < distinct; ++k) {
      if (ranks_before(k, first)) {
        second = first;
        first = k;
      } else if (second < 0 || ranks_before(k, second)) {
        second = k;
      }
    }
    front = labels[first];
    back = labels[second];
  }
  ClassMoments fm, bm;
  accumulate_classes(
      block, w, [front](uint16_t v) { return v == front; },
      [back](uint16_t v) { return v == back; }, fm, bm);
  Plane plane;
  if (!plane_from_moments(fm, bm, w, params, plane)) {
    return {SplitVoxel::uniform(front), SplitOutcome::kCoincidentBarycentres, 0};
  }
  return {SplitVoxel{front, back, plane}, SplitOutcome::kSplit, 0};
}

namespace {

// SplitChoice::kError: 2-means over the whole block proposes the normal (as in the paper);
// the values, the offset and the decision come from the block's own samples.
SplitResult construct_intensity_split_by_error(std::span<const uint16_t> block, const Window& w,
                                               const SplitParams& params, uint16_t lo,
                                               uint16_t hi) {
  const OwnSamples own = own_samples(block, w, params);
  const SplitVoxel uniform = SplitVoxel::uniform(rounded_mean(own.sum, own.count));
  if (double(hi - lo) < params.separation_threshold) {
    return {uniform, SplitOutcome::kInseparableValues, 0};
  }
  thread_local ValueHistogram histogram;
  histogram.build(block, lo, hi);
  const TwoMeans m = params.solver == TwoMeansSolver::kExact
                         ? exact_two_means(histogram)
                         : lloyd_two_means(histogram, params.max_iterations);
  if (m.high_mean - m.low_mean < params.separation_threshold) {
    return {uniform, SplitOutcome::kInseparableValues, m.iterations};
  }
  const uint16_t split = uint16_t(m.high_from);
  ClassMoments f, b;
  accumulate_classes(
      block, w, [split](uint16_t v) { return v >= split; }, [](uint16_t) { return true; }, f, b);
  Plane plane;
  if (!plane_from_moments(f, b, w, params, plane)) {
    return {uniform, SplitOutcome::kCoincidentBarycentres, m.iterations};
  }
  std::array<Plane, 5> candidates;
  std::size_t count = 0;
  candidates[count++] = plane;
  if (gradient_normal(block, w, candidates[count])) ++count;
  if (params.axis_candidates) {
    candidates[count++] = Plane{1.0f, 0.0f, 0.0f, 0.0f};
    candidates[count++] = Plane{0.0f, 1.0f, 0.0f, 0.0f};
    candidates[count++] = Plane{0.0f, 0.0f, 1.0f, 0.0f};
  }
  return fit_to_own_samples(own, std::span<const Plane>(candidates.data(), count), params,
                            m.iterations);
}

}  // namespace

SplitResult construct_intensity_split(std::span<const uint16_t> cube, const SplitParams& params) {
  assert(cube.size() == std::size_t(params.sample_count()));
  const Window w = window_of(params);
  std::array<uint16_t, kMaxSamples> buffer;
  const std::span<const uint16_t> block = windowed(cube, params, w, buffer);
  uint16_t lo = block[0], hi = block[0];
  for (uint16_t v : block) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (lo == hi) return {SplitVoxel::uniform(lo), SplitOutcome::kConstant, 0};
  if (params.choice == SplitChoice::kError)
    return construct_intensity_split_by_error(block, w, params, lo, hi);
  // One cumulative histogram: Lloyd steps become lookups and every median a binary search.
  thread_local ValueHistogram histogram;
  histogram.build(block, lo, hi);
  const uint32_t n = histogram.count();
  const uint16_t median = histogram.value_at_rank((n - 1) / 2);
  // The means lie within [lo, hi]: a narrow range can never separate, whatever 2-means finds.
  if (double(hi - lo) < params.separation_threshold) {
    return {SplitVoxel::uniform(median), SplitOutcome::kInseparableValues, 0};
  }
  const TwoMeans m = params.solver == TwoMeansSolver::kExact
                         ? exact_two_means(histogram)
                         : lloyd_two_means(histogram, params.max_iterations);
  if (m.high_mean - m.low_mean < params.separation_threshold) {
    return {SplitVoxel::uniform(median), SplitOutcome::kInseparableValues, m.iterations};
  }
  const uint32_t k = m.low_count;  // ranks [0, k) are the low cluster
  const uint16_t back = histogram.value_at_rank((k - 1) / 2);
  const uint16_t front = histogram.value_at_rank(k + (n - k - 1) / 2);
  const uint16_t split = uint16_t(m.high_from);
  ClassMoments f, b;
  accumulate_classes(
      block, w, [split](uint16_t v) { return v >= split; }, [](uint16_t) { return true; }, f, b);
  Plane plane;
  if (!plane_from_moments(f, b, w, params, plane)) {
    const uint16_t larger = m.high_count >= m.low_count ? front : back;
    return {SplitVoxel::uniform(larger), SplitOutcome::kCoincidentBarycentres, m.iterations};
  }
  return {SplitVoxel{front, back, plane}, SplitOutcome::kSplit, m.iterations};
}

std::array<int, 3> world_overlap(int overlap, const std::array<double, 3>& spacing) {
  const double finest = std::min({spacing[0], spacing[1], spacing[2]});
  std::array<int, 3> m{};
  for (std::size_t a = 0; a < 3; ++a) {
    m[a] = std::min(overlap, int(std::lround(double(overlap) * finest / spacing[a])));
  }
  return m;
}

uint32_t encode_split_plane(const SplitVoxel& voxel, const SplitParams& params) {
  if (voxel.is_uniform()) return 0u;
  const int n = params.block_width;
  std::array<float, 3 * 64> qs;  // the N³ (≤ 4³) sample centres of the split voxel
  int count = 0;
  for (int z = 0; z < n; ++z) {
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x, ++count) {
        qs[3 * count + 0] = (float(x) + 0.5f) / float(n) - 0.5f;
        qs[3 * count + 1] = (float(y) + 0.5f) / float(n) - 0.5f;
        qs[3 * count + 2] = (float(z) + 0.5f) / float(n) - 0.5f;
      }
    }
  }
  return encode_plane_preserving(voxel.plane, qs.data(), count);
}

}  // namespace svx
