#include "io/value_mapping.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/error.h"

namespace svx {
namespace {

void map_u8(const std::byte* in, uint16_t* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = std::to_integer<uint16_t>(in[i]);
}

void map_u16(const std::byte* in, uint16_t* out, std::size_t n) {
  std::memcpy(out, in, n * sizeof(uint16_t));
}

void map_i16(const std::byte* in, uint16_t* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    uint16_t v;
    std::memcpy(&v, in + 2 * i, 2);
    // Two's complement: adding 32768 modulo 2^16 is flipping the sign bit.
    out[i] = static_cast<uint16_t>(v ^ 0x8000u);
  }
}

void map_f32(const std::byte* in, uint16_t* out, std::size_t n, double lo, double width,
             double max) {
  for (std::size_t i = 0; i < n; ++i) {
    float v;
    std::memcpy(&v, in + 4 * i, 4);
    // Exactly the documented formula (divide, then scale): a precomputed reciprocal would move
    // exact ties such as the middle of the range by one ulp and round them down.
    double t = (static_cast<double>(v) - lo) / width * max;
    // Written so NaN fails both comparisons' "keep" side: NaN -> 0 (the first select), and the
    // selects compile to maxsd/minsd without branches.
    t = t > 0.0 ? t : 0.0;
    t = t < max ? t : max;
    out[i] = static_cast<uint16_t>(t + 0.5);
  }
}

}  // namespace

ValueMapping ValueMapping::for_type(VoxelType type,
                                    std::optional<std::pair<float, float>> f32_range,
                                    int f32_bits) {
  ValueMapping m;
  m.source = type;
  switch (type) {
    case VoxelType::kU8:
      m.value_bits = 8;
      m.range_lo = 0.0f;
      m.range_hi = 255.0f;
      return m;
    case VoxelType::kU16:
      m.value_bits = 16;
      m.range_lo = 0.0f;
      m.range_hi = 65535.0f;
      return m;
    case VoxelType::kI16:
      m.value_bits = 16;
      m.offset = -32768.0;
      m.range_lo = -32768.0f;
      m.range_hi = 32767.0f;
      return m;
    case VoxelType::kF32:
      break;
  }
  if (!f32_range) {
    throw InputError(
        "f32 volume: a value range [lo, hi] is required to map floats onto 8- or "
        "16-bit samples (none was given)");
  }
  if (f32_bits != 8 && f32_bits != 16) {
    throw InputError(
        fmt::format("f32 volume: sample width must be 8 or 16 bits, not {}", f32_bits));
  }
  const auto [lo, hi] = *f32_range;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
    throw InputError(
        fmt::format("f32 volume: value range [{}, {}] must be finite with lo < hi", lo, hi));
  }
  m.value_bits = f32_bits;
  m.range_lo = lo;
  m.range_hi = hi;
  m.offset = lo;
  m.scale = (static_cast<double>(hi) - static_cast<double>(lo)) / m.max_sample();
  return m;
}

ValueMapping ValueMapping::for_kind(VoxelType type, ValueKind kind,
                                    std::optional<std::pair<float, float>> f32_range,
                                    int f32_bits) {
  ValueMapping m = for_type(type, f32_range, f32_bits);
  if (kind == ValueKind::kLabel && type == VoxelType::kI16) {
    m.offset = 0.0;
    m.signed_labels = true;
  }
  return m;
}

void map_to_samples(const ValueMapping& mapping, std::span<const std::byte> voxels,
                    std::span<uint16_t> samples) {
  const std::size_t n = samples.size();
  if (voxels.size() != n * voxel_type_size(mapping.source)) {
    throw std::invalid_argument(fmt::format("map_to_samples: {} bytes of {} voxels for {} samples",
                                            voxels.size(), voxel_type_name(mapping.source), n));
  }
  if (n == 0) return;
  switch (mapping.source) {
    case VoxelType::kU8:
      map_u8(voxels.data(), samples.data(), n);
      return;
    case VoxelType::kU16:
      map_u16(voxels.data(), samples.data(), n);
      return;
    case VoxelType::kI16:
      if (mapping.signed_labels) {
        map_u16(voxels.data(), samples.data(), n);  // the bit pattern, unchanged
      } else {
        map_i16(voxels.data(), samples.data(), n);
      }
      return;
    case VoxelType::kF32: {
      const double lo = mapping.range_lo;
      const double max = mapping.max_sample();
      const double width = static_cast<double>(mapping.range_hi) - lo;
      map_f32(voxels.data(), samples.data(), n, lo, width, max);
      return;
    }
  }
}

}  // namespace svx
