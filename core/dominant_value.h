#pragma once
// The dominant-value resampling that inner octree levels use (ARCHITECTURE §2, paper §4.2): a grid
// sample that covers a region of a finer split voxel takes whichever of F and B occupies more
// of that region, estimated by sampling the sharp value on a 3×3×3 lattice of sub-cell centres
// (odd, so there is never a tie).

#include <cstdint>

#include "core/host_device.h"
#include "core/split_voxel.h"

namespace svx {

inline constexpr int kDominantSamplesPerAxis = 3;

// Region [lo, hi] per axis in the split voxel's centred coordinates (the whole voxel is
// [-0.5, 0.5]³).
SVX_HOST_DEVICE inline uint16_t dominant_value(const SplitVoxel& voxel, const float lo[3],
                                               const float hi[3]) {
  if (voxel.is_uniform()) return voxel.front;
  constexpr int k = kDominantSamplesPerAxis;
  int front_votes = 0;
  for (int z = 0; z < k; ++z) {
    const float qz = lo[2] + (hi[2] - lo[2]) * (float(z) + 0.5f) / float(k);
    for (int y = 0; y < k; ++y) {
      const float qy = lo[1] + (hi[1] - lo[1]) * (float(y) + 0.5f) / float(k);
      for (int x = 0; x < k; ++x) {
        const float qx = lo[0] + (hi[0] - lo[0]) * (float(x) + 0.5f) / float(k);
        front_votes += voxel.plane.signed_distance(qx, qy, qz) > 0.0f ? 1 : 0;
      }
    }
  }
  return 2 * front_votes > k * k * k ? voxel.front : voxel.back;
}

// The mean of F and B weighted by the fractions of the region they cover, on the same lattice
// (intensities, InnerResample::kMean): (votes·F + (27 − votes)·B) / 27, rounded half up, in
// integers. A box filter of the sharp function instead of a vote.
SVX_HOST_DEVICE inline uint16_t covered_mean_value(const SplitVoxel& voxel, const float lo[3],
                                                   const float hi[3]) {
  if (voxel.is_uniform()) return voxel.front;
  constexpr int k = kDominantSamplesPerAxis;
  uint32_t front_votes = 0;
  for (int z = 0; z < k; ++z) {
    const float qz = lo[2] + (hi[2] - lo[2]) * (float(z) + 0.5f) / float(k);
    for (int y = 0; y < k; ++y) {
      const float qy = lo[1] + (hi[1] - lo[1]) * (float(y) + 0.5f) / float(k);
      for (int x = 0; x < k; ++x) {
        const float qx = lo[0] + (hi[0] - lo[0]) * (float(x) + 0.5f) / float(k);
        front_votes += voxel.plane.signed_distance(qx, qy, qz) > 0.0f ? 1u : 0u;
      }
    }
  }
  constexpr uint32_t total = uint32_t(k * k * k);
  const uint32_t sum = front_votes * voxel.front + (total - front_votes) * voxel.back;
  return uint16_t((2 * sum + total) / (2 * total));
}

SVX_HOST_DEVICE inline uint16_t dominant_value(const SplitVoxel& voxel) {
  const float lo[3] = {-0.5f, -0.5f, -0.5f};
  const float hi[3] = {0.5f, 0.5f, 0.5f};
  return dominant_value(voxel, lo, hi);
}

}  // namespace svx
