#pragma once
// The brick pool of a render backend: `slots` bricks of S³ cells, slot-major, in whatever
// memory the buffer policy owns (NanoVDB's buffer-policy pattern). Split pools keep the on-disk
// structure of arrays — plane codes, F, B — grid pools one value per cell; both keep each
// brick's macro-cell value ranges (render/macro_ranges.h) for empty-space skipping. One class for
// both backends; only the buffer differs:
//
//   render/host_buffer.h         HostBuffer<T>:   host memory (the CPU backend)
//   render/cuda/device_buffer.cuh DeviceBuffer<T>: device memory (the CUDA backend)
//
// A buffer policy B<T> provides resize(n, what) (contents undefined afterwards), upload(src, n,
// offset, what) (host → buffer) and data(). C++17, so the CUDA translation unit uses it too.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "render/frame_view.h"
#include "render/macro_ranges.h"

namespace svx::render {

// Bytes one slot holds: split cells a u32 plane code, u16 F and u16 B; grid cells one u16; and
// each macro cell a (min, max) pair of u16.
inline uint64_t pool_slot_bytes(int brick_size, bool split) {
  const uint64_t cells = uint64_t(brick_size) * uint64_t(brick_size) * uint64_t(brick_size);
  const uint64_t e = uint64_t(range_edge(brick_size));
  return cells * (split ? 8u : 2u) + e * e * e * 4u;
}

template <template <typename> class Buffer>
class BrickPool {
 public:
  void allocate(uint32_t slots, int brick_size, bool split) {
    brick_size_ = brick_size;
    cells_ = uint64_t(brick_size) * uint64_t(brick_size) * uint64_t(brick_size);
    range_edge_ = uint32_t(range_edge(brick_size));
    ranges_ = uint64_t(range_edge_) * range_edge_ * range_edge_;
    const std::size_t n = std::size_t(slots) * cells_;
    codes_.resize(split ? n : 0, "brick pool (plane codes)");
    front_.resize(split ? n : 0, "brick pool (front values)");
    back_.resize(split ? n : 0, "brick pool (back values)");
    grid_.resize(split ? 0 : n, "brick pool (grid values)");
    macro_ranges_.resize(std::size_t(slots) * ranges_ * 2, "brick pool (macro-cell ranges)");
  }
  // Both uploads take the brick's macro-cell ranges beside it (2 × range_edge³ values, from
  // split_ranges / grid_ranges: the brick loader's threads compute them, not the render thread).
  void upload_split(uint32_t slot, const uint32_t* codes, const uint16_t* front,
                    const uint16_t* back, const uint16_t* ranges) {
    const std::size_t o = std::size_t(slot) * cells_;
    codes_.upload(codes, cells_, o, "brick upload (plane codes)");
    front_.upload(front, cells_, o, "brick upload (front values)");
    back_.upload(back, cells_, o, "brick upload (back values)");
    upload_ranges(slot, ranges);
  }
  void upload_grid(uint32_t slot, const uint16_t* values, const uint16_t* ranges) {
    grid_.upload(values, cells_, std::size_t(slot) * cells_, "brick upload (grid values)");
    upload_ranges(slot, ranges);
  }
  BrickPoolView view() const {
    return {codes_.data(),        front_.data(), back_.data(), grid_.data(),
            macro_ranges_.data(), cells_,        ranges_,      range_edge_};
  }

 private:
  void upload_ranges(uint32_t slot, const uint16_t* ranges) {
    const std::size_t n = std::size_t(ranges_) * 2;
    macro_ranges_.upload(ranges, n, std::size_t(slot) * n, "brick upload (macro-cell ranges)");
  }

  int brick_size_ = 0;
  uint64_t cells_ = 0;
  uint64_t ranges_ = 0;  // macro cells a slot
  uint32_t range_edge_ = 0;
  Buffer<uint32_t> codes_;
  Buffer<uint16_t> front_, back_, grid_, macro_ranges_;
};

}  // namespace svx::render
