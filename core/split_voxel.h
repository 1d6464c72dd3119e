#pragma once
// The split-voxel primitive (ARCHITECTURE §1): two values, front F and back B, and an oriented
// feature plane n·q + d = 0 in block-local centred coordinates. A split voxel represents an
// N³ block; its local coordinate q spans [-0.5, 0.5]³, the block centre is q = 0, and a voxel
// (sample) i ∈ [0, N) of the block has its centre at q = (i + 0.5) / N − 0.5 on each axis.
// q is on the F side when n·q + d > 0. A uniform split voxel has F = B and a null plane.

#include <cstdint>

#include "core/host_device.h"

namespace svx {

struct Plane {
  float nx = 0.0f, ny = 0.0f, nz = 0.0f;  // unit normal pointing into F (null for uniform)
  float d = 0.0f;                         // offset: n·q + d = 0 on the plane

  SVX_HOST_DEVICE constexpr float signed_distance(float qx, float qy, float qz) const {
    return nx * qx + ny * qy + nz * qz + d;
  }
};

struct SplitVoxel {
  uint16_t front = 0;  // F: value on the positive side of the plane
  uint16_t back = 0;   // B: value on the negative side
  Plane plane;

  SVX_HOST_DEVICE constexpr bool is_uniform() const { return front == back; }

  // The sharp value at block-local point q: F if n·q + d > 0, else B. Never interpolated.
  SVX_HOST_DEVICE constexpr uint16_t sharp_value(float qx, float qy, float qz) const {
    return plane.signed_distance(qx, qy, qz) > 0.0f ? front : back;
  }

  static constexpr SplitVoxel uniform(uint16_t value) { return {value, value, Plane{}}; }
};

}  // namespace svx
