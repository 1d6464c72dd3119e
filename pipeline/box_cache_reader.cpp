#include "pipeline/box_cache_reader.h"

#include <cstring>

namespace svx {

BoxCacheReader::BoxCacheReader(const VolumeReader& base) : base_(base) {
  info_ = base.info();
}

void BoxCacheReader::load(const Box3& box) {
  data_.resize(std::size_t(box.volume()) * voxel_type_size(info_.type));
  base_.read_box(box, data_);
  cached_ = box;
}

void BoxCacheReader::read_box(const Box3& box, std::span<std::byte> dst) const {
  if (cached_.empty() || !cached_.contains(box)) {
    base_.read_box(box, dst);
    return;
  }
  const std::size_t v = voxel_type_size(info_.type);
  const Index3 c = cached_.size();
  const std::size_t row = std::size_t(box.size().x) * v;
  std::byte* out = dst.data();
  for (int64_t z = box.lo.z; z < box.hi.z; ++z) {
    for (int64_t y = box.lo.y; y < box.hi.y; ++y) {
      const std::size_t at =
          (std::size_t(z - cached_.lo.z) * std::size_t(c.y) + std::size_t(y - cached_.lo.y)) *
              std::size_t(c.x) +
          std::size_t(box.lo.x - cached_.lo.x);
      std::memcpy(out, data_.data() + at * v, row);
      out += row;
    }
  }
}

}  // namespace svx
