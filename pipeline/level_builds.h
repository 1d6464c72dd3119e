#pragma once
// The three phases of a build, each resumable from the committed units of a WorkDirectory:
//
//   build_rank_levels   one rank: its slab's leaf units, then its inner levels down to the slab
//                       depth, exchanging overlap halos with the neighbour ranks per level;
//   build_merge_levels  the merge: the levels above the slab depth, from all ranks' units;
//   assemble_database   every unit's records, in key order, into the database.
//
// A unit whose file exists is skipped, so running a phase again after a crash redoes only the
// units that were in flight.

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "io/database_writer.h"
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

void build_rank_levels(const VolumeReader& reader, const BuildContext& context,
                       const WorkDirectory& work, int rank, HaloExchange* exchange,
                       const UnitCallback& on_unit);
void build_merge_levels(const BuildContext& context, const WorkDirectory& work,
                        const UnitCallback& on_unit);

struct LevelReport {
  int depth = 0;
  uint64_t nodes = 0;
  uint64_t stored_bricks = 0;  // non-constant nodes
  uint64_t cells = 0;          // cells of the level inside the volume
  uint64_t split_cells = 0;    // non-uniform among them
  uint64_t stored_bytes = 0;   // brick records as stored
};

struct AssemblyReport {
  std::vector<LevelReport> levels;  // index = depth
  std::vector<uint64_t> histogram;  // 256 bins (8-bit: value; 16-bit: high byte)
};

// Throws FormatError naming the unit file when a unit is missing or damaged.
AssemblyReport assemble_database(const BuildContext& context, const WorkDirectory& work,
                                 DatabaseWriter& database);

}  // namespace svx
