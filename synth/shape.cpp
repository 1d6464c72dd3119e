#include "synth/shape.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace svx::synth {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

template <class... Fs>
struct Overloaded : Fs... {
  using Fs::operator()...;
};
template <class... Fs>
Overloaded(Fs...) -> Overloaded<Fs...>;

// x_extent() must never drop a voxel that the exact test would accept; rounding in the
// closed forms below is orders of magnitude smaller than this slack for coordinates up to
// 2^30 voxels, and an interval a micro-voxel too wide only costs one extra exact test.
double slack_for(double magnitude) {
  return 1e-6 + 1e-12 * std::abs(magnitude);
}

bool finite(Vec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool is_unit(Vec3 v) {
  return std::abs(dot(v, v) - 1.0) <= 1e-12;
}

// The x range where a ball of `radius` about `center` meets the line (., y, z).
std::optional<Interval> ball_x_extent(Vec3 center, double radius, double y, double z) {
  const double dy = y - center.y;
  const double dz = z - center.z;
  const double r = radius + slack_for(radius + std::abs(center.x));
  const double rest = r * r - dy * dy - dz * dz;
  if (rest < 0.0) return std::nullopt;
  const double half = std::sqrt(rest);
  return Interval{center.x - half, center.x + half};
}

}  // namespace

double signed_distance(const Shape& shape, Vec3 p) {
  return std::visit([&](const auto& s) { return signed_distance(s, p); }, shape);
}

bool contains(const Shape& shape, Vec3 p) {
  return std::visit([&](const auto& s) { return contains(s, p); }, shape);
}

Aabb bounds(const Shape& shape) {
  return std::visit(Overloaded{
                        [](const Sphere& s) {
                          const Vec3 r{s.radius, s.radius, s.radius};
                          return Aabb{s.center - r, s.center + r};
                        },
                        [](const Box& b) {
                          return Aabb{b.min, b.max};
                        },
                        [](const Slab& s) {
                          // Bounded only along an axis the normal is parallel to.
                          Aabb box{{-kInf, -kInf, -kInf}, {kInf, kInf, kInf}};
                          const double half = 0.5 * s.thickness;
                          const double lo = s.offset - half;
                          const double hi = s.offset + half;
                          if (s.normal.y == 0.0 && s.normal.z == 0.0 && s.normal.x != 0.0) {
                            box.min.x = std::min(lo / s.normal.x, hi / s.normal.x);
                            box.max.x = std::max(lo / s.normal.x, hi / s.normal.x);
                          } else if (s.normal.x == 0.0 && s.normal.z == 0.0 && s.normal.y != 0.0) {
                            box.min.y = std::min(lo / s.normal.y, hi / s.normal.y);
                            box.max.y = std::max(lo / s.normal.y, hi / s.normal.y);
                          } else if (s.normal.x == 0.0 && s.normal.y == 0.0 && s.normal.z != 0.0) {
                            box.min.z = std::min(lo / s.normal.z, hi / s.normal.z);
                            box.max.z = std::max(lo / s.normal.z, hi / s.normal.z);
                          }
                          return box;
                        },
                        [](const Torus& t) {
                          // The tube circle spans R * sqrt(1 - axis_k^2) along axis k; the tube
                          // adds r.
                          auto half = [&](double a) {
                            return t.major_radius * std::sqrt(std::max(0.0, 1.0 - a * a)) +
                                   t.minor_radius;
                          };
                          const Vec3 h{half(t.axis.x), half(t.axis.y), half(t.axis.z)};
                          return Aabb{t.center - h, t.center + h};
                        },
                        [](const Shell& s) {
                          const double outer = s.radius + 0.5 * s.thickness;
                          const Vec3 r{outer, outer, outer};
                          return Aabb{s.center - r, s.center + r};
                        },
                    },
                    shape);
}

std::optional<Interval> x_extent(const Shape& shape, double y, double z, double margin) {
  return std::visit(
      Overloaded{
          [&](const Sphere& s) { return ball_x_extent(s.center, s.radius + margin, y, z); },
          [&](const Box& b) -> std::optional<Interval> {
            const double m = margin + slack_for(std::max(std::abs(y), std::abs(z)));
            if (y < b.min.y - m || y > b.max.y + m || z < b.min.z - m || z > b.max.z + m) {
              return std::nullopt;
            }
            const double mx = margin + slack_for(std::max(std::abs(b.min.x), std::abs(b.max.x)));
            return Interval{b.min.x - mx, b.max.x + mx};
          },
          [&](const Slab& s) -> std::optional<Interval> {
            const double rest = s.normal.y * y + s.normal.z * z - s.offset;
            const double half =
                0.5 * s.thickness + margin + slack_for(std::abs(rest) + std::abs(s.offset));
            if (s.normal.x == 0.0) {
              if (std::abs(rest) > half) return std::nullopt;
              return Interval{-kInf, kInf};
            }
            // |n.x x + rest| <= half; a tiny n.x gives a huge (or infinite) range, which
            // callers clamp to the volume.
            const double a = (-half - rest) / s.normal.x;
            const double b = (half - rest) / s.normal.x;
            return Interval{std::min(a, b), std::max(a, b)};
          },
          [&](const Torus& t) -> std::optional<Interval> {
            const Aabb box = bounds(t);
            const double m = margin + slack_for(std::max(std::abs(y), std::abs(z)));
            if (y < box.min.y - m || y > box.max.y + m || z < box.min.z - m || z > box.max.z + m) {
              return std::nullopt;
            }
            // Every point of the torus lies within R + r of its centre.
            const auto ball =
                ball_x_extent(t.center, t.major_radius + t.minor_radius + margin, y, z);
            if (!ball) return std::nullopt;
            const double lo = std::max(ball->lo, box.min.x - m);
            const double hi = std::min(ball->hi, box.max.x + m);
            if (lo > hi) return std::nullopt;
            return Interval{lo, hi};
          },
          [&](const Shell& s) {
            return ball_x_extent(s.center, s.radius + 0.5 * s.thickness + margin, y, z);
          },
      },
      shape);
}

std::string_view shape_type_name(const Shape& shape) {
  return std::visit(Overloaded{
                        [](const Sphere&) { return std::string_view{"sphere"}; },
                        [](const Box&) { return std::string_view{"box"}; },
                        [](const Slab&) { return std::string_view{"slab"}; },
                        [](const Torus&) { return std::string_view{"torus"}; },
                        [](const Shell&) { return std::string_view{"shell"}; },
                    },
                    shape);
}

std::optional<ShapeProblem> check_shape(const Shape& shape) {
  using Result = std::optional<ShapeProblem>;
  auto problem = [](std::string key, std::string what) {
    return Result{ShapeProblem{key, "'" + key + "' " + what}};
  };
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  return std::visit(Overloaded{
                        [&](const Sphere& s) -> Result {
                          if (!finite(s.center))
                            return problem("center", "must be three finite numbers");
                          if (!positive(s.radius))
                            return problem("radius", "must be a positive number");
                          return std::nullopt;
                        },
                        [&](const Box& b) -> Result {
                          if (!finite(b.min)) return problem("min", "must be three finite numbers");
                          if (!finite(b.max)) return problem("max", "must be three finite numbers");
                          if (b.max.x < b.min.x || b.max.y < b.min.y || b.max.z < b.min.z) {
                            return problem("max", "must be >= 'min' on every axis");
                          }
                          return std::nullopt;
                        },
                        [&](const Slab& s) -> Result {
                          if (!finite(s.normal) || !is_unit(s.normal)) {
                            return problem("normal",
                                           "must be a unit vector of three finite numbers");
                          }
                          if (!std::isfinite(s.offset))
                            return problem("offset", "must be a finite number");
                          if (!positive(s.thickness))
                            return problem("thickness", "must be a positive number");
                          return std::nullopt;
                        },
                        [&](const Torus& t) -> Result {
                          if (!finite(t.center))
                            return problem("center", "must be three finite numbers");
                          if (!finite(t.axis) || !is_unit(t.axis)) {
                            return problem("axis", "must be a unit vector of three finite numbers");
                          }
                          if (!positive(t.major_radius)) {
                            return problem("major_radius", "must be a positive number");
                          }
                          if (!positive(t.minor_radius)) {
                            return problem("minor_radius", "must be a positive number");
                          }
                          // Beyond this the tube overlaps itself (spindle torus) and the
                          // closed-form distance is no longer exact inside.
                          if (t.minor_radius > t.major_radius) {
                            return problem("minor_radius", "must not exceed 'major_radius'");
                          }
                          return std::nullopt;
                        },
                        [&](const Shell& s) -> Result {
                          if (!finite(s.center))
                            return problem("center", "must be three finite numbers");
                          if (!positive(s.radius))
                            return problem("radius", "must be a positive number");
                          if (!positive(s.thickness))
                            return problem("thickness", "must be a positive number");
                          // Thicker than this the shell is a solid ball and |d - r| - t/2 is wrong
                          // near c.
                          if (s.thickness > 2.0 * s.radius) {
                            return problem("thickness", "must not exceed twice 'radius'");
                          }
                          return std::nullopt;
                        },
                    },
                    shape);
}

}  // namespace svx::synth
