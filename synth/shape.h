#pragma once
// The analytic solids of a synthetic scene, each with an exact signed distance and an exact
// inside test. They are the ground truth of every accuracy figure, so both are closed-form:
//
//   sphere  {p : |p - c| <= r}
//   box     {p : lo <= p <= hi componentwise}
//   slab    {p : |n.p - offset| <= thickness/2}              (n unit length)
//   torus   {p : dist(p, circle(c, axis, R)) <= r}            (axis unit length, 0 < r <= R)
//   shell   {p : | |p - c| - r | <= thickness/2}              (0 < thickness <= 2r)
//
// Conventions:
//  * signed_distance() is the Euclidean distance to the boundary, negative inside, zero on it.
//    It is exact everywhere (not a bound): the smooth intensity model and the renderer's
//    ground truth both depend on that. The parameter limits above (r <= R for the torus,
//    thickness <= 2r for the shell) are exactly the ones under which the closed forms are exact.
//  * contains() treats every solid as CLOSED: a point exactly on the surface is inside. It is
//    evaluated without square roots where possible so that points on the surface at
//    representable coordinates (e.g. a voxel centre exactly at radius r) classify as the
//    formula says, not as rounding says. contains() is authoritative for labels; it agrees
//    with signed_distance() <= 0 except within rounding of the surface.
//  * bounds() is a conservative axis-aligned box (tight for all but the slab, which is
//    unbounded unless its normal is an axis); infinite extents are +-infinity.
//
// Shapes are plain aggregates in a std::variant, so they copy to a device as POD.

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "synth/vec3.h"

namespace svx::synth {

struct Sphere {
  Vec3 center;
  double radius = 1.0;
  friend constexpr bool operator==(const Sphere&, const Sphere&) = default;
};

struct Box {
  Vec3 min;
  Vec3 max;
  friend constexpr bool operator==(const Box&, const Box&) = default;
};

struct Slab {
  Vec3 normal{0.0, 0.0, 1.0};
  double offset = 0.0;
  double thickness = 1.0;
  friend constexpr bool operator==(const Slab&, const Slab&) = default;
};

struct Torus {
  Vec3 center;
  Vec3 axis{0.0, 0.0, 1.0};
  double major_radius = 2.0;
  double minor_radius = 1.0;
  friend constexpr bool operator==(const Torus&, const Torus&) = default;
};

struct Shell {
  Vec3 center;
  double radius = 1.0;
  // One voxel: the thinnest shell that still marks a connected surface of voxel centres.
  double thickness = 1.0;
  friend constexpr bool operator==(const Shell&, const Shell&) = default;
};

using Shape = std::variant<Sphere, Box, Slab, Torus, Shell>;

// Axis-aligned box [min, max] in scene space; components may be +-infinity.
struct Aabb {
  Vec3 min;
  Vec3 max;
  friend constexpr bool operator==(const Aabb&, const Aabb&) = default;
};

// Closed interval [lo, hi] of x coordinates; see x_extent().
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};

double signed_distance(const Shape& shape, Vec3 p);
bool contains(const Shape& shape, Vec3 p);

// The same per concrete shape, inline, so a loop over many points can dispatch once
// (std::visit outside the loop) and let the compiler inline the closed form.
inline double signed_distance(const Sphere& s, Vec3 p) {
  return length(p - s.center) - s.radius;
}
inline bool contains(const Sphere& s, Vec3 p) {
  const Vec3 d = p - s.center;
  return dot(d, d) <= s.radius * s.radius;
}

inline double signed_distance(const Box& b, Vec3 p) {
  // Per-axis distance outside the slab of that axis (negative inside it).
  const Vec3 q{std::max(b.min.x - p.x, p.x - b.max.x), std::max(b.min.y - p.y, p.y - b.max.y),
               std::max(b.min.z - p.z, p.z - b.max.z)};
  const Vec3 outside{std::max(q.x, 0.0), std::max(q.y, 0.0), std::max(q.z, 0.0)};
  const double inside = std::min(std::max(q.x, std::max(q.y, q.z)), 0.0);
  return length(outside) + inside;
}
inline bool contains(const Box& b, Vec3 p) {
  return p.x >= b.min.x && p.x <= b.max.x && p.y >= b.min.y && p.y <= b.max.y && p.z >= b.min.z &&
         p.z <= b.max.z;
}

inline double signed_distance(const Slab& s, Vec3 p) {
  return std::abs(dot(s.normal, p) - s.offset) - 0.5 * s.thickness;
}
inline bool contains(const Slab& s, Vec3 p) {
  return std::abs(dot(s.normal, p) - s.offset) <= 0.5 * s.thickness;
}

// Coordinates of d relative to the unit vector `axis`: along it, and squared distance from it.
struct AxialCoords {
  double along;
  double radial_squared;
};
inline AxialCoords axial(Vec3 d, Vec3 axis) {
  const double along = dot(d, axis);
  const Vec3 perp = d - axis * along;
  return {along, dot(perp, perp)};
}

inline double signed_distance(const Torus& t, Vec3 p) {
  const AxialCoords a = axial(p - t.center, t.axis);
  const double radial = std::sqrt(a.radial_squared) - t.major_radius;
  return std::sqrt(radial * radial + a.along * a.along) - t.minor_radius;
}
inline bool contains(const Torus& t, Vec3 p) {
  // (rho - R)^2 + h^2 <= r^2  <=>  |d|^2 + R^2 - r^2 <= 2 R rho; the left side is non-negative
  // because r <= R, so squaring both sides keeps the test root-free.
  const AxialCoords a = axial(p - t.center, t.axis);
  const double lhs = a.radial_squared + a.along * a.along + t.major_radius * t.major_radius -
                     t.minor_radius * t.minor_radius;
  return lhs * lhs <= 4.0 * t.major_radius * t.major_radius * a.radial_squared;
}

inline double signed_distance(const Shell& s, Vec3 p) {
  return std::abs(length(p - s.center) - s.radius) - 0.5 * s.thickness;
}
inline bool contains(const Shell& s, Vec3 p) {
  const Vec3 d = p - s.center;
  const double squared = dot(d, d);
  const double inner = s.radius - 0.5 * s.thickness;
  const double outer = s.radius + 0.5 * s.thickness;
  return squared >= inner * inner && squared <= outer * outer;
}
Aabb bounds(const Shape& shape);

// A conservative range of x on the line (., y, z) outside which signed_distance > margin
// (std::nullopt: the line misses the margin-inflated shape). The slab generator uses it to
// visit only the voxels of a row a shape can affect; callers still run the exact test on each
// voxel, so a loose range costs time, never accuracy. margin >= 0.
std::optional<Interval> x_extent(const Shape& shape, double y, double z, double margin);

// "sphere", "box", "slab", "torus", "shell": the `type` key of the scene file.
std::string_view shape_type_name(const Shape& shape);

// What makes a shape invalid, naming the offending parameter as the scene file spells it.
struct ShapeProblem {
  std::string key;      // e.g. "radius"
  std::string message;  // e.g. "'radius' must be a positive number"
};
// std::nullopt when every parameter is finite and within the limits listed above.
std::optional<ShapeProblem> check_shape(const Shape& shape);

}  // namespace svx::synth
