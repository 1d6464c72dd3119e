#pragma once
// The merge phase, second half: every committed unit's records, in key order, into the one
// database file (bulk puts in btree order), with per-level statistics and the value histogram
// gathered on the way. Units are read back and checked on the build's threads, a few ahead of
// the one thread that puts them in the plan's order (docs/SCALING.md, "The assembly on several
// threads").

#include <cstdint>
#include <vector>

#include "db/database_writer.h"
#include "pipeline/unit_builder.h"
#include "pipeline/work_directory.h"

namespace svx {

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
  // Label builds: voxels per sample value (2^value_bits entries), from the leaf units'
  // exact counts; empty for intensity builds.
  std::vector<uint64_t> label_counts;
};

// Throws FormatError naming the segment when a unit is missing or damaged.
AssemblyReport assemble_database(const BuildContext& context, WorkDirectory& work,
                                 DatabaseWriter& database);

}  // namespace svx
