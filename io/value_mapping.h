#pragma once
// Maps voxels as read (io/volume_reader.h, host byte order) onto svx's internal sample values:
// unsigned 8- or 16-bit numbers held in uint16_t. The mapping is affine and recorded, so any
// sample converts back to the source unit:  source = offset + scale * sample.
//
//   u8   -> 8-bit,  identity            (offset 0,      scale 1)
//   u16  -> 16-bit, identity            (offset 0,      scale 1)
//   i16  -> 16-bit, sample = v + 32768  (offset -32768, scale 1): order-preserving, lossless
//   i16 labels (for_kind with ValueKind::kLabel) -> 16-bit, sample = the two's-complement bit
//           pattern of v (0 -> 0, 700 -> 700, -1 -> 65535): a label is an identifier, so its
//           value survives exactly and label 0 stays sample 0 (background). to_source() gives
//           int16_t(sample) back; the affine fields say offset 0, scale 1 (docs/FORMAT.md §6).
//   u8 / u16 labels: the identities above.
//   f32  -> 8- or 16-bit through a declared range [lo, hi]:
//           sample = round((v - lo) / (hi - lo) * (2^bits - 1)), clamped to [0, 2^bits - 1]
//           (offset lo, scale (hi - lo) / (2^bits - 1)). A range is required: floats carry no
//           natural one, and guessing it from one slab would make slabs disagree.
// Float special values, chosen so that no input can produce an out-of-range sample:
//   NaN -> 0; +Inf -> 2^bits - 1; -Inf -> 0; values outside [lo, hi] clamp to the ends;
//   denormals are not flushed: they are ordinary tiny numbers (so with lo = 0 they map to 0,
//   and with lo < 0 < hi to the sample of 0). The arithmetic is in double, so the rounding is
//   that of the formula above, ties rounding up.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>

#include "core/voxel_type.h"

namespace svx {

struct ValueMapping {
  VoxelType source = VoxelType::kU8;
  int value_bits = 8;   // 8 or 16: the width of the sample values
  double offset = 0.0;  // source = offset + scale * sample
  double scale = 1.0;
  float range_lo = 0.0f;  // the source values mapped onto sample 0 and 2^bits - 1
  float range_hi = 255.0f;
  // i16 labels: samples are the labels' two's-complement bit patterns (see above).
  bool signed_labels = false;

  // f32_range and f32_bits (8 or 16) are used for kF32 only; InputError when a float volume
  // comes without a range, or with an empty, inverted or non-finite one.
  static ValueMapping for_type(VoxelType type,
                               std::optional<std::pair<float, float>> f32_range = std::nullopt,
                               int f32_bits = 16);
  // The mapping a build of `kind` uses: for_type, except that i16 labels keep their values
  // (signed_labels). Labels of every integer type are then stored exactly.
  static ValueMapping for_kind(VoxelType type, ValueKind kind,
                               std::optional<std::pair<float, float>> f32_range = std::nullopt,
                               int f32_bits = 16);

  uint16_t max_sample() const { return static_cast<uint16_t>((1u << value_bits) - 1u); }
  double to_source(uint16_t sample) const {
    return signed_labels ? double(int16_t(sample)) : offset + scale * sample;
  }
};

// Converts voxels (of mapping.source, host order) to samples. voxels.size() must equal
// samples.size() * voxel_type_size(mapping.source) (std::invalid_argument otherwise).
// One switch per call, then a branch-free loop the compiler vectorises.
void map_to_samples(const ValueMapping& mapping, std::span<const std::byte> voxels,
                    std::span<uint16_t> samples);

}  // namespace svx
