#include "pipeline/brick_samples.h"

#include <tbb/parallel_for.h>

#include <array>

namespace svx {

SplitBrick construct_brick(const BrickSamples& samples, int brick_size, const SplitParams& params,
                           ValueKind kind) {
  SplitBrick brick(brick_size);
  const int n = params.block_width, e = params.samples_per_edge();
  tbb::parallel_for(0, brick_size, [&](int cz) {
    std::array<uint16_t, 8 * 8 * 8> block;  // (N + 2M)³ ≤ 8³
    const std::span<const uint16_t> view(block.data(), std::size_t(e) * e * e);
    for (int cy = 0; cy < brick_size; ++cy) {
      for (int cx = 0; cx < brick_size; ++cx) {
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
        brick.set(brick.index(cx, cy, cz), encode_split_plane(r.voxel, params), r.voxel.front,
                  r.voxel.back);
      }
    }
  });
  return brick;
}

}  // namespace svx
