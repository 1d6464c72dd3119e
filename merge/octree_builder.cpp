#include "merge/octree_builder.h"

#include <unistd.h>

#include <atomic>

#include "pipeline/loopback_transport.h"

namespace svx {

BuildReport build_octree(const VolumeReader& reader, const BuildConfig& config,
                         DatabaseWriter& database, const ProgressCallback& progress,
                         const std::filesystem::path& work_root, uint64_t memory_limit) {
  static std::atomic<int> counter{0};
  const bool temporary = work_root.empty();
  BuildRun run;
  run.input = reader.info().path;
  run.work_root =
      temporary ? std::filesystem::temp_directory_path() /
                      ("svx-build-" + std::to_string(::getpid()) + "-" + std::to_string(counter++))
                : work_root;
  run.memory_limit = memory_limit;
  run.restart = temporary;
  run.keep_work = !temporary;
  if (progress)
    run.progress = [&](uint64_t done, uint64_t, uint64_t total) { progress(done, total); };
  LoopbackHub hub(1);
  LoopbackTransport transport(hub, 0);
  struct Cleanup {
    const std::filesystem::path& path;
    bool active;
    ~Cleanup() {
      std::error_code ec;
      if (active) std::filesystem::remove_all(path, ec);
    }
  } cleanup{run.work_root, temporary};
  return run_build(reader, config, run, transport, &database);
}

}  // namespace svx
