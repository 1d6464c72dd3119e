#include "pipeline/octree_builder.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <sys/stat.h>

#include "core/error.h"

namespace svx {

DatabaseHeader make_database_header(const VolumeInfo& info, const BuildConfig& config) {
  config.validate();
  const ValueMapping mapping = ValueMapping::for_type(info.type, config.f32_range, config.f32_bits);
  const PlanInputs p = make_plan_inputs(info, config, 1, 0);
  const OctreeLayout layout(info.dims, p.block_width, p.brick_size);
  DatabaseHeader h;
  h.dims = info.dims;
  h.spacing = info.spacing;
  h.source_type = info.type;
  h.value_kind = config.value_kind;
  h.value_bits = uint8_t(mapping.value_bits);
  h.reconstruction = config.reconstruction;
  h.block_width = uint8_t(p.block_width);
  h.overlap = uint8_t(p.overlap);
  h.brick_size = uint16_t(p.brick_size);
  h.depth_count = uint8_t(layout.depth_count());
  h.value_offset = mapping.offset;
  h.value_scale = mapping.scale;
  return h;
}

PlanInputs make_plan_inputs(const VolumeInfo& info, const BuildConfig& config, int ranks,
                            uint64_t memory_limit) {
  PlanInputs p;
  p.dims = info.dims;
  p.value_bytes = int(voxel_type_size(info.type));
  p.ranks = ranks;
  p.memory_limit = memory_limit;
  if (config.reconstruction == Reconstruction::kSplit) {
    p.block_width = config.split.block_width;
    p.overlap = config.split.overlap;
    p.brick_size = config.brick_size;
  } else {
    // Grid pyramids: one value per cell, nodes with the same footprint as the split octree's.
    p.block_width = 1;
    p.overlap = 0;
    p.brick_size = config.brick_size * config.split.block_width;
  }
  return p;
}

nlohmann::json build_fingerprint(const std::string& input, const VolumeInfo& info,
                                 const BuildConfig& config, const BuildPlan& plan) {
  // Size and modification time of the header and of every data file behind it.
  auto file_stamp = [](const std::string& path) {
    struct stat st {};
    const bool have = ::stat(path.c_str(), &st) == 0;
    return std::pair<int64_t, int64_t>{have ? int64_t(st.st_size) : -1, have ? int64_t(st.st_mtime) : -1};
  };
  const auto [input_bytes, input_mtime] = file_stamp(info.path);
  nlohmann::json data_files = nlohmann::json::array();
  for (const std::string& f : info.data_files) {
    if (f == info.path) continue;
    const auto [bytes, mtime] = file_stamp(f);
    data_files.push_back({{"path", f}, {"bytes", bytes}, {"mtime", mtime}});
  }
  const SplitParams& s = config.split;
  return {
      {"input", input},
      {"input_bytes", input_bytes},
      {"input_mtime", input_mtime},
      {"data_files", data_files},
      {"dims", {info.dims.x, info.dims.y, info.dims.z}},
      {"type", voxel_type_name(info.type)},
      {"value_kind", value_kind_name(config.value_kind)},
      {"reconstruction", reconstruction_name(config.reconstruction)},
      {"block_width", s.block_width},
      {"overlap", s.overlap},
      {"brick_size", config.brick_size},
      {"separation_threshold", s.separation_threshold},
      {"max_iterations", s.max_iterations},
      {"solver", s.solver == TwoMeansSolver::kExact ? "exact" : "lloyd"},
      {"min_barycentre_distance", s.min_barycentre_distance},
      {"f32_range", config.f32_range ? nlohmann::json{config.f32_range->first, config.f32_range->second}
                                     : nlohmann::json()},
      {"f32_bits", config.f32_bits},
      {"tile_width", plan.tile_width()},
  };
}

BuildReport build_octree(const VolumeReader& reader, const BuildConfig& config,
                         DatabaseWriter& database, const ProgressCallback& progress,
                         const std::filesystem::path& work_root, uint64_t memory_limit) {
  const auto start = std::chrono::steady_clock::now();
  config.validate();
  const VolumeInfo& info = reader.info();
  const BuildPlan plan(make_plan_inputs(info, config, 1, memory_limit));
  const BuildContext context{plan, config, database.header(),
                             ValueMapping::for_type(info.type, config.f32_range, config.f32_bits)};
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
  report.voxels = uint64_t(info.dims.product());
  report.input_bytes = report.voxels * voxel_type_size(info.type);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace svx
