#pragma once
// A synthetic scene: a volume grid plus an ordered list of analytic shapes with values. It is
// the exact ground truth of the accuracy study: the generator, the renderer's reference
// surfaces and the exact ray integrals all evaluate the same Scene.
//
// COORDINATE CONVENTION. World units are voxels. Voxel (i, j, k) is the unit cube
// [i, i+1] x [j, j+1] x [k, k+1]; its centre, where it is sampled, is (i+0.5, j+0.5, k+0.5).
// The volume spans [0, dims.x] x [0, dims.y] x [0, dims.z]. x varies fastest on disk.
//
// COMPOSITION (painter's order: later shapes override earlier ones).
//  * Labels, and intensities with smooth_width == 0: a point takes the value of the LAST shape
//    that contains it (shapes are closed, see synth/shape.h), else `background`. Voxels are
//    point-sampled at their centres: exact, no antialiasing.
//  * Intensities with smooth_width = w > 0: value = background, then for each shape in order
//        value = lerp(value, shape.value, coverage),
//        coverage = clamp(0.5 - sd / (2 w), 0, 1)
//    with sd the shape's exact signed distance. The ramp is linear over a band of width 2w
//    centred on the surface (coverage 0.5 exactly on it).
//  * Gradients (intensity only): a shape's value, and the background, may vary linearly,
//        value(p) = value + gradient · (p − volume centre)
//    (`gradient` per world unit; the volume centre is dims·spacing / 2): the soft ramps of real
//    CT and MRI. Shapes then paint this field instead of a constant.
//  * Spacing: voxel (i, j, k) is sampled at ((i+0.5)·sx, (j+0.5)·sy, (k+0.5)·sz), shapes and
//    smooth_width are in world units, and the header says the spacing (anisotropic CT).
//  * Then (intensity only) noise: value += noise_sigma * gaussian_noise(seed, i, j, k), see
//    synth/noise.h. The stored sample is round-half-up(value) clamped to [0, max of type].

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/index3.h"
#include "core/voxel_type.h"
#include "synth/shape.h"

namespace svx::synth {

struct SceneShape {
  Shape shape;
  // Label or intensity in sample units; labels are integers.
  double value = 1.0;
  Vec3 gradient{};  // intensity only: value change per world unit, about the volume centre
  friend bool operator==(const SceneShape&, const SceneShape&) = default;
};

// What makes a scene invalid. `shape` is the 0-based index into Scene::shapes, or -1 for a
// [volume] parameter; `key` is the scene-file key (so the reader can point at its line).
struct SceneProblem {
  int shape = -1;
  std::string key;
  std::string message;
};

struct Scene {
  Index3 dims{1, 1, 1};
  ValueKind kind = ValueKind::kLabel;
  VoxelType type = VoxelType::kU8;  // kU8 or kU16
  double background = 0.0;
  std::vector<SceneShape> shapes;
  double smooth_width = 0.0;  // voxels; intensity only, 0 = sharp
  double noise_sigma = 0.0;   // sample units; intensity only, 0 = none
  uint64_t seed = 1;
  Vec3 spacing{1.0, 1.0, 1.0};  // world size of a voxel per axis
  Vec3 background_gradient{};   // intensity only, like SceneShape::gradient

  // The centre of voxel (i, j, k) in world units.
  Vec3 sample_point(int64_t i, int64_t j, int64_t k) const {
    return {(static_cast<double>(i) + 0.5) * spacing.x, (static_cast<double>(j) + 0.5) * spacing.y,
            (static_cast<double>(k) + 0.5) * spacing.z};
  }
  Vec3 center() const {
    return {0.5 * static_cast<double>(dims.x) * spacing.x,
            0.5 * static_cast<double>(dims.y) * spacing.y,
            0.5 * static_cast<double>(dims.z) * spacing.z};
  }
  // A shape's value (or the background's) at p, gradient included.
  double shape_value(const SceneShape& s, Vec3 p) const {
    return s.gradient == Vec3{} ? s.value : s.value + dot(s.gradient, p - center());
  }
  double background_at(Vec3 p) const {
    return background_gradient == Vec3{} ? background
                                         : background + dot(background_gradient, p - center());
  }
  bool has_gradients() const;
  bool unit_spacing() const { return spacing == Vec3{1.0, 1.0, 1.0}; }

  // The continuous value at a world point, before noise and rounding.
  double value_at(Vec3 p) const;
  double value_at(double x, double y, double z) const { return value_at(Vec3{x, y, z}); }

  // The exact sample the generator stores for voxel (i, j, k).
  uint16_t voxel(int64_t i, int64_t j, int64_t k) const;

  // Index of the last shape containing p, or -1 for background: the label-truth at p.
  int shape_index_at(Vec3 p) const;

  // 255 or 65535.
  uint16_t max_value() const;
  bool smooth() const { return kind == ValueKind::kIntensity && smooth_width > 0.0; }
  bool noisy() const { return kind == ValueKind::kIntensity && noise_sigma > 0.0; }

  std::optional<SceneProblem> check() const;
  // Throws svx::InputError with check()'s message, prefixed by `source` (a file name, or
  // "preset NAME").
  void validate(const std::string& source) const;

  friend bool operator==(const Scene&, const Scene&) = default;
};

// The centre of voxel (i, j, k).
inline Vec3 voxel_center(int64_t i, int64_t j, int64_t k) {
  return {static_cast<double>(i) + 0.5, static_cast<double>(j) + 0.5, static_cast<double>(k) + 0.5};
}

// The pieces of the composition rule, shared by Scene and the generator so both produce the
// same bits.
inline double smooth_coverage(double signed_distance, double smooth_width) {
  const double c = 0.5 - signed_distance / (2.0 * smooth_width);
  return c < 0.0 ? 0.0 : (c > 1.0 ? 1.0 : c);
}
// Written so coverage 0 returns `value` bit-for-bit: voxels a shape cannot reach are skipped.
inline double blend(double value, double shape_value, double coverage) {
  return value + (shape_value - value) * coverage;
}
// Round half up, clamp to [0, max]; NaN maps to 0.
inline uint16_t quantize(double value, uint16_t max) {
  if (!(value > 0.0)) return 0;
  const double rounded = std::floor(value + 0.5);
  return rounded >= max ? max : static_cast<uint16_t>(rounded);
}

}  // namespace svx::synth
