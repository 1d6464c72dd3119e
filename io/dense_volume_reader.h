#pragma once
// The reader behind every format that stores the volume as one dense array, x fastest, then y,
// then z, starting at a byte offset of a ByteSource: raw files, NRRD, NIfTI-1, MetaImage, each
// plain or (through io/inflate_index.h) gzip/zlib-compressed. The format readers only parse
// their header into a VolumeInfo and a data offset; box reading, bounds checks and byte-order
// conversion live here once.

#include <memory>

#include "io/byte_source.h"
#include "io/volume_reader.h"

namespace svx {

class DenseVolumeReader final : public VolumeReader {
 public:
  // info.dims, info.type and info.byte_order describe the array at data_offset in source.
  // Throws InputError when the dimensions are out of limits (io/volume_limits.h) or the source
  // cannot hold the array.
  DenseVolumeReader(VolumeInfo info, std::shared_ptr<const ByteSource> source,
                    uint64_t data_offset);

  // Reads contiguous runs: one read for a box spanning whole z-planes, one per z for a box of
  // full x-width, otherwise the covering span of a batch of rows (at most a few MiB) per read,
  // copied out row by row, so small boxes cost few system calls and compressed sources are
  // always read forward within a box.
  void read_box(const Box3& box, std::span<std::byte> dst) const override;
  // The source's check values (compressed data: decoded once, end to end) and that the data
  // really hold the whole array.
  void verify() const override;

  uint64_t data_offset() const { return data_offset_; }

 private:
  std::shared_ptr<const ByteSource> source_;
  uint64_t data_offset_;
};

// Throws InputError unless box is non-negative-sized and inside dims, and invalid_argument
// unless dst_size == box.volume() * element_size. Shared with the HDF5 reader.
void check_box(const VolumeInfo& info, const Box3& box, std::size_t dst_size);
// "[x0, x1) x [y0, y1) x [z0, z1)", as the readers' messages name a box.
std::string box_text(const Box3& box);

}  // namespace svx
