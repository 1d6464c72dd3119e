#pragma once
// Integer grid coordinates and half-open boxes [lo, hi) of voxels. 64-bit throughout: volumes
// past 2^32 voxels are a supported case, not an overflow.

#include <algorithm>
#include <cstdint>

#include "core/host_device.h"

namespace svx {

struct Index3 {
  int64_t x = 0, y = 0, z = 0;

  SVX_HOST_DEVICE constexpr int64_t operator[](int axis) const {
    return axis == 0 ? x : (axis == 1 ? y : z);
  }
  SVX_HOST_DEVICE constexpr int64_t& operator[](int axis) {
    return axis == 0 ? x : (axis == 1 ? y : z);
  }
  // The voxel count. Computed in unsigned arithmetic, so a product past 2^63 wraps instead of
  // being undefined behaviour; dimensions from a file are checked before they get here
  // (io/volume_limits.h: checked_volume_bytes), where such a product is refused.
  SVX_HOST_DEVICE constexpr int64_t product() const {
    return static_cast<int64_t>(static_cast<uint64_t>(x) * static_cast<uint64_t>(y) *
                                static_cast<uint64_t>(z));
  }
  friend constexpr bool operator==(const Index3&, const Index3&) = default;
};

SVX_HOST_DEVICE constexpr Index3 operator+(Index3 a, Index3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
SVX_HOST_DEVICE constexpr Index3 operator-(Index3 a, Index3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
SVX_HOST_DEVICE constexpr Index3 operator*(Index3 a, int64_t s) {
  return {a.x * s, a.y * s, a.z * s};
}

// Rounds up: the number of cells of width `width` needed to cover `extent`.
SVX_HOST_DEVICE constexpr int64_t ceil_div(int64_t extent, int64_t width) {
  return (extent + width - 1) / width;
}
SVX_HOST_DEVICE constexpr Index3 ceil_div(Index3 extent, int64_t width) {
  return {ceil_div(extent.x, width), ceil_div(extent.y, width), ceil_div(extent.z, width)};
}

// Half-open box of grid cells.
struct Box3 {
  Index3 lo;
  Index3 hi;

  constexpr Index3 size() const { return hi - lo; }
  constexpr int64_t volume() const { return empty() ? 0 : size().product(); }
  constexpr bool empty() const { return hi.x <= lo.x || hi.y <= lo.y || hi.z <= lo.z; }
  constexpr bool contains(Index3 p) const {
    return p.x >= lo.x && p.x < hi.x && p.y >= lo.y && p.y < hi.y && p.z >= lo.z && p.z < hi.z;
  }
  constexpr bool contains(const Box3& b) const {
    return b.lo.x >= lo.x && b.lo.y >= lo.y && b.lo.z >= lo.z && b.hi.x <= hi.x && b.hi.y <= hi.y &&
           b.hi.z <= hi.z;
  }
  friend constexpr bool operator==(const Box3&, const Box3&) = default;
};

constexpr Box3 intersect(const Box3& a, const Box3& b) {
  return {{std::max(a.lo.x, b.lo.x), std::max(a.lo.y, b.lo.y), std::max(a.lo.z, b.lo.z)},
          {std::min(a.hi.x, b.hi.x), std::min(a.hi.y, b.hi.y), std::min(a.hi.z, b.hi.z)}};
}

}  // namespace svx
