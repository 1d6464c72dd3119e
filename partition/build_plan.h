#pragma once
// The deterministic plan of a build (ARCHITECTURE §3) as pure functions: the work units of
// every depth, the overlap halo, and the memory a unit needs.
//
//   * A work unit is a row of nodes at one depth: (depth, z, y, x_begin..x_end), at most
//     `tile_width` nodes wide, chosen so that one unit fits the memory limit. Units are the grain
//     of checkpointing (each is committed as one file) and of balancing: the ranks of a build
//     claim them one by one from a shared queue (pipeline/unit_queue.h), level by level from the
//     leaves up, so each rank gets an equal share of the *work*, whatever the content.
//   * Inner nodes of the split reconstruction read `halo_cells` cell layers of their children
//     beyond their own children; those come from the committed units every rank shares.
//
// Nothing here depends on the rank count, so every unit's content is the same for any rank
// count, and a build resumes on another rank count.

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
  // By depth, z, y, x_begin, x_end: the work directory's index and maps are in this order.
  friend auto operator<=>(const WorkUnit&, const WorkUnit&) = default;
};

// "d3-z12-y4-x0-8": also the unit's file name stem.
std::string to_string(const WorkUnit& unit);

struct PlanInputs {
  Index3 dims;
  int block_width = 2;        // N (1 for the grid baselines)
  int overlap = 2;            // M of the leaves (0 for the grid baselines)
  int inner_overlap = 0;      // M of inner levels (0 for the grid baselines)
  int brick_size = 32;        // S (G for the grid baselines)
  int value_bytes = 1;        // source voxel size, for the input buffer
  uint64_t memory_limit = 0;  // bytes per rank for unit buffers; 0 = no limit (whole rows)
};

class BuildPlan {
 public:
  // Throws InputError when even a one-node-wide unit does not fit the memory limit (the message
  // gives the minimum), or when the volume exceeds what the plan and the format can address
  // (the message names the limit).
  explicit BuildPlan(const PlanInputs& inputs);

  const OctreeLayout& layout() const { return layout_; }
  const PlanInputs& inputs() const { return inputs_; }
  int64_t tile_width() const { return tile_width_; }
  // Child cell layers an inner node reads past its own children on each side: ⌈2M / N⌉ with
  // the inner levels' M.
  int64_t halo_cells() const { return halo_cells_; }

  // Units of `depth` in z-layers [z_begin, z_end), in key order (z, y, x).
  std::vector<WorkUnit> units(int depth, int64_t z_begin, int64_t z_end) const;
  std::vector<WorkUnit> units(int depth) const;  // every unit of `depth`, in key order

  // Bytes one unit of `depth` needs for its buffers (input box — at the leaves also the box
  // of two rows read together — or child window, samples, built bricks), with `tile` nodes per
  // unit.
  uint64_t unit_memory(int depth, int64_t tile) const;
  // Work done by a unit, in grid samples (N³ per cell): the progress and rate unit.
  uint64_t unit_work(const WorkUnit& unit) const;
  uint64_t total_work() const;

 private:
  PlanInputs inputs_;
  OctreeLayout layout_;
  int64_t tile_width_ = 1;
  int64_t halo_cells_ = 0;
};

}  // namespace svx
