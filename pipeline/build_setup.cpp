#include "pipeline/build_setup.h"

#include <sys/stat.h>

#include "core/error.h"
#include "core/split_names.h"
#include "io/value_mapping.h"
#include "pipeline/unit_file.h"

namespace svx {

DatabaseHeader make_database_header(const VolumeInfo& info, const BuildConfig& config) {
  config.validate();
  const ValueMapping mapping =
      ValueMapping::for_kind(info.type, config.value_kind, config.f32_range, config.f32_bits);
  const PlanInputs p = make_plan_inputs(info, config, 0);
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
  h.inner_overlap = uint8_t(p.inner_overlap);
  h.brick_size = uint16_t(p.brick_size);
  h.depth_count = uint8_t(layout.depth_count());
  h.value_offset = mapping.offset;
  h.value_scale = mapping.scale;
  return h;
}

PlanInputs make_plan_inputs(const VolumeInfo& info, const BuildConfig& config,
                            uint64_t memory_limit) {
  PlanInputs p;
  p.dims = info.dims;
  p.value_bytes = int(voxel_type_size(info.type));
  p.memory_limit = memory_limit;
  if (config.reconstruction == Reconstruction::kSplit) {
    p.block_width = config.split.block_width;
    p.overlap = config.split.overlap;
    p.inner_overlap = config.resolved_inner_overlap();
    p.brick_size = config.brick_size;
  } else {
    // Grid pyramids: one value per cell, nodes with the same footprint as the split octree's.
    p.block_width = 1;
    p.overlap = 0;
    p.inner_overlap = 0;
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
    return std::pair<int64_t, int64_t>{have ? int64_t(st.st_size) : -1,
                                       have ? int64_t(st.st_mtime) : -1};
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
      // The construction's overlap per axis follows the spacing (world_overlap).
      {"spacing", {info.spacing[0], info.spacing[1], info.spacing[2]}},
      {"type", voxel_type_name(info.type)},
      {"value_kind", value_kind_name(config.value_kind)},
      {"reconstruction", reconstruction_name(config.reconstruction)},
      {"block_width", s.block_width},
      {"overlap", s.overlap},
      {"inner_overlap", config.resolved_inner_overlap()},
      {"brick_size", config.brick_size},
      {"separation_threshold", s.separation_threshold},
      {"max_iterations", s.max_iterations},
      {"solver", solver_name(s.solver)},
      {"min_barycentre_distance", s.min_barycentre_distance},
      {"construction", split_choice_name(s.choice)},
      {"inner_construction", split_choice_name(s.inner_choice)},
      {"split_margin", s.split_margin},
      {"inner_side_values", split_values_name(s.inner_side_values)},
      {"partial_volume", s.partial_volume},
      {"inner_resample", inner_resample_name(s.inner_resample)},
      {"f32_range", config.f32_range
                        ? nlohmann::json{config.f32_range->first, config.f32_range->second}
                        : nlohmann::json()},
      {"f32_bits", config.f32_bits},
      {"tile_width", plan.tile_width()},
      // Checkpoints of another unit file version (and, with version 2, i16 labels' sample
      // mapping) are not this build's.
      {"unit_file_version", kUnitFileVersion},
  };
}

}  // namespace svx
