#pragma once
// The finished bricks of one octree depth, as the next level up reads them: the split voxel of
// any cell, from a stored brick or from a constant node's summary. Bricks are loaded on demand
// from the database being written and evicted by z, so an inner level needs only a few brick
// layers of its children in memory at a time.

#include <cstdint>
#include <map>
#include <memory>

#include "core/index3.h"
#include "core/node_key.h"
#include "core/node_summary.h"
#include "core/split_brick.h"
#include "io/database_writer.h"
#include "partition/octree_layout.h"
#include "pipeline/brick_samples.h"

namespace svx {

class ChildLevel {
 public:
  ChildLevel(const OctreeLayout& layout, int depth, const std::map<NodeKey, NodeSummary>& summaries,
             const DatabaseWriter& database);

  int depth() const { return depth_; }
  // Makes the bricks of node layers z ∈ [z_begin, z_end) resident; drops layers below z_begin.
  void load_layers(int64_t z_begin, int64_t z_end);
  // The split voxel of a cell of this depth; the cell must be inside the volume and resident.
  SplitVoxel cell(int64_t x, int64_t y, int64_t z) const;
  std::size_t resident_bricks() const { return bricks_.size(); }

 private:
  const OctreeLayout& layout_;
  int depth_;
  const std::map<NodeKey, NodeSummary>& summaries_;
  const DatabaseWriter& database_;
  std::map<NodeKey, std::shared_ptr<const SplitBrick>> bricks_;  // null: constant node
};

// Fills the padded sample grid of inner node `key` (depth = children.depth() − 1) with the
// dominant values of its children's split voxels (DESIGN §2). One grid sample spans 2/N child
// cells per axis; samples past the volume's faces clamp to the nearest face sample.
void fill_inner_samples(const ChildLevel& children, const OctreeLayout& layout, const NodeKey& key,
                        const SplitParams& params, BrickSamples& samples);

}  // namespace svx
