#pragma once
// The finished nodes of one depth, as the level above reads them: the split voxel (or grid
// value) of any cell. Node data comes from the committed work units in the work directory that
// every rank shares (decoded on demand, only the nodes around the parent unit being built),
// whichever rank built them, so inner levels need no halo exchange between ranks.

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "core/node_key.h"
#include "core/node_summary.h"
#include "core/split_brick.h"
#include "core/split_construction.h"
#include "core/split_voxel.h"
#include "db/database_header.h"
#include "partition/build_plan.h"
#include "pipeline/work_directory.h"

namespace svx {

class ChildLevel {
 public:
  // `depth` is the child depth, read from the units committed in `work`.
  ChildLevel(const BuildPlan& plan, const DatabaseHeader& header, const WorkDirectory& work,
             int depth);

  int depth() const { return depth_; }
  // The units of this depth that parent unit `parent` reads: its children's and their overlap
  // neighbours'. prepare_for needs every one committed.
  std::vector<WorkUnit> units_for(const WorkUnit& parent) const;
  // Makes the children (and their overlap neighbours) of parent unit `parent` resident and
  // drops what it does not need.
  void prepare_for(const WorkUnit& parent);

  // Cells must be inside the volume (callers clamp); safe from several threads after prepare.
  SplitVoxel split_cell(int64_t x, int64_t y, int64_t z) const;
  uint16_t grid_value(int64_t x, int64_t y, int64_t z) const;

  // A resident node, for callers that visit many cells of one node (no lookup per cell).
  struct Node {
    std::shared_ptr<const SplitBrick> split;
    std::shared_ptr<const GridBrick> grid;
    uint16_t constant = 0;  // used when neither brick is present
    NodeSummary summary;    // of the node's subtree

    uint16_t grid_value(std::size_t i) const { return grid ? grid->values()[i] : constant; }
  };
  // The node holding cell (x, y, z) of this depth; throws when it is not resident.
  const Node& node(int64_t x, int64_t y, int64_t z) const;

 private:
  struct Reach {  // the child nodes a parent unit reads, inclusive
    int64_t x_lo, x_hi, y_lo, y_hi, z_lo, z_hi;
  };
  Reach reach_of(const WorkUnit& parent) const;
  void load_unit(const WorkUnit& unit, int64_t x_lo, int64_t x_hi);

  const BuildPlan& plan_;
  const DatabaseHeader& header_;
  const WorkDirectory& work_;
  int depth_;
  std::map<NodeKey, Node> nodes_;
};

// Fills the padded sample grid of split node `key` (one depth above `children`) with the
// dominant values of its children's split voxels (ARCHITECTURE §2). One grid sample spans 2/N child
// cells per axis; samples past the volume's faces clamp to the nearest face sample.
void fill_inner_samples(const ChildLevel& children, const OctreeLayout& layout, const NodeKey& key,
                        const SplitParams& params, struct BrickSamples& samples);

}  // namespace svx
