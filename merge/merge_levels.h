#pragma once
// The merge phase, first half: the octree levels above the slab depth, which span several
// ranks' slabs. Children come from the committed units in the work directory, which every rank
// shares (slurm/README.md), so no halos are exchanged. Resumable like the rank phase.

#include <functional>

#include "pipeline/level_builds.h"

namespace svx {

// On every rank of a job: builds the layers BuildPlan::merge_layers gives `rank`, level by
// level up to the root (a tree reduction: about half as many ranks busy at each level).
// `level_done` must be a barrier over all ranks: it runs after each level, so the next finds
// every child committed.
void build_merge_levels(const BuildContext& context, const WorkDirectory& work,
                        const UnitCallback& on_unit, int rank,
                        const std::function<void()>& level_done);

// Every level above the slab depth in this process (a single-process build, --merge-only).
void build_merge_levels(const BuildContext& context, const WorkDirectory& work,
                        const UnitCallback& on_unit);

}  // namespace svx
