#pragma once
// Builds the whole split-voxel octree of a volume into a database, in one process: leaves brick
// layer by brick layer from z-slabs of the input (TBB across the bricks of a layer), then every
// inner level from its children, bottom-up to the root. Memory holds one input slab and a few
// brick layers, not the volume. The distributed build (svx-build under MPI) runs the same
// per-brick functions on each rank's slab.

#include <cstdint>
#include <functional>
#include <vector>

#include "io/database_writer.h"
#include "io/value_mapping.h"
#include "io/volume_reader.h"
#include "partition/octree_layout.h"
#include "pipeline/build_config.h"

namespace svx {

struct LevelReport {
  int depth = 0;
  uint64_t nodes = 0;
  uint64_t stored_bricks = 0;   // non-constant nodes
  uint64_t cells = 0;           // cells of the level inside the volume
  uint64_t split_cells = 0;     // non-uniform among them
  double seconds = 0.0;
};

struct BuildReport {
  OctreeLayout layout;
  DatabaseHeader header;
  std::vector<LevelReport> levels;  // index = depth
  std::vector<uint64_t> histogram;  // 256 bins of sample values (8-bit: value; 16-bit: high byte)
  uint64_t voxels = 0;
  uint64_t input_bytes = 0;
  double seconds = 0.0;
};

// Called after each brick layer: (depth, layers done at this depth, layers at this depth).
using ProgressCallback = std::function<void(int, int64_t, int64_t)>;

// The header a build of a volume with `config` writes (value width, mapping, layout fields).
DatabaseHeader make_database_header(const VolumeInfo& info, const BuildConfig& config);

BuildReport build_octree(const VolumeReader& reader, const BuildConfig& config,
                         DatabaseWriter& database, const ProgressCallback& progress = {});

}  // namespace svx
