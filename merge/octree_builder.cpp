#include "merge/octree_builder.h"

#include <unistd.h>

#include <atomic>
#include <chrono>

#include "merge/merge_levels.h"
#include "pipeline/build_setup.h"

namespace svx {

BuildReport build_octree(const VolumeReader& reader, const BuildConfig& config,
                         DatabaseWriter& database, const ProgressCallback& progress,
                         const std::filesystem::path& work_root, uint64_t memory_limit) {
  const auto start = std::chrono::steady_clock::now();
  config.validate();
  const VolumeInfo& info = reader.info();
  const BuildPlan plan(make_plan_inputs(info, config, 1, memory_limit));
  const BuildContext context{plan, config, database.header(),
                             ValueMapping::for_kind(info.type, config.value_kind, config.f32_range, config.f32_bits)};
  static std::atomic<int> counter{0};
  const bool temporary = work_root.empty();
  const WorkDirectory work(temporary ? std::filesystem::temp_directory_path() /
                                           ("svx-build-" + std::to_string(::getpid()) + "-" +
                                            std::to_string(counter++))
                                     : work_root);
  struct Cleanup {
    const WorkDirectory& work;
    bool active;
    ~Cleanup() {
      if (active) work.remove();
    }
  } cleanup{work, temporary};
  work.prepare(build_fingerprint(info.path, info, config, plan), temporary);

  uint64_t done = 0;
  const uint64_t total = plan.total_work();
  const UnitCallback on_unit = [&](const WorkUnit& unit, bool) {
    done += plan.unit_work(unit);
    if (progress) progress(done, total);
  };
  build_rank_levels(reader, context, work, 0, nullptr, on_unit);
  build_merge_levels(context, work, on_unit);
  AssemblyReport assembled = assemble_database(context, work, database);

  BuildReport report;
  report.layout = plan.layout();
  report.header = database.header();
  report.levels = std::move(assembled.levels);
  report.histogram = std::move(assembled.histogram);
  report.label_counts = std::move(assembled.label_counts);
  report.voxels = uint64_t(info.dims.product());
  report.input_bytes = report.voxels * voxel_type_size(info.type);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace svx
