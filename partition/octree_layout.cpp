#include "partition/octree_layout.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"

namespace svx {

OctreeLayout::OctreeLayout(Index3 dims, int block_width, int brick_size)
    : dims_(dims), block_width_(block_width), brick_size_(brick_size) {
  if (dims.x < 1 || dims.y < 1 || dims.z < 1) {
    throw InputError(fmt::format("volume dimensions {}×{}×{} are empty", dims.x, dims.y, dims.z));
  }
  if (block_width < 1 || brick_size < 2) {
    throw InputError(fmt::format("block width {} / brick size {}: expected N ≥ 1 and S ≥ 2",
                                 block_width, brick_size));
  }
  const int64_t extent = std::max({dims.x, dims.y, dims.z});
  int64_t root_width = int64_t(block_width) * brick_size;
  depth_count_ = 1;
  while (root_width < extent) {
    root_width *= 2;
    ++depth_count_;
  }
}

bool OctreeLayout::contains(const NodeKey& key) const {
  if (int(key.depth) >= depth_count_) return false;
  const Index3 n = node_counts(int(key.depth));
  return int64_t(key.x) < n.x && int64_t(key.y) < n.y && int64_t(key.z) < n.z;
}

Box3 OctreeLayout::cells_in_volume(const NodeKey& key) const {
  const int64_t s = brick_size_;
  const Box3 node{{key.x * s, key.y * s, key.z * s},
                  {(key.x + 1) * s, (key.y + 1) * s, (key.z + 1) * s}};
  return intersect(node, Box3{{0, 0, 0}, cell_counts(int(key.depth))});
}

Box3 OctreeLayout::voxels_in_volume(const NodeKey& key) const {
  const int64_t w = node_width(int(key.depth));
  const Box3 node{{key.x * w, key.y * w, key.z * w},
                  {(key.x + 1) * w, (key.y + 1) * w, (key.z + 1) * w}};
  return intersect(node, Box3{{0, 0, 0}, dims_});
}

}  // namespace svx
