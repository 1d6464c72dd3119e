#pragma once
// A z-slab of the input volume held as sample values: every voxel with z in [z_begin, z_end)
// over the full x-y extent. Leaf bricks of one brick layer read their samples (and the overlap
// halo, clamped to the volume's faces) from the slab of that layer.

#include <cstdint>
#include <vector>

#include "core/index3.h"
#include "core/node_key.h"
#include "io/value_mapping.h"
#include "io/volume_reader.h"
#include "partition/octree_layout.h"
#include "pipeline/brick_samples.h"

namespace svx {

class SampleSlab {
 public:
  // Reads and maps z ∈ [z_begin, z_end) (clamped to the volume) from the reader.
  SampleSlab(const VolumeReader& reader, const ValueMapping& mapping, int64_t z_begin,
             int64_t z_end);

  int64_t z_begin() const { return z_begin_; }
  int64_t z_end() const { return z_end_; }
  uint16_t at(int64_t x, int64_t y, int64_t z) const {
    return samples_[std::size_t(x) +
                    std::size_t(dims_.x) * (std::size_t(y) + std::size_t(dims_.y) * std::size_t(z - z_begin_))];
  }
  // Counts the slab's voxels with z in [z_from, z_to) into a 256-bin histogram (value_bits 8:
  // the value; 16: the high byte).
  void add_to_histogram(int64_t z_from, int64_t z_to, int value_bits,
                        std::vector<uint64_t>& histogram) const;
  std::size_t bytes() const { return samples_.size() * sizeof(uint16_t); }

 private:
  Index3 dims_;
  int64_t z_begin_ = 0, z_end_ = 0;
  std::vector<uint16_t> samples_;
};

// Fills the padded sample grid of leaf `key` from the slab, clamping coordinates outside the
// volume to its nearest face voxel. The slab must hold the brick's z-range plus the halo.
void fill_leaf_samples(const SampleSlab& slab, const OctreeLayout& layout, const NodeKey& key,
                       const SplitParams& params, BrickSamples& samples);

}  // namespace svx
