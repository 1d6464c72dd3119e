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

template <typename InF, typename InB>
void accumulate_classes(std::span<const uint16_t> block, int edge, InF in_front, InB in_back,
                        ClassMoments& f, ClassMoments& b) {
  std::size_t i = 0;
  for (int z = 0; z < edge; ++z) {
    for (int y = 0; y < edge; ++y) {
      for (int x = 0; x < edge; ++x, ++i) {
        const uint16_t v = block[i];
        ClassMoments* m = in_front(v) ? &f : (in_back(v) ? &b : nullptr);
        if (m == nullptr) continue;
        ++m->count;
        m->sx += x;
        m->sy += y;
        m->sz += z;
      }
    }
  }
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

  // Distinct labels with counts; blocks hold few labels, so a short list beats a map.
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
  auto ranks_before = [&](int a, int b) {
    return counts[a] > counts[b] || (counts[a] == counts[b] && labels[a] < labels[b]);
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
  const uint16_t front = labels[first], back = labels[second];
  ClassMoments f, b;
  accumulate_classes(
      block, params.samples_per_edge(), [front](uint16_t v) { return v == front; },
      [back](uint16_t v) { return v == back; }, f, b);
  Plane plane;
  if (!plane_from_moments(f, b, params, plane)) {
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
  // The means lie within [lo, hi]: a narrow range can never separate, whatever 2-means finds.
  if (double(hi - lo) < params.separation_threshold) {
    return {SplitVoxel::uniform(median_in_range(block, lo, hi)), SplitOutcome::kInseparableValues,
            0};
  }
  const TwoMeans m = params.solver == TwoMeansSolver::kExact
                         ? exact_two_means(block)
                         : lloyd_two_means(block, lo, hi, params.max_iterations);
  if (m.high_mean - m.low_mean < params.separation_threshold) {
    return {SplitVoxel::uniform(median_in_range(block, lo, hi)), SplitOutcome::kInseparableValues,
            m.iterations};
  }
  const uint16_t split = uint16_t(m.high_from);
  const uint16_t front = median_in_range(block, split, hi);
  const uint16_t back = median_in_range(block, lo, uint16_t(split - 1));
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
