#pragma once
// Streams a Scene to disk as a detached-header NRRD volume, in bounded memory:
//
//   <name>.nhdr        NRRD0004 header (type, sizes, spacings 1 1 1, little endian, raw)
//   <name>.raw         the samples, x fastest, then y, then z; uint8 or uint16 little endian
//   <name>.scene.toml  the exact scene (ground truth), see synth/scene_file.h
//
// The volume is produced in slabs of whole z-planes that fit the byte budget (or, when one
// plane exceeds it, runs of whole rows), so peak memory is the budget plus a few rows of
// scratch per thread, whatever the volume size. Each slab is filled in parallel by TBB, rows
// split across threads; every voxel is a pure function of the scene and its index
// (synth/noise.h), so the bytes are identical for any thread count and budget. Per row, only
// the x-range each shape can reach is evaluated (synth/shape.h x_extent), so cost scales with
// shape footprint, not shapes x voxels.
//
// Atomicity: all three files are written under "<file>.partial" names, synced, and renamed
// into place at the end, the header last (an old header is removed first), so an interrupted
// run never leaves a complete-looking volume. Temporary files are removed on failure.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "synth/scene.h"

namespace svx::synth {

struct GenerateOptions {
  std::size_t slab_bytes = std::size_t{64} << 20;
  int threads = 0;   // 0: all cores
  bool sync = true;  // fsync files and directory before reporting success
  // Called after each slab is written (bytes so far, total bytes); for progress display.
  std::function<void(uint64_t, uint64_t)> progress;
};

struct GenerateResult {
  std::string nhdr_path;
  std::string raw_path;
  std::string scene_path;
  uint64_t bytes = 0;  // bytes of raw data
  int64_t slabs = 0;
  double seconds = 0.0;
};

// `nhdr_path` must end in ".nhdr". Throws svx::InputError for an invalid scene or path,
// svx::IoError (naming the file) when the system refuses a write.
GenerateResult generate_volume(const Scene& scene, const std::string& nhdr_path,
                               const GenerateOptions& options = {});

// Fills rows [row_begin, row_end) of the volume, row r being (y = r % dims.y, z = r / dims.y),
// into `out` as little-endian samples of scene.type; out.size() must be
// (row_end - row_begin) * dims.x * sample size. Runs in the calling TBB arena.
void fill_rows(const Scene& scene, int64_t row_begin, int64_t row_end, std::span<std::byte> out);

// Fills `box` (inside the volume, not empty) into `out` (x fastest, then y, then z) as
// little-endian samples of scene.type: exactly the bytes generate_volume writes for those
// voxels. out.size() must be box.volume() * sample size. Runs in the calling TBB arena.
void fill_box(const Scene& scene, const Box3& box, std::span<std::byte> out);

}  // namespace svx::synth
