#include "io/dense_volume_reader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "core/error.h"
#include "io/byte_order.h"
#include "io/volume_limits.h"

namespace svx {
namespace {

// Largest covering span read into scratch for a batch of partial rows.
constexpr uint64_t kMaxSpanBytes = 4ull << 20;

}  // namespace

std::string box_text(const Box3& b) {
  return fmt::format("[{}, {}) x [{}, {}) x [{}, {})", b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z,
                     b.hi.z);
}

void check_box(const VolumeInfo& info, const Box3& box, std::size_t dst_size) {
  const Box3 whole{{0, 0, 0}, info.dims};
  const Index3 s = box.size();
  if (s.x < 0 || s.y < 0 || s.z < 0 || !whole.contains(box)) {
    throw InputError(
        describe(info.path, fmt::format("box {} is outside the volume {}x{}x{}", box_text(box),
                                        info.dims.x, info.dims.y, info.dims.z)));
  }
  const uint64_t expected = static_cast<uint64_t>(box.volume()) * voxel_type_size(info.type);
  if (dst_size != expected) {
    throw std::invalid_argument(
        fmt::format("{}: read_box of {}: destination holds {} bytes, expected {}", info.path,
                    box_text(box), dst_size, expected));
  }
}

DenseVolumeReader::DenseVolumeReader(VolumeInfo info, std::shared_ptr<const ByteSource> source,
                                     uint64_t data_offset)
    : source_(std::move(source)), data_offset_(data_offset) {
  info_ = std::move(info);
  // Every format reader has checked its header already; this is the last line of defence, for
  // the sizes together: no box read may reach past what the source can hold.
  const uint64_t bytes = checked_volume_bytes(info_.path, info_.dims, info_.type);
  check_bytes_available(
      source_->path(), data_offset_, bytes, source_->max_size(),
      info_.compressed ? "the compressed data can expand to at most" : "file has");
}

void DenseVolumeReader::verify() const {
  source_->verify();
  const uint64_t bytes = checked_volume_bytes(info_.path, info_.dims, info_.type);
  check_bytes_available(source_->path(), data_offset_, bytes, source_->max_size(),
                        "the compressed data decode to");
}

void DenseVolumeReader::read_box(const Box3& box, std::span<std::byte> dst) const {
  check_box(info_, box, dst.size());
  if (box.empty()) return;

  const uint64_t esize = voxel_type_size(info_.type);
  const auto nx = static_cast<uint64_t>(info_.dims.x);
  const auto ny = static_cast<uint64_t>(info_.dims.y);
  const Index3 s = box.size();
  const auto sx = static_cast<uint64_t>(s.x);
  const auto sy = static_cast<uint64_t>(s.y);
  const auto sz = static_cast<uint64_t>(s.z);
  const uint64_t row_bytes = sx * esize;
  auto offset_of = [&](int64_t x, int64_t y, int64_t z) {
    return data_offset_ + ((static_cast<uint64_t>(z) * ny + static_cast<uint64_t>(y)) * nx +
                           static_cast<uint64_t>(x)) *
                              esize;
  };

  if (sx == nx && sy == ny) {
    // Whole z-planes are one contiguous run.
    source_->read_at(offset_of(0, 0, box.lo.z), dst);
  } else if (sx == nx) {
    const uint64_t plane = sy * row_bytes;
    for (uint64_t k = 0; k < sz; ++k) {
      source_->read_at(offset_of(0, box.lo.y, box.lo.z + static_cast<int64_t>(k)),
                       dst.subspan(k * plane, plane));
    }
  } else {
    // Partial rows: read the covering span of up to `batch` rows at once (the gaps between
    // rows are wasted, but one read of a few MiB beats thousands of tiny ones), or each row
    // straight into dst when rows are long.
    const uint64_t stride = nx * esize;
    const uint64_t batch =
        row_bytes >= kMaxSpanBytes ? 1 : std::clamp<uint64_t>(kMaxSpanBytes / stride, 1, sy);
    std::vector<std::byte> scratch;
    std::size_t out = 0;
    for (uint64_t k = 0; k < sz; ++k) {
      const int64_t z = box.lo.z + static_cast<int64_t>(k);
      for (uint64_t j = 0; j < sy; j += batch) {
        const uint64_t rows = std::min(batch, sy - j);
        const int64_t y = box.lo.y + static_cast<int64_t>(j);
        if (rows == 1) {
          source_->read_at(offset_of(box.lo.x, y, z), dst.subspan(out, row_bytes));
          out += row_bytes;
          continue;
        }
        const uint64_t span = (rows - 1) * stride + row_bytes;
        scratch.resize(span);
        source_->read_at(offset_of(box.lo.x, y, z), scratch);
        for (uint64_t r = 0; r < rows; ++r) {
          std::memcpy(dst.data() + out, scratch.data() + r * stride, row_bytes);
          out += row_bytes;
        }
      }
    }
  }
  to_host_order(dst, esize, info_.byte_order);
}

}  // namespace svx
