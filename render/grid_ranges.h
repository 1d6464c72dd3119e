#pragma once
// Value ranges of a grid brick's macro cells, for empty-space skipping in the trilinear march
// (render/ray_caster.h). Macro cell m along an axis holds the lower cells i0 ∈ [4m, 4m + 3] of the
// trilinear lookups; its range covers every cell such a lookup reads, [4m, 4m + 4] clamped to
// the brick, so a trilinear value whose lower cells lie in the macro cell is within the range
// (a convex combination of those cells). Where the transfer function is transparent over the
// whole range, every sample there is transparent and the march steps over them.
//
// Layout: per slot, range_edge³ macro cells (range_edge = ⌈S / 4⌉), x fastest, two u16 each
// (min, max). C++17 and host + device inline, so the CUDA translation unit uses it too.

#include <cstdint>

#include "core/host_device.h"

namespace svx::render {

inline constexpr int kRangeCells = 4;  // cells per macro cell edge

SVX_HOST_DEVICE inline int range_edge(int brick_size) {
  return (brick_size + kRangeCells - 1) / kRangeCells;
}

// Fills out[2 × range_edge³] with the (min, max) of each macro cell of one S³ grid brick.
inline void grid_ranges(const uint16_t* values, int s, uint16_t* out) {
  const int e = range_edge(s);
  for (int mz = 0; mz < e; ++mz)
    for (int my = 0; my < e; ++my)
      for (int mx = 0; mx < e; ++mx) {
        uint16_t lo = 0xffff, hi = 0;
        const int z1 = mz * kRangeCells + kRangeCells < s ? mz * kRangeCells + kRangeCells : s - 1;
        const int y1 = my * kRangeCells + kRangeCells < s ? my * kRangeCells + kRangeCells : s - 1;
        const int x1 = mx * kRangeCells + kRangeCells < s ? mx * kRangeCells + kRangeCells : s - 1;
        for (int z = mz * kRangeCells; z <= z1; ++z)
          for (int y = my * kRangeCells; y <= y1; ++y) {
            const uint16_t* row = values + (uint64_t(z) * uint64_t(s) + uint64_t(y)) * uint64_t(s);
            for (int x = mx * kRangeCells; x <= x1; ++x) {
              lo = row[x] < lo ? row[x] : lo;
              hi = row[x] > hi ? row[x] : hi;
            }
          }
        const uint64_t m = (uint64_t(mz) * uint64_t(e) + uint64_t(my)) * uint64_t(e) + uint64_t(mx);
        out[2 * m] = lo;
        out[2 * m + 1] = hi;
      }
}

}  // namespace svx::render
