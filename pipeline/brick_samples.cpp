#include "pipeline/brick_samples.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <vector>

namespace svx {

namespace {

// Minimum and maximum of every cell's (N + 2M)³ block, by three separable sliding passes over
// the padded grid (about 6·edge³ operations instead of (N + 2M)³ per cell). Constant blocks —
// most of a label volume — are then decided without gathering their samples.
struct BlockRanges {
  std::vector<uint16_t> lo, hi;  // S³, cell order
};

BlockRanges block_ranges(const BrickSamples& samples, int s, int n, int e) {
  const int edge = samples.edge;
  // x pass: (edge × edge) rows → S cells each
  std::vector<uint16_t> xlo(std::size_t(edge) * edge * s), xhi(xlo.size());
  for (int z = 0; z < edge; ++z) {
    for (int y = 0; y < edge; ++y) {
      const uint16_t* row =
          &samples.values[std::size_t(edge) * (std::size_t(y) + std::size_t(edge) * z)];
      for (int cx = 0; cx < s; ++cx) {
        uint16_t mn = row[cx * n], mx = mn;
        for (int i = 1; i < e; ++i) {
          mn = std::min(mn, row[cx * n + i]);
          mx = std::max(mx, row[cx * n + i]);
        }
        const std::size_t o =
            std::size_t(cx) + std::size_t(s) * (std::size_t(y) + std::size_t(edge) * z);
        xlo[o] = mn;
        xhi[o] = mx;
      }
    }
  }
  // y pass: (edge) slices × S × S
  std::vector<uint16_t> ylo(std::size_t(edge) * s * s), yhi(ylo.size());
  for (int z = 0; z < edge; ++z) {
    for (int cy = 0; cy < s; ++cy) {
      for (int cx = 0; cx < s; ++cx) {
        std::size_t i =
            std::size_t(cx) + std::size_t(s) * (std::size_t(cy * n) + std::size_t(edge) * z);
        uint16_t mn = xlo[i], mx = xhi[i];
        for (int k = 1; k < e; ++k) {
          i += std::size_t(s);
          mn = std::min(mn, xlo[i]);
          mx = std::max(mx, xhi[i]);
        }
        const std::size_t o =
            std::size_t(cx) + std::size_t(s) * (std::size_t(cy) + std::size_t(s) * z);
        ylo[o] = mn;
        yhi[o] = mx;
      }
    }
  }
  BlockRanges r{std::vector<uint16_t>(std::size_t(s) * s * s),
                std::vector<uint16_t>(std::size_t(s) * s * s)};
  const std::size_t slice = std::size_t(s) * s;
  for (int cz = 0; cz < s; ++cz) {
    for (std::size_t c = 0; c < slice; ++c) {
      std::size_t i = c + slice * std::size_t(cz * n);
      uint16_t mn = ylo[i], mx = yhi[i];
      for (int k = 1; k < e; ++k) {
        i += slice;
        mn = std::min(mn, ylo[i]);
        mx = std::max(mx, yhi[i]);
      }
      r.lo[c + slice * std::size_t(cz)] = mn;
      r.hi[c + slice * std::size_t(cz)] = mx;
    }
  }
  return r;
}

}  // namespace

SplitBrick construct_brick(const BrickSamples& samples, int brick_size, const SplitParams& params,
                           ValueKind kind) {
  SplitBrick brick(brick_size);
  const int n = params.block_width, e = params.samples_per_edge();
  const BlockRanges ranges = block_ranges(samples, brick_size, n, e);
  tbb::parallel_for(0, brick_size, [&](int cz) {
    std::array<uint16_t, 8 * 8 * 8> block;  // (N + 2M)³ ≤ 8³
    const std::span<const uint16_t> view(block.data(), std::size_t(e) * e * e);
    for (int cy = 0; cy < brick_size; ++cy) {
      for (int cx = 0; cx < brick_size; ++cx) {
        const std::size_t cell = brick.index(cx, cy, cz);
        if (ranges.lo[cell] == ranges.hi[cell]) {  // constant block: what construction returns
          brick.set(cell, 0u, ranges.lo[cell], ranges.lo[cell]);
          continue;
        }
        // Cell (cx, cy, cz) owns samples [c·N, c·N + N) of the central region, which start at
        // offset M in the padded grid: its block starts at c·N.
        std::size_t i = 0;
        for (int z = 0; z < e; ++z) {
          for (int y = 0; y < e; ++y) {
            const uint16_t* row =
                &samples.values[std::size_t(cx * n) +
                                std::size_t(samples.edge) *
                                    (std::size_t(cy * n + y) +
                                     std::size_t(samples.edge) * std::size_t(cz * n + z))];
            for (int x = 0; x < e; ++x) block[i++] = row[x];
          }
        }
        const SplitResult r = kind == ValueKind::kLabel ? construct_label_split(view, params)
                                                        : construct_intensity_split(view, params);
        brick.set(cell, encode_split_plane(r.voxel, params), r.voxel.front, r.voxel.back);
      }
    }
  });
  return brick;
}

}  // namespace svx
