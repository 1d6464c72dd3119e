#pragma once
// A whole build in one call, in this process: the build driver (merge/build_driver.h) with one
// rank on the loopback transport, assembled into `database` (the caller adds metadata and
// commits). For the tests and the renderer's fixtures; programs call run_build.

#include <cstdint>
#include <filesystem>
#include <functional>

#include "merge/build_driver.h"

namespace svx {

// Called as work completes: (work done, total work), in grid samples (BuildPlan::unit_work).
using ProgressCallback = std::function<void(uint64_t, uint64_t)>;

// Builds in `work_root` (default: a fresh temporary directory, removed afterwards).
BuildReport build_octree(const VolumeReader& reader, const BuildConfig& config,
                         DatabaseWriter& database, const ProgressCallback& progress = {},
                         const std::filesystem::path& work_root = {}, uint64_t memory_limit = 0);

}  // namespace svx
