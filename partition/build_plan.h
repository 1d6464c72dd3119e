#pragma once
// The deterministic plan of a build (ARCHITECTURE §3) as pure functions: which ranks build which
// z-slabs, the work units, the overlap halo, and the memory a unit needs.
//
//   * Slabs are aligned to subtrees: the slab depth k is the coarsest depth whose z-layers of
//     nodes can be shared out among the ranks with every rank's load within 5 % of the mean
//     (0 for one rank). Rank r owns a contiguous run of depth-k layers and therefore every node
//     below them; depths k..D−1 are built on the ranks, depths k−1..0 by the merge.
//   * The merge is a tree reduction over the ranks: a layer above depth k is built by the rank
//     that owns the first depth-k layer below it, reading its children from the shared work
//     directory; each level up has about half as many busy ranks.
//   * A work unit is a row of nodes at one depth: (depth, z, y, x_begin..x_end), at most
//     `tile_width` nodes wide, chosen so that one unit fits the memory limit. Units are the grain
//     of checkpointing: each is committed as one file.
//   * Inner nodes of the split reconstruction read `halo_cells` cell layers of their children
//     across a slab boundary: the neighbour ranks exchange those layers.
//
// Nothing here depends on the rank count except which rank owns what, so every unit's content
// is the same for any rank count.

#include <cstdint>
#include <string>
#include <vector>

#include "core/index3.h"
#include "partition/octree_layout.h"

namespace svx {

struct WorkUnit {
  int depth = 0;
  int64_t z = 0, y = 0;
  int64_t x_begin = 0, x_end = 0;  // node columns [x_begin, x_end)

  int64_t width() const { return x_end - x_begin; }
  friend bool operator==(const WorkUnit&, const WorkUnit&) = default;
};

// "d3-z12-y4-x0-8": also the unit's file name stem.
std::string to_string(const WorkUnit& unit);

struct PlanInputs {
  Index3 dims;
  int block_width = 2;   // N (1 for the grid baselines)
  int overlap = 2;       // M of the leaves (0 for the grid baselines)
  int inner_overlap = 0;  // M of inner levels (0 for the grid baselines)
  int brick_size = 32;   // S (G for the grid baselines)
  int value_bytes = 1;   // source voxel size, for the input buffer
  int ranks = 1;
  uint64_t memory_limit = 0;  // bytes per rank for unit buffers; 0 = no limit (whole rows)
};

class BuildPlan {
 public:
  // Throws InputError when even a one-node-wide unit does not fit the memory limit (the message
  // gives the minimum).
  explicit BuildPlan(const PlanInputs& inputs);

  const OctreeLayout& layout() const { return layout_; }
  const PlanInputs& inputs() const { return inputs_; }
  int ranks() const { return inputs_.ranks; }
  int slab_depth() const { return slab_depth_; }
  int64_t tile_width() const { return tile_width_; }
  // Child cell layers an inner node reads past its own children on each side: ⌈2M / N⌉ with
  // the inner levels' M.
  int64_t halo_cells() const { return halo_cells_; }

  // Node z-layers [begin, end) of `depth` (≥ slab depth) that `rank` builds; empty for idle ranks.
  std::pair<int64_t, int64_t> rank_layers(int rank, int depth) const;
  bool rank_is_idle(int rank) const;
  // The rank that builds z-layer `z` of `depth` (≥ slab depth).
  int layer_owner(int depth, int64_t z) const;

  // Units of `depth` in z-layers [z_begin, z_end), in key order (z, y, x).
  std::vector<WorkUnit> units(int depth, int64_t z_begin, int64_t z_end) const;
  std::vector<WorkUnit> rank_units(int rank, int depth) const;
  std::vector<WorkUnit> merge_units(int depth) const;  // every unit of `depth`
  // Node z-layers [begin, end) of `depth` (< slab depth) that `rank` builds in the merge: those
  // whose first depth-k layer below is the rank's. They tile the depth in rank order.
  std::pair<int64_t, int64_t> merge_layers(int rank, int depth) const;

  // Bytes one unit of `depth` needs for its buffers (input box or child window, samples,
  // built bricks), with `tile` nodes per unit.
  uint64_t unit_memory(int depth, int64_t tile) const;
  // Work done by a unit, in grid samples (N³ per cell): the progress and rate unit.
  uint64_t unit_work(const WorkUnit& unit) const;
  uint64_t total_work() const;

 private:
  PlanInputs inputs_;
  OctreeLayout layout_;
  int slab_depth_ = 0;
  int64_t tile_width_ = 1;
  int64_t halo_cells_ = 0;
  std::vector<int64_t> slab_begin_;  // per rank, depth-k layer where its slab starts (+ end)
};

}  // namespace svx
