#pragma once
// A point or direction in scene (world) space, in double precision. Scene space is measured in
// voxels (see synth/scene.h for the convention); doubles keep the ground truth exact to well
// below a voxel even for 2^20-voxel axes.

#include <cmath>

namespace svx::synth {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;

  constexpr double operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
  friend constexpr bool operator==(const Vec3&, const Vec3&) = default;
};

constexpr Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
constexpr Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
constexpr Vec3 operator*(Vec3 a, double s) {
  return {a.x * s, a.y * s, a.z * s};
}
constexpr double dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline double length(Vec3 a) {
  return std::sqrt(dot(a, a));
}

// Returns `v` itself when it is already unit length to within rounding, so normalising a
// normalised vector is the identity (a scene written and read back compares equal).
inline Vec3 normalized(Vec3 v) {
  const double squared = dot(v, v);
  if (std::abs(squared - 1.0) <= 4.0 * 2.220446049250313e-16) return v;
  const double norm = std::sqrt(squared);
  return {v.x / norm, v.y / norm, v.z / norm};
}

}  // namespace svx::synth
