#pragma once
// The dense sample grid a brick is constructed from: the S·N samples per axis its split voxels
// stand for plus M overlap samples on every side, (S·N + 2M)³ values, x fastest. At the leaves
// the samples are source voxels; at inner levels, dominant values resampled from the children.

#include <cstdint>
#include <span>
#include <vector>

#include "core/split_brick.h"
#include "core/split_construction.h"
#include "core/voxel_type.h"

namespace svx {

struct BrickSamples {
  int edge = 0;  // S·N + 2M
  std::vector<uint16_t> values;

  BrickSamples(int brick_size, const SplitParams& p)
      : edge(brick_size * p.block_width + 2 * p.overlap),
        values(std::size_t(edge) * std::size_t(edge) * std::size_t(edge)) {}

  uint16_t& at(int x, int y, int z) {
    return values[std::size_t(x) + std::size_t(edge) * (std::size_t(y) + std::size_t(edge) * z)];
  }
};

// Runs the split-voxel construction for every cell of the brick (TBB over z-slices of cells).
SplitBrick construct_brick(const BrickSamples& samples, int brick_size, const SplitParams& params,
                           ValueKind kind);

}  // namespace svx
