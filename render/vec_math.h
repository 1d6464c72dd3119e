#pragma once
// Single-precision 3-vectors and RGBA for the per-ray code (host and device, C++17). The
// renderer's world space is the source volume in physical units: voxel (i, j, k) is the box
// [i, i+1]·spacing_x × … (synth/scene.h's voxel convention scaled by the header's spacing).

#include <cmath>

#include "core/host_device.h"

namespace svx::render {

struct Float3 {
  float x = 0.0f, y = 0.0f, z = 0.0f;
  SVX_INLINE float operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
  SVX_INLINE float& operator[](int a) { return a == 0 ? x : (a == 1 ? y : z); }
};

SVX_INLINE Float3 operator+(Float3 a, Float3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
SVX_INLINE Float3 operator-(Float3 a, Float3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
SVX_INLINE Float3 operator*(Float3 a, float s) {
  return {a.x * s, a.y * s, a.z * s};
}
SVX_INLINE Float3 operator*(Float3 a, Float3 b) {
  return {a.x * b.x, a.y * b.y, a.z * b.z};
}
SVX_INLINE float dot(Float3 a, Float3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
SVX_INLINE Float3 cross(Float3 a, Float3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
SVX_INLINE float length(Float3 a) {
  return std::sqrt(dot(a, a));
}
SVX_INLINE Float3 normalize(Float3 a) {
  const float l = length(a);
  return l > 0.0f ? a * (1.0f / l) : a;
}
// fminf / fmaxf with the C library's results — the first operand where it is smaller (larger)
// or where the second is NaN, else the second — but inline on the host: without
// -ffinite-math-only GCC calls libm for them, a function call per DDA step in the CPU backend.
// The device keeps CUDA's intrinsics.
SVX_INLINE float min_f(float a, float b) {
#ifdef __CUDA_ARCH__
  return fminf(a, b);
#else
  return (a < b || b != b) ? a : b;
#endif
}
SVX_INLINE float max_f(float a, float b) {
#ifdef __CUDA_ARCH__
  return fmaxf(a, b);
#else
  return (a > b || b != b) ? a : b;
#endif
}
SVX_INLINE float min3(float a, float b, float c) {
  return min_f(a, min_f(b, c));
}
SVX_INLINE float max3(float a, float b, float c) {
  return max_f(a, max_f(b, c));
}
SVX_INLINE float clampf(float v, float lo, float hi) {
  return min_f(max_f(v, lo), hi);
}

// Premultiplied RGBA: (r, g, b) already weighted by opacity, a = accumulated opacity.
struct Rgba {
  float r = 0.0f, g = 0.0f, b = 0.0f, a = 0.0f;
};

struct Ray {
  Float3 origin;
  Float3 dir;  // unit length, so t is a distance in world units
};

}  // namespace svx::render
