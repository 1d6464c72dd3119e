#include "pipeline/sample_slab.h"

#include <algorithm>
#include <cstddef>

namespace svx {

SampleSlab::SampleSlab(const VolumeReader& reader, const ValueMapping& mapping, int64_t z_begin,
                       int64_t z_end)
    : dims_(reader.info().dims),
      z_begin_(std::max<int64_t>(0, z_begin)),
      z_end_(std::min(reader.info().dims.z, z_end)) {
  const Box3 box{{0, 0, z_begin_}, {dims_.x, dims_.y, z_end_}};
  samples_.resize(std::size_t(box.volume()));
  // Read and map one z-slice at a time so the raw bytes never need a second slab-sized buffer.
  const std::size_t slice = std::size_t(dims_.x) * std::size_t(dims_.y);
  std::vector<std::byte> raw(slice * voxel_type_size(reader.info().type));
  for (int64_t z = z_begin_; z < z_end_; ++z) {
    reader.read_box(Box3{{0, 0, z}, {dims_.x, dims_.y, z + 1}}, raw);
    map_to_samples(mapping, raw,
                   std::span<uint16_t>(samples_.data() + std::size_t(z - z_begin_) * slice, slice));
  }
}

void SampleSlab::add_to_histogram(int64_t z_from, int64_t z_to, int value_bits,
                                  std::vector<uint64_t>& histogram) const {
  const int shift = value_bits <= 8 ? 0 : 8;
  const std::size_t slice = std::size_t(dims_.x) * std::size_t(dims_.y);
  const std::size_t begin = std::size_t(std::max(z_from, z_begin_) - z_begin_) * slice;
  const std::size_t end = std::size_t(std::min(z_to, z_end_) - z_begin_) * slice;
  for (std::size_t i = begin; i < end; ++i) ++histogram[samples_[i] >> shift];
}

void fill_leaf_samples(const SampleSlab& slab, const OctreeLayout& layout, const NodeKey& key,
                       const SplitParams& params, BrickSamples& samples) {
  const Index3 dims = layout.dims();
  const int64_t width = layout.node_width(layout.leaf_depth());
  const Index3 origin{int64_t(key.x) * width - params.overlap, int64_t(key.y) * width - params.overlap,
                      int64_t(key.z) * width - params.overlap};
  const int e = samples.edge;
  std::vector<int64_t> xs(std::size_t(e), 0), ys(std::size_t(e), 0);
  for (int i = 0; i < e; ++i) {
    xs[std::size_t(i)] = std::clamp<int64_t>(origin.x + i, 0, dims.x - 1);
    ys[std::size_t(i)] = std::clamp<int64_t>(origin.y + i, 0, dims.y - 1);
  }
  for (int z = 0; z < e; ++z) {
    const int64_t sz = std::clamp<int64_t>(origin.z + z, 0, dims.z - 1);
    for (int y = 0; y < e; ++y) {
      uint16_t* out = &samples.at(0, y, z);
      for (int x = 0; x < e; ++x) out[x] = slab.at(xs[std::size_t(x)], ys[std::size_t(y)], sz);
    }
  }
}

}  // namespace svx
