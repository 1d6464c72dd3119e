#pragma once
// Value ranges of a brick's macro cells (4³ cells), for empty-space skipping in the ray caster
// (render/ray_caster.h): where the transfer function is transparent over a macro cell's whole
// range, every sample there is transparent and the march steps over it without reading the
// cells.
//
//   grid_ranges   grid bricks (trilinear and nearest). Macro cell m along an axis holds the
//                 lower cells i0 ∈ [4m, 4m + 3] of the trilinear lookups; its range covers every
//                 cell such a lookup reads, [4m, 4m + 4] clamped to the brick, so a trilinear
//                 value whose lower cells lie in the macro cell is within the range (a convex
//                 combination of those cells), and so is a nearest cell in [4m, 4m + 3].
//   split_ranges  split bricks: the F and B values of the cells [4m, 4m + 3] (a split cell
//                 shows only its own two values).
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

namespace detail {
// The (min, max) over the cells [4m, 4m + kReach − 1] per axis, clamped to the brick, of every
// value array given (kReach 4: the macro cell's own cells; 5: and the next layer).
template <int kReach, int kArrays>
inline void macro_ranges(const uint16_t* const (&arrays)[kArrays], int s, uint16_t* out) {
  const int e = range_edge(s);
  auto last = [s](int m) {
    const int c = m * kRangeCells + kReach - 1;
    return c < s ? c : s - 1;
  };
  for (int mz = 0; mz < e; ++mz)
    for (int my = 0; my < e; ++my)
      for (int mx = 0; mx < e; ++mx) {
        uint16_t lo = 0xffff, hi = 0;
        for (const uint16_t* values : arrays)
          for (int z = mz * kRangeCells; z <= last(mz); ++z)
            for (int y = my * kRangeCells; y <= last(my); ++y) {
              const uint16_t* row =
                  values + (uint64_t(z) * uint64_t(s) + uint64_t(y)) * uint64_t(s);
              for (int x = mx * kRangeCells; x <= last(mx); ++x) {
                lo = row[x] < lo ? row[x] : lo;
                hi = row[x] > hi ? row[x] : hi;
              }
            }
        const uint64_t m = (uint64_t(mz) * uint64_t(e) + uint64_t(my)) * uint64_t(e) + uint64_t(mx);
        out[2 * m] = lo;
        out[2 * m + 1] = hi;
      }
}
}  // namespace detail

// Fills out[2 × range_edge³] for one S³ grid brick.
inline void grid_ranges(const uint16_t* values, int s, uint16_t* out) {
  const uint16_t* const arrays[1] = {values};
  detail::macro_ranges<kRangeCells + 1>(arrays, s, out);
}

// Fills out[2 × range_edge³] for one S³ split brick (its F and B arrays).
inline void split_ranges(const uint16_t* front, const uint16_t* back, int s, uint16_t* out) {
  const uint16_t* const arrays[2] = {front, back};
  detail::macro_ranges<kRangeCells>(arrays, s, out);
}

}  // namespace svx::render
