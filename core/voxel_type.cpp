#include "core/voxel_type.h"

#include "core/enum_names.h"

namespace svx {

namespace {
constexpr EnumName<VoxelType> kVoxelTypeNames[] = {{"u8", VoxelType::kU8},
                                                   {"u16", VoxelType::kU16},
                                                   {"i16", VoxelType::kI16},
                                                   {"f32", VoxelType::kF32}};
constexpr EnumName<VoxelType> kSampleTypeNames[] = {{"u8", VoxelType::kU8},
                                                    {"u16", VoxelType::kU16}};
constexpr EnumName<ByteOrder> kByteOrderNames[] = {{"little", ByteOrder::kLittle},
                                                   {"big", ByteOrder::kBig}};
constexpr EnumName<ValueKind> kValueKindNames[] = {{"label", ValueKind::kLabel},
                                                   {"labels", ValueKind::kLabel},
                                                   {"intensity", ValueKind::kIntensity},
                                                   {"intensities", ValueKind::kIntensity}};
}  // namespace

VoxelType parse_voxel_type(std::string_view name, std::string_view what) {
  return parse_enum(kVoxelTypeNames, name, what, "u8, u16, i16 or f32");
}

VoxelType parse_sample_type(std::string_view name, std::string_view what) {
  return parse_enum(kSampleTypeNames, name, what, "u8 or u16");
}

ByteOrder parse_byte_order(std::string_view name, std::string_view what) {
  return parse_enum(kByteOrderNames, name, what, "little or big");
}

ValueKind parse_value_kind(std::string_view name, std::string_view what) {
  return parse_enum(kValueKindNames, name, what, "label or intensity");
}

std::optional<ValueKind> parse_value_kind_or_auto(std::string_view name, std::string_view what) {
  if (name.empty() || name == "auto") return std::nullopt;
  return parse_enum(kValueKindNames, name, what, "label, intensity or auto");
}

}  // namespace svx
