#pragma once
// One level of a build on one rank: the units of a depth, claimed one by one from the level's
// UnitQueue (pipeline/unit_queue.h) that every rank of the build draws from. Leaf units read
// their input box, inner units their children's committed units (pipeline/child_level.h). A
// claimed unit already committed is skipped, so running a level again after a crash redoes only
// the units that were in flight. The build driver (merge/build_driver.h) runs the levels from
// the leaves up without a barrier between them: a rank that finds a level's queue empty goes on
// to the level above while other ranks still build the last units below, and an inner unit
// waits only for the units it reads. Every unit below was claimed before any rank could leave
// the level, so each is committed soon; the waits are at the levels' tails, not at every unit.

#include <cstdint>
#include <functional>
#include <vector>

#include "io/volume_reader.h"
#include "pipeline/unit_builder.h"
#include "pipeline/work_directory.h"

namespace svx {

// Called after each unit: built now, or found committed (skipped).
using UnitCallback = std::function<void(const WorkUnit& unit, bool skipped)>;

// What one rank did in the levels it ran.
struct RankWork {
  double busy_seconds = 0;  // building units (reading, constructing, committing), not waiting
  double wait_seconds = 0;  // waiting for units of the level below that other ranks build
  uint64_t units_built = 0;
  uint64_t units_skipped = 0;
  uint64_t own_input_bytes = 0;  // leaf units built: voxels of their own boxes (no halo) × size
  // While waiting: the work directory read again whole, and one rank's segment read again.
  uint64_t directory_refreshes = 0, segment_refreshes = 0;
};

// The claimable items of a level (indices into `units`, plan.units(depth)), in claim order:
// one unit each, except at the leaves, where the units of rows y and y + 1 (y even) of one layer
// and x tile go together, to read their input as one box — but not among the level's last
// 2 × `ranks` units: there each is claimed alone, so the level's tail, where ranks run out of
// work one by one, has half the grain (a pair at the end kept its rank busy up to a pair's time
// after the others).
std::vector<std::vector<std::size_t>> claim_groups(const BuildPlan& plan, int depth, bool leaf,
                                                   const std::vector<WorkUnit>& units, int ranks);

// How an inner unit waits for children that other ranks are still building: called with
// `first` when a wait begins, it returns the ranks that committed units since it last
// returned (their segments are read again), or an empty list after a while without news (the
// whole directory is). It may throw to end the wait (another rank failed).
using CommitWait = std::function<std::vector<int>(bool first)>;

// Builds the units of `depth` that this rank claims, until the level's queue is exhausted.
// `ranks`: how many draw from the queue (the grain of the level's tail; never the content).
// `wait`: empty when every unit of the level below is committed already (a merge-only run);
// otherwise the level below was built in this run, perhaps still by other ranks, and an inner
// unit whose children are not all committed yet waits for them through it.
void build_level(const VolumeReader& reader, const BuildContext& context, WorkDirectory& work,
                 int depth, int ranks, const UnitCallback& on_unit, RankWork& stats,
                 const CommitWait& wait);

}  // namespace svx
