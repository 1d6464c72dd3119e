#include "core/voxel_type.h"

namespace svx {

std::optional<VoxelType> parse_voxel_type(std::string_view name) {
  for (VoxelType type : {VoxelType::kU8, VoxelType::kU16, VoxelType::kI16, VoxelType::kF32}) {
    if (name == voxel_type_name(type)) return type;
  }
  return std::nullopt;
}

std::optional<ValueKind> parse_value_kind(std::string_view name) {
  if (name == "label" || name == "labels") return ValueKind::kLabel;
  if (name == "intensity" || name == "intensities") return ValueKind::kIntensity;
  return std::nullopt;
}

}  // namespace svx
