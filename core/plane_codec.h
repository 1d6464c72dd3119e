#pragma once
// The 4-byte plane code of the split-voxel encodings (ARCHITECTURE §1, docs/FORMAT.md §4):
//
//   bits  0..9   u  octahedral normal coordinate, code 0..1022 (1023 unused)
//   bits 10..19  v  octahedral normal coordinate, code 0..1022
//   bits 20..31  w  plane offset d, code 0..4094 (4095 unused), d ∈ [-kMaxPlaneOffset, +]
//
// Codes use an odd number of levels so that 0 (and therefore every axis-aligned normal and
// d = 0) is represented exactly. |d| is clamped to kMaxPlaneOffset = √3/2, the largest |n·q|
// over the block: a clamped plane classifies every point of the block as the unclamped one
// does. The code 0 is the null plane of uniform split voxels (it decodes to some normal, but
// uniform voxels never consult it because F = B).
//
// Worst-case quantisation error (measured by tests/core/plane_codec_test.cpp): the normal is
// within kNormalErrorBoundRadians of the exact one and d within kOffsetStep / 2, so a point q
// of the block is classified as by the exact plane whenever |n·q + d| > kClassificationBound.

#include <cmath>
#include <cstdint>

#include "core/host_device.h"
#include "core/split_voxel.h"

namespace svx {

inline constexpr float kMaxPlaneOffset = 0.8660254037844386f;  // √3 / 2
inline constexpr uint32_t kNormalLevels = 1023;                // codes 0..1022
inline constexpr uint32_t kOffsetLevels = 4095;                // codes 0..4094
inline constexpr float kOffsetStep = 2.0f * kMaxPlaneOffset / float(kOffsetLevels - 1);
inline constexpr float kNormalErrorBoundRadians = 0.0031f;  // 0.18°, see the test
// |Δ(n·q + d)| ≤ |Δn|·|q|max + |Δd| ≤ 0.0031·0.866 + kOffsetStep / 2
inline constexpr float kClassificationBound = 0.0031f * 0.8660254f + 0.5f * kOffsetStep;

namespace detail {

SVX_INLINE float sign_not_zero(float v) {
  return v >= 0.0f ? 1.0f : -1.0f;
}

SVX_INLINE float dequantise_symmetric(uint32_t code, uint32_t levels) {
  const float half = float(levels - 1) * 0.5f;
  return (float(code) - half) * (1.0f / half);
}

}  // namespace detail

// Decodes a plane code into the octahedral point of its normal (not unit length: |n|₁ = 1) and
// its offset for the unit normal. The renderer uses this form: a plane test needs only the
// sign of n·q + d·|n|, so it normalises once, after the cell's scaling, not twice. The fold of
// the octahedron's lower half is a select, not a branch (the normals of neighbouring cells are
// unpredictable); the dequantisation multiplies by the step's reciprocal.
SVX_HOST_DEVICE inline Plane decode_plane_octahedral(uint32_t code) {
  const float u = detail::dequantise_symmetric(code & 0x3FFu, kNormalLevels);
  const float v = detail::dequantise_symmetric((code >> 10) & 0x3FFu, kNormalLevels);
  const float w = detail::dequantise_symmetric((code >> 20) & 0xFFFu, kOffsetLevels);
  const float z = 1.0f - std::fabs(u) - std::fabs(v);
  const float fx = (1.0f - std::fabs(v)) * detail::sign_not_zero(u);
  const float fy = (1.0f - std::fabs(u)) * detail::sign_not_zero(v);
  return Plane{z < 0.0f ? fx : u, z < 0.0f ? fy : v, z, w * kMaxPlaneOffset};
}

// Decodes a plane code into a unit normal and offset.
SVX_HOST_DEVICE inline Plane decode_plane(uint32_t code) {
  const Plane o = decode_plane_octahedral(code);
  const float inv_len = 1.0f / std::sqrt(o.nx * o.nx + o.ny * o.ny + o.nz * o.nz);
  return Plane{o.nx * inv_len, o.ny * inv_len, o.nz * inv_len, o.d};
}

SVX_HOST_DEVICE inline uint32_t pack_plane_code(uint32_t u, uint32_t v, uint32_t w) {
  return (u & 0x3FFu) | ((v & 0x3FFu) << 10) | ((w & 0xFFFu) << 20);
}

// Encodes a plane with a unit (or any non-zero) normal. The normal code is the best of the four
// octahedral neighbours (largest dot product with the exact normal), so the error bound holds
// for every direction, not only on average.
uint32_t encode_plane(const Plane& plane);

// Encodes a plane so that the given block samples (centred coordinates) fall on the same side
// as with the exact plane whenever a code in the neighbourhood of the nearest code achieves
// that; otherwise returns the code that misclassifies the fewest. `count` samples at
// positions qs[3*i .. 3*i+2].
uint32_t encode_plane_preserving(const Plane& plane, const float* qs, int count);

}  // namespace svx
