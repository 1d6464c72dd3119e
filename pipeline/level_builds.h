#pragma once
// The rank phase of a build (the merge phase is merge/merge_levels.h): one rank's slab — its
// leaf units, then its inner levels down to the slab depth, exchanging overlap halos with the
// neighbour ranks per level. A unit whose file exists is skipped, so running the phase again
// after a crash redoes only the units that were in flight.

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "io/volume_reader.h"
#include "pipeline/unit_builder.h"
#include "pipeline/work_directory.h"

namespace svx {

// Halo transport between neighbour ranks (MPI in svx-build; none in a single process).
class HaloExchange {
 public:
  virtual ~HaloExchange() = default;
  // Sends to the rank below (lower z) and above; returns what they sent (empty without one).
  virtual std::pair<std::vector<uint8_t>, std::vector<uint8_t>> exchange(
      const std::vector<uint8_t>& to_below, const std::vector<uint8_t>& to_above, bool has_below,
      bool has_above) = 0;
};

// Called after each unit: done (built now) or found committed (skipped).
using UnitCallback = std::function<void(const WorkUnit& unit, bool skipped)>;

// Builds each unit not yet committed, commits it, and reports every unit to `on_unit`.
template <typename Build>
void run_units(const std::vector<WorkUnit>& units, const WorkDirectory& work,
               const UnitCallback& on_unit, Build build) {
  for (const WorkUnit& unit : units) {
    const bool skipped = work.has_unit(unit);
    if (!skipped) work.commit_unit(build(unit));
    if (on_unit) on_unit(unit, skipped);
  }
}

void build_rank_levels(const VolumeReader& reader, const BuildContext& context,
                       const WorkDirectory& work, int rank, HaloExchange* exchange,
                       const UnitCallback& on_unit);
}  // namespace svx
