#pragma once
// A whole build in one call: plan, the rank phase with one rank, the merge levels, and assembly
// into `database`. svx-build runs the same phases across MPI ranks (app/build_main.cpp); this
// entry point is for single-process use (tests, tools, the renderer's fixtures).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

#include "io/database_writer.h"
#include "io/volume_reader.h"
#include "merge/database_assembly.h"
#include "partition/octree_layout.h"
#include "pipeline/build_config.h"
#include "pipeline/build_setup.h"

namespace svx {

struct BuildReport {
  OctreeLayout layout;
  DatabaseHeader header;
  std::vector<LevelReport> levels;  // index = depth
  std::vector<uint64_t> histogram;  // 256 bins of sample values (8-bit: value; 16-bit: high byte)
  std::vector<uint64_t> label_counts;  // label builds: voxels per sample value (AssemblyReport)
  uint64_t voxels = 0;
  uint64_t input_bytes = 0;
  double seconds = 0.0;
};

// Called as work completes: (work done, total work), in grid samples (BuildPlan::unit_work).
using ProgressCallback = std::function<void(uint64_t, uint64_t)>;

// Builds in `work_root` (default: a fresh temporary directory, removed afterwards).
BuildReport build_octree(const VolumeReader& reader, const BuildConfig& config,
                         DatabaseWriter& database, const ProgressCallback& progress = {},
                         const std::filesystem::path& work_root = {}, uint64_t memory_limit = 0);

}  // namespace svx
