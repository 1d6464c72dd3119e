#pragma once
// The analytic scenes, transfer functions and camera of the accuracy study (docs/ACCURACY.md).
// Geometry is a fixed fraction of the volume size D, offset from the voxel grid, and the shapes
// are disjoint, so the union of their surfaces is exactly the set of material interfaces (the
// plane metrics rely on it) and every surface has a closed-form ray interval
// (accuracy/analytic_render.h renders them exactly):
//
//   sphere  centre (0.32, 0.35, 0.40)·D + 0.13, radius 0.20·D
//   box     [0.58, 0.15, 0.20]·D + 0.37 .. [0.85, 0.45, 0.60]·D + 0.37
//   slab    normal (0.3, 0.5, 1)/‖·‖ through (0.60, 0.78, 0.70)·D, thickness 0.12·D
//
// labels:    sphere 1, box 3, slab 5 over background 0 — the gaps 2 and 4 are the guard values
//            every interpolation between two labels passes through;
// intensity: background 20, sphere 200, box 120, slab 80, sharp (smooth_width 0), Gaussian noise
//            σ = `noise` (default 6); the ground truth is the noise-free scene.

#include <cstdint>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/transfer_function.h"
#include "synth/scene.h"

namespace svx::accuracy {

synth::Scene accuracy_scene(ValueKind kind, int dims, double noise = 6.0);

// Labels: every label value with a non-zero count (label 0 excluded) gets a colour with no
// green; every other value from 1 to the largest present label is pure green (the guard
// colour: it appears only where a value was invented). Extinction per world unit.
render::TransferFunction guard_label_tf(const std::vector<uint64_t>& label_counts,
                                        float extinction);
// The intensity transfer function of the analytic intensity scene.
render::TransferFunction intensity_scene_tf();

// A three-quarter view of the whole volume box [0, extent] (world units).
render::CameraView study_camera(render::Float3 extent, int width, int height,
                                float azimuth_degrees = 0.0f);

}  // namespace svx::accuracy
