#pragma once
// A VolumeReader that serves boxes from one box read ahead of them: the leaf level reads the
// input of two vertically adjacent units (rows y and y + 1 of one layer) as one box, so the
// overlap halo between them is read once, not twice (bytes read per rank ≈ 1.1 × its own bytes
// instead of ≈ 1.13). Boxes outside the cached one go to the underlying reader.

#include <cstddef>
#include <vector>

#include "io/volume_reader.h"

namespace svx {

class BoxCacheReader final : public VolumeReader {
 public:
  explicit BoxCacheReader(const VolumeReader& base);
  // Reads `box` from the underlying reader and keeps it (replacing the previous one).
  void load(const Box3& box);
  void read_box(const Box3& box, std::span<std::byte> dst) const override;

 private:
  const VolumeReader& base_;
  Box3 cached_{};
  std::vector<std::byte> data_;
};

}  // namespace svx
