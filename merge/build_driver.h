#pragma once
// The one build sequence, for every program that builds a database (svx-build, on MPI ranks or
// alone; svx_fixture_build; svx-accuracy; the tests): plan, work directory, the levels from the
// leaves up — every rank claiming units of a level from the shared queue
// (pipeline/level_builds.h), going on to the next level when the queue is empty (an inner unit
// waits for its children, not for the whole level), one barrier after the last — then, on the
// root, the assembly into the one
// database, its metadata, and the BuildReport. The ranks talk only through a Transport
// (pipeline/transport.h): MPI between processes, a loopback between threads.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "db/database_writer.h"
#include "io/volume_reader.h"
#include "merge/database_assembly.h"
#include "partition/octree_layout.h"
#include "pipeline/build_config.h"
#include "pipeline/build_setup.h"
#include "pipeline/level_builds.h"
#include "pipeline/transport.h"

namespace svx {

// One rank's share of a build, as the root gathers it.
struct RankReport {
  double busy_seconds = 0;  // building units, not waiting at barriers
  double wait_seconds = 0;  // waiting for units of the level below that other ranks built
  double peak_rss_mib = 0;
  uint64_t units_built = 0, units_skipped = 0;
  // Input read by this rank's leaf level: bytes its read calls returned (/proc/self/io rchar,
  // with its reader's worker process's: VolumeReader::worker_io),
  // bytes fetched from storage (read_bytes; 0 for what the page cache held), and the bytes of
  // the leaf units' own boxes (without the overlap halo) that it built.
  uint64_t input_read_bytes = 0, input_storage_bytes = 0, own_input_bytes = 0;
  // Waiting for other ranks' units: the work directory read again whole (after a second
  // without a commit notice), and one rank's segment read again (on its notice).
  uint64_t directory_refreshes = 0, segment_refreshes = 0;
};

struct BuildReport {
  OctreeLayout layout;
  DatabaseHeader header;
  std::vector<LevelReport> levels;  // index = depth
  std::vector<uint64_t> histogram;  // 256 bins of sample values (8-bit: value; 16-bit: high byte)
  std::vector<uint64_t> label_counts;  // label builds: voxels per sample value (AssemblyReport)
  uint64_t voxels = 0;
  uint64_t input_bytes = 0;
  double seconds = 0.0;
  // Filled on the root: every rank's share, the phases' wall times, the work directory at the
  // assembly (every file and byte under it), and the database written.
  std::vector<RankReport> ranks;
  double level_seconds = 0.0, assembly_seconds = 0.0;
  int assembly_threads = 0;  // the threads of every rank on the root's node (run_build)
  uint64_t work_files = 0, work_bytes = 0;
  uint64_t output_bytes = 0;
  std::size_t resumed_units_found = 0;  // committed units found when the build started
};

// What one build is, beyond the volume and the construction parameters.
struct BuildRun {
  std::string input;                // as the user named it: fingerprint and metadata
  std::filesystem::path output;     // the database (unused when run_build gets a writer)
  std::filesystem::path work_root;  // checkpoints; empty: "<output>.work"
  uint64_t memory_limit = 0;        // per rank, for unit buffers (BuildPlan)
  int threads = 0;                  // per rank (TBB); 0: as many as the CPUs it may run on
  bool overwrite = false;           // replace an existing database
  bool restart = false;             // discard the checkpoints of a different build
  bool merge_only = false;          // every leaf unit must be committed; build only what is above
  bool keep_work = false;           // keep the work directory after the commit
  bool leaves_only = false;         // build the leaf level only (no inner levels, no database)
  // Root: as work completes (done, of which found committed, total), in grid samples.
  std::function<void(uint64_t, uint64_t, uint64_t)> progress;
  // Root: once the work directory is ready, with the committed units found there.
  std::function<void(const BuildPlan&, std::size_t)> on_start;
  // Root: what the input's header or the work directory needed that was not as written (a
  // spacing replaced, a stale lock taken over, leftovers removed), one line each.
  std::function<void(const std::string&)> on_warning;
  // Every rank: after each unit it built or skipped.
  UnitCallback after_unit;
};

// Thrown on every rank, with the root's reason, when the root refused the build (existing
// output, different checkpoints, missing leaf units): every rank knows, so none needs to abort
// the others, and only the root reports it.
class BuildRefused : public InputError {
 public:
  using InputError::InputError;
};

// Runs the build on this rank; every rank of `transport` must call it with the same arguments
// (`database` matters on the root only). With `database` the root assembles into it and leaves the
// metadata and the commit to the caller; without, the root writes `run.output` itself (metadata,
// commit). The report is complete on the root only.
BuildReport run_build(const VolumeReader& reader, const BuildConfig& config, const BuildRun& run,
                      Transport& transport, DatabaseWriter* database = nullptr);

}  // namespace svx
