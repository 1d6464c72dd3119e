#include "core/split_construction.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <vector>

#include "core/plane_codec.h"
#include "core/two_means.h"


namespace svx {
namespace {

constexpr int kMaxSamples = (4 + 2 * 2) * (4 + 2 * 2) * (4 + 2 * 2);

// Integer coordinate sums of one class, in sample indices (centre offset added at the end).
struct ClassMoments {
  uint64_t count = 0;
  int64_t sx = 0, sy = 0, sz = 0;
};

// Builds the plane from two classes' moments; returns false when the barycentres coincide.
bool plane_from_moments(const ClassMoments& f, const ClassMoments& b, const SplitParams& p,
                        Plane& plane) {
  // Barycentres in voxels from the split voxel's corner: index − M + 0.5.
  const double offset = 0.5 - p.overlap;
  const double fx = double(f.sx) / double(f.count) + offset;
  const double fy = double(f.sy) / double(f.count) + offset;
  const double fz = double(f.sz) / double(f.count) + offset;
  const double bx = double(b.sx) / double(b.count) + offset;
  const double by = double(b.sy) / double(b.count) + offset;
  const double bz = double(b.sz) / double(b.count) + offset;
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
void accumulate_classes(std::span<const uint16_t> block, int edge, InF in_front, InB in_back,
                        ClassMoments& f, ClassMoments& b) {
  std::size_t i = 0;
  int64_t fc = 0, fx = 0, fy = 0, fz = 0, bc = 0, bx = 0, by = 0, bz = 0;
  for (int z = 0; z < edge; ++z) {
    for (int y = 0; y < edge; ++y) {
      for (int x = 0; x < edge; ++x, ++i) {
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

bool all_equal(std::span<const uint16_t> block) {
  const uint16_t first = block[0];
  bool equal = true;
  for (uint16_t v : block) equal &= v == first;
  return equal;
}

}  // namespace

SplitResult construct_label_split(std::span<const uint16_t> block, const SplitParams& params) {
  assert(block.size() == std::size_t(params.sample_count()));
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
      block, params.samples_per_edge(), [front](uint16_t v) { return v == front; },
      [back](uint16_t v) { return v == back; }, fm, bm);
  Plane plane;
  if (!plane_from_moments(fm, bm, params, plane)) {
    return {SplitVoxel::uniform(front), SplitOutcome::kCoincidentBarycentres, 0};
  }
  return {SplitVoxel{front, back, plane}, SplitOutcome::kSplit, 0};
}

SplitResult construct_intensity_split(std::span<const uint16_t> block,
                                      const SplitParams& params) {
  assert(block.size() == std::size_t(params.sample_count()));
  uint16_t lo = block[0], hi = block[0];
  for (uint16_t v : block) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (lo == hi) return {SplitVoxel::uniform(lo), SplitOutcome::kConstant, 0};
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
      block, params.samples_per_edge(), [split](uint16_t v) { return v >= split; },
      [](uint16_t) { return true; }, f, b);
  Plane plane;
  if (!plane_from_moments(f, b, params, plane)) {
    const uint16_t larger = m.high_count >= m.low_count ? front : back;
    return {SplitVoxel::uniform(larger), SplitOutcome::kCoincidentBarycentres, m.iterations};
  }
  return {SplitVoxel{front, back, plane}, SplitOutcome::kSplit, m.iterations};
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
