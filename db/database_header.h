#pragma once
// The fixed description of an octree database: what volume it came from and how it was built.
// Serialised as the "header" record of docs/FORMAT.md; every field is listed there with its
// offset and size.

#include <array>
#include <cstdint>
#include <string_view>

#include "core/index3.h"
#include "core/voxel_type.h"

namespace svx {

// How the bricks reconstruct the volume: split voxels, or the plain gridded baselines.
enum class Reconstruction : uint8_t {
  kSplit = 1,    // SplitBrick records, S³ split voxels of N³ samples each
  kNearest = 2,  // GridBrick records, parent = median (intensities) / mode (labels) of 8 children
  kLinear = 3,   // GridBrick records, parent = average of 8 children
};
// The canonical names split, nearest, linear (what databases, `svx info` and svx-build print).
std::string_view reconstruction_name(Reconstruction r);
// split, nearest, linear (or trilinear, the render mode's spelling of linear); InputError naming
// `what` (the flag or key, e.g. "--reconstruction") and the accepted names otherwise.
Reconstruction parse_reconstruction(std::string_view name, std::string_view what);

struct DatabaseHeader {
  uint16_t format_major = 0;  // set by the writer (docs/FORMAT.md), checked by the reader
  uint16_t format_minor = 0;
  Index3 dims;                             // source volume size in voxels
  std::array<double, 3> spacing{1, 1, 1};  // source voxel size (any unit, e.g. mm)
  VoxelType source_type = VoxelType::kU8;
  ValueKind value_kind = ValueKind::kIntensity;
  uint8_t value_bits = 8;  // 8 or 16: width of F and B (split) or of grid values
  Reconstruction reconstruction = Reconstruction::kSplit;
  uint8_t block_width = 2;    // N: samples per split voxel edge (1 for grid pyramids)
  uint8_t overlap = 2;        // M: overlap layers used in construction at the leaves
  uint8_t inner_overlap = 0;  // M of inner levels (format 1.1; a 1.0 file used `overlap`)
  uint16_t brick_size = 32;   // S (split) or G (grid): cells per brick edge
  uint8_t depth_count = 1;    // octree levels; depth 0 = root, depth_count−1 = leaves
  // sample value v stands for source value value_offset + value_scale · v (i16 and f32 inputs),
  // except for signed labels (below)
  double value_offset = 0.0;
  double value_scale = 1.0;

  // i16 labels written by format ≥ 1.2: a sample is the label's two's-complement bit pattern
  // (label −1 is sample 65535) and value_offset is 0. Format 1.0/1.1 files offset i16 labels
  // by 32768 like intensities (value_offset −32768), which source_value() also undoes.
  bool signed_labels() const {
    return value_kind == ValueKind::kLabel && source_type == VoxelType::kI16 && value_offset == 0.0;
  }
  // The source value (the input's label or intensity) that sample value v stands for.
  double source_value(uint16_t v) const {
    return signed_labels() ? double(int16_t(v)) : value_offset + value_scale * double(v);
  }

  // Voxels of the source volume covered by one leaf cell (split voxel or grid value) per axis.
  int64_t leaf_cell_width() const { return block_width; }
  // Source voxels covered per axis by one node at `depth`.
  int64_t node_width(uint32_t depth) const {
    return int64_t(brick_size) * block_width << (depth_count - 1 - depth);
  }

  friend bool operator==(const DatabaseHeader&, const DatabaseHeader&) = default;
};

}  // namespace svx
