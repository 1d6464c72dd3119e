#pragma once
// The brick grid of every octree level, as pure functions of the volume size, the split-voxel
// width N and the brick size S (ARCHITECTURE §2). Depth 0 is the root; depth D−1 holds the leaves.
//
//   cell   — one split voxel (or one grid value of a baseline pyramid); at the leaves it covers
//            N³ source voxels, and each level up doubles its width;
//   node   — one brick of S³ cells; node (d, x, y, z) covers cells [x·S, x·S + S) … of depth d.
//
// Only nodes that intersect the volume exist. Cells past the volume's far faces (a partial last
// brick) exist in the brick but hold clamp-to-edge values and are ignored by the renderer.

#include <cstdint>

#include "core/index3.h"
#include "core/node_key.h"

namespace svx {

class OctreeLayout {
 public:
  OctreeLayout() = default;
  // Throws InputError for empty dims, N < 1 or S < 2.
  OctreeLayout(Index3 dims, int block_width, int brick_size);

  Index3 dims() const { return dims_; }
  int block_width() const { return block_width_; }
  int brick_size() const { return brick_size_; }
  int depth_count() const { return depth_count_; }
  int leaf_depth() const { return depth_count_ - 1; }

  // Source voxels per axis covered by one cell / one node at `depth`.
  int64_t cell_width(int depth) const { return int64_t(block_width_) << (leaf_depth() - depth); }
  int64_t node_width(int depth) const { return cell_width(depth) * brick_size_; }
  // Cells of `depth` that hold some of the volume, per axis (⌈dims / cell width⌉).
  Index3 cell_counts(int depth) const { return ceil_div(dims_, cell_width(depth)); }
  // Nodes of `depth` that intersect the volume, per axis.
  Index3 node_counts(int depth) const { return ceil_div(dims_, node_width(depth)); }
  uint64_t node_count(int depth) const { return uint64_t(node_counts(depth).product()); }

  bool contains(const NodeKey& key) const;
  // The node's cells at its depth, clipped to the cells that hold volume data.
  Box3 cells_in_volume(const NodeKey& key) const;
  // The source voxels the node covers, clipped to the volume.
  Box3 voxels_in_volume(const NodeKey& key) const;

  friend bool operator==(const OctreeLayout&, const OctreeLayout&) = default;

 private:
  Index3 dims_{};
  int block_width_ = 2;
  int brick_size_ = 32;
  int depth_count_ = 1;
};

}  // namespace svx
