#pragma once
// A brick of S³ split voxels, held as three arrays (structure of arrays, the on-disk order
// too): plane codes, front values, back values. Index of split voxel (x, y, z) is
// x + S·(y + S·z). Values are 8- or 16-bit sample values held in uint16_t; the database stores
// them in 1 or 2 bytes according to the header's value width (6 or 8 bytes per split voxel).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/plane_codec.h"
#include "core/split_voxel.h"

namespace svx {

class SplitBrick {
 public:
  SplitBrick() = default;
  explicit SplitBrick(int size)
      : size_(size),
        plane_codes_(std::size_t(size) * size * size, 0u),
        front_(plane_codes_.size(), 0),
        back_(plane_codes_.size(), 0) {}

  int size() const { return size_; }
  std::size_t count() const { return plane_codes_.size(); }
  std::size_t index(int x, int y, int z) const {
    return std::size_t(x) + std::size_t(size_) * (std::size_t(y) + std::size_t(size_) * z);
  }

  void set(std::size_t i, uint32_t plane_code, uint16_t front, uint16_t back) {
    plane_codes_[i] = plane_code;
    front_[i] = front;
    back_[i] = back;
  }
  SplitVoxel voxel(std::size_t i) const {
    return {front_[i], back_[i], front_[i] == back_[i] ? Plane{} : decode_plane(plane_codes_[i])};
  }

  std::vector<uint32_t>& plane_codes() { return plane_codes_; }
  std::vector<uint16_t>& front() { return front_; }
  std::vector<uint16_t>& back() { return back_; }
  const std::vector<uint32_t>& plane_codes() const { return plane_codes_; }
  const std::vector<uint16_t>& front() const { return front_; }
  const std::vector<uint16_t>& back() const { return back_; }

  friend bool operator==(const SplitBrick&, const SplitBrick&) = default;

 private:
  int size_ = 0;
  std::vector<uint32_t> plane_codes_;
  std::vector<uint16_t> front_;
  std::vector<uint16_t> back_;
};

// A brick of G³ plain grid values: the nearest / linear baseline pyramids (ARCHITECTURE §2).
class GridBrick {
 public:
  GridBrick() = default;
  explicit GridBrick(int size) : size_(size), values_(std::size_t(size) * size * size, 0) {}

  int size() const { return size_; }
  std::size_t count() const { return values_.size(); }
  std::size_t index(int x, int y, int z) const {
    return std::size_t(x) + std::size_t(size_) * (std::size_t(y) + std::size_t(size_) * z);
  }
  std::vector<uint16_t>& values() { return values_; }
  const std::vector<uint16_t>& values() const { return values_; }

  friend bool operator==(const GridBrick&, const GridBrick&) = default;

 private:
  int size_ = 0;
  std::vector<uint16_t> values_;
};

}  // namespace svx
