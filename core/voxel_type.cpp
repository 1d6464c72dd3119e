#include "core/voxel_type.h"

#include "core/enum_names.h"

namespace svx {

std::optional<VoxelType> parse_voxel_type(std::string_view name) {
  for (VoxelType type : {VoxelType::kU8, VoxelType::kU16, VoxelType::kI16, VoxelType::kF32}) {
    if (name == voxel_type_name(type)) return type;
  }
  return std::nullopt;
}

namespace {
constexpr EnumName<ValueKind> kValueKindNames[] = {{"label", ValueKind::kLabel},
                                                   {"labels", ValueKind::kLabel},
                                                   {"intensity", ValueKind::kIntensity},
                                                   {"intensities", ValueKind::kIntensity}};
}  // namespace

ValueKind parse_value_kind(std::string_view name, std::string_view what) {
  return parse_enum(kValueKindNames, name, what, "label or intensity");
}

std::optional<ValueKind> parse_value_kind_or_auto(std::string_view name, std::string_view what) {
  if (name.empty() || name == "auto") return std::nullopt;
  return parse_enum(kValueKindNames, name, what, "label, intensity or auto");
}

}  // namespace svx
