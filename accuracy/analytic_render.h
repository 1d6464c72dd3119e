#pragma once
// The exact analytic render of a synth scene, the reference of the accuracy study and of the
// renderer tests: ray/shape intervals in double precision, the piecewise-constant value along
// the ray from the scene's own painter's rule, and the exact integral
// Σ c_i α_i Π_{j<i} (1 − α_j) with α_i = 1 − exp(−τ_i l_i). It shares no code with the ray
// caster except the camera's ray directions and the transfer table's values. Spheres, boxes and
// slabs only (std::logic_error otherwise).

#include <vector>

#include "render/camera.h"
#include "render/vec_math.h"
#include "synth/scene.h"

namespace svx::accuracy {

// Entry/exit of the ray o + t·d with one shape; false when it misses.
bool shape_interval(const synth::Shape& shape, synth::Vec3 o, synth::Vec3 d, double& t0,
                    double& t1);

struct ReferencePixel {
  double r = 0, g = 0, b = 0, a = 0;  // premultiplied
};

// The exact unshaded render of `scene` (volume box [0, dims · spacing], the shapes in those
// world units) with transfer table `table`.
std::vector<ReferencePixel> analytic_render(const synth::Scene& scene,
                                            const render::CameraView& cam,
                                            const std::vector<render::Rgba>& table);

// The reference in the renderer's pixel type (rounded to float).
std::vector<render::Rgba> to_rgba(const std::vector<ReferencePixel>& reference);

}  // namespace svx::accuracy
