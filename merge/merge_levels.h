#pragma once
// The merge phase, first half: the octree levels above the slab depth, which span several
// ranks' slabs, built on one process from every rank's committed units (no halos needed: all
// children are local). Resumable like the rank phase.

#include "pipeline/level_builds.h"

namespace svx {

void build_merge_levels(const BuildContext& context, const WorkDirectory& work,
                        const UnitCallback& on_unit);

}  // namespace svx
