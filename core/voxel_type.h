#pragma once
// The voxel types svx reads. Intensities and labels are held internally as unsigned 8- or
// 16-bit values ("sample values"); io/value_mapping.h maps each source type onto them.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace svx {

enum class VoxelType : uint8_t {
  kU8 = 1,
  kU16 = 2,
  kI16 = 3,
  kF32 = 4,
};

constexpr std::size_t voxel_type_size(VoxelType type) {
  switch (type) {
    case VoxelType::kU8:
      return 1;
    case VoxelType::kU16:
      return 2;
    case VoxelType::kI16:
      return 2;
    case VoxelType::kF32:
      return 4;
  }
  return 0;
}

constexpr std::string_view voxel_type_name(VoxelType type) {
  switch (type) {
    case VoxelType::kU8:
      return "u8";
    case VoxelType::kU16:
      return "u16";
    case VoxelType::kI16:
      return "i16";
    case VoxelType::kF32:
      return "f32";
  }
  return "unknown";
}

// The short names above ("u8", "u16", "i16", "f32"); InputError naming `what` (the flag or key)
// and the accepted names otherwise.
VoxelType parse_voxel_type(std::string_view name, std::string_view what);
// The synthetic scenes' sample types: u8 or u16 only.
VoxelType parse_sample_type(std::string_view name, std::string_view what);

// What the values mean: segmentation labels or measured intensities.
enum class ValueKind : uint8_t {
  kLabel = 1,
  kIntensity = 2,
};

constexpr std::string_view value_kind_name(ValueKind kind) {
  return kind == ValueKind::kLabel ? "label" : "intensity";
}
// "label" (or "labels") / "intensity" (or "intensities"); InputError naming `what` (the flag or
// key, e.g. "--kind") and the accepted names otherwise.
ValueKind parse_value_kind(std::string_view name, std::string_view what);
// As parse_value_kind, and "auto" (or empty): nullopt, the kind to be guessed from the input.
std::optional<ValueKind> parse_value_kind_or_auto(std::string_view name, std::string_view what);

enum class ByteOrder : uint8_t {
  kLittle = 0,
  kBig = 1,
};

constexpr std::string_view byte_order_name(ByteOrder order) {
  return order == ByteOrder::kBig ? "big" : "little";
}
// "little" / "big"; InputError naming `what` otherwise.
ByteOrder parse_byte_order(std::string_view name, std::string_view what);

}  // namespace svx
