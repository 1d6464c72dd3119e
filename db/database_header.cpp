// The header record's payload (docs/FORMAT.md §6): DatabaseHeader field by field, little-endian,
// at the offsets of db/database_format.h. Never a memcpy of the struct: its padding and the
// host's byte order must not leak into the file.

#include "db/database_header.h"

#include <fmt/format.h>

#include <bit>
#include <cmath>

#include "core/enum_names.h"
#include "core/error.h"
#include "db/database_format.h"
#include "db/database_payload.h"

namespace svx {

namespace {
constexpr EnumName<Reconstruction> kReconstructionNames[] = {
    {"split", Reconstruction::kSplit},
    {"nearest", Reconstruction::kNearest},
    {"linear", Reconstruction::kLinear},
    {"trilinear", Reconstruction::kLinear}};
}  // namespace

std::string_view reconstruction_name(Reconstruction r) {
  return enum_name(kReconstructionNames, r);
}

Reconstruction parse_reconstruction(std::string_view name, std::string_view what) {
  return parse_enum(kReconstructionNames, name, what, "split, nearest or linear (or trilinear)");
}

namespace dbformat {

namespace {

void put_f64(uint8_t* p, double v) {
  put_le64(p, std::bit_cast<uint64_t>(v));
}
double get_f64(const uint8_t* p) {
  return std::bit_cast<double>(get_le64(p));
}
void put_i64(uint8_t* p, int64_t v) {
  put_le64(p, uint64_t(v));
}
int64_t get_i64(const uint8_t* p) {
  return int64_t(get_le64(p));
}

}  // namespace

std::vector<uint8_t> encode_header_payload(const DatabaseHeader& h) {
  // The layout of the header's own minor version (1.0 payloads are still written by the tests
  // that check old files read back); reserved bytes stay 0.
  const bool v1_0 = h.format_minor == format_minor(kFormatV1_0);
  std::vector<uint8_t> out(v1_0 ? kHeaderPayloadSizeV1_0 : kHeaderPayloadSize, 0);
  uint8_t* p = out.data();
  put_le16(p + kHeaderFormatMajorOffset, h.format_major);
  put_le16(p + kHeaderFormatMinorOffset, h.format_minor);
  for (int axis = 0; axis < 3; ++axis) {
    put_i64(p + kHeaderDimsOffset + 8 * std::size_t(axis), h.dims[axis]);
    put_f64(p + kHeaderSpacingOffset + 8 * std::size_t(axis), h.spacing[std::size_t(axis)]);
  }
  p[kHeaderSourceTypeOffset] = uint8_t(h.source_type);
  p[kHeaderValueKindOffset] = uint8_t(h.value_kind);
  p[kHeaderValueBitsOffset] = h.value_bits;
  p[kHeaderReconstructionOffset] = uint8_t(h.reconstruction);
  p[kHeaderBlockWidthOffset] = h.block_width;
  p[kHeaderOverlapOffset] = h.overlap;
  put_le16(p + kHeaderBrickSizeOffset, h.brick_size);
  p[kHeaderDepthCountOffset] = h.depth_count;
  put_f64(p + kHeaderValueOffsetOffset, h.value_offset);
  put_f64(p + kHeaderValueScaleOffset, h.value_scale);
  if (!v1_0) p[kHeaderInnerOverlapOffset] = h.inner_overlap;
  return out;
}

DatabaseHeader decode_header_payload(std::span<const uint8_t> payload) {
  if (payload.size() < kHeaderPayloadSizeV1_0) {
    throw FormatError(fmt::format("header payload is {} bytes, format 1.x needs at least {}",
                                  payload.size(), kHeaderPayloadSizeV1_0));
  }
  const uint8_t* p = payload.data();
  DatabaseHeader h;
  h.format_major = get_le16(p + kHeaderFormatMajorOffset);
  h.format_minor = get_le16(p + kHeaderFormatMinorOffset);
  // 1.0 fixes the size at 88 bytes, 1.1 appends 8; later minors may append more, which this
  // reader skips.
  if (h.format_minor == format_minor(kFormatV1_0) && payload.size() != kHeaderPayloadSizeV1_0) {
    throw FormatError(fmt::format("header payload is {} bytes, format 1.0 defines exactly {}",
                                  payload.size(), kHeaderPayloadSizeV1_0));
  }
  if (h.format_minor >= format_minor(kFormatV1_1) && payload.size() < kHeaderPayloadSize) {
    throw FormatError(fmt::format("header payload is {} bytes, format 1.{} needs at least {}",
                                  payload.size(), h.format_minor, kHeaderPayloadSize));
  }
  for (int axis = 0; axis < 3; ++axis) {
    h.dims[axis] = get_i64(p + kHeaderDimsOffset + 8 * std::size_t(axis));
    h.spacing[std::size_t(axis)] = get_f64(p + kHeaderSpacingOffset + 8 * std::size_t(axis));
  }
  h.source_type = VoxelType(p[kHeaderSourceTypeOffset]);
  h.value_kind = ValueKind(p[kHeaderValueKindOffset]);
  h.value_bits = p[kHeaderValueBitsOffset];
  h.reconstruction = Reconstruction(p[kHeaderReconstructionOffset]);
  h.block_width = p[kHeaderBlockWidthOffset];
  h.overlap = p[kHeaderOverlapOffset];
  h.brick_size = get_le16(p + kHeaderBrickSizeOffset);
  h.depth_count = p[kHeaderDepthCountOffset];
  h.value_offset = get_f64(p + kHeaderValueOffsetOffset);
  h.value_scale = get_f64(p + kHeaderValueScaleOffset);
  // Format 1.0 builds used the leaf overlap at every level.
  h.inner_overlap =
      h.format_minor >= format_minor(kFormatV1_1) ? p[kHeaderInnerOverlapOffset] : h.overlap;
  return h;
}

std::optional<std::string> header_problem(const DatabaseHeader& h) {
  if (!is_known_major(h.format_major)) {
    return fmt::format("unknown format major version {}.{} (this svx reads major version {})",
                       h.format_major, h.format_minor, format_major(kFormatCurrent));
  }
  if (h.dims.x <= 0 || h.dims.y <= 0 || h.dims.z <= 0) {
    return fmt::format("volume dimensions {}×{}×{} are not positive", h.dims.x, h.dims.y, h.dims.z);
  }
  for (double s : h.spacing) {
    if (!std::isfinite(s) || s <= 0) return fmt::format("voxel spacing {} is not positive", s);
  }
  if (voxel_type_size(h.source_type) == 0) {
    return fmt::format("unknown source voxel type {}", unsigned(h.source_type));
  }
  if (h.value_kind != ValueKind::kLabel && h.value_kind != ValueKind::kIntensity) {
    return fmt::format("unknown value kind {}", unsigned(h.value_kind));
  }
  if (h.value_bits != 8 && h.value_bits != 16) {
    return fmt::format("value width {} bits is neither 8 nor 16", unsigned(h.value_bits));
  }
  if (reconstruction_name(h.reconstruction) == "unknown") {
    return fmt::format("unknown reconstruction {}", unsigned(h.reconstruction));
  }
  if (h.block_width == 0) return std::string("block width N is 0");
  if (h.brick_size == 0 || h.brick_size > kMaxBrickSize) {
    return fmt::format("brick size {} is outside 1..{}", h.brick_size, kMaxBrickSize);
  }
  if (h.depth_count == 0 || h.depth_count > kMaxDepthCount) {
    return fmt::format("depth count {} is outside 1..{}", unsigned(h.depth_count), kMaxDepthCount);
  }
  if (!std::isfinite(h.value_offset) || !std::isfinite(h.value_scale) || h.value_scale == 0) {
    return fmt::format("value mapping offset {} scale {} is not finite and invertible",
                       h.value_offset, h.value_scale);
  }
  return std::nullopt;
}

}  // namespace dbformat
}  // namespace svx
