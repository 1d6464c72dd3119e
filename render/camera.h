#pragma once
// A pinhole camera as the per-ray code sees it (POD, host and device). Pixel (px, py) has its
// centre at ((px + 0.5) / W, (py + 0.5) / H) of the image, row 0 at the top. `right` and `up`
// are pre-scaled by tan(fov_y / 2)·aspect and tan(fov_y / 2), so the ray of a pixel needs no
// trigonometry.

#include "render/vec_math.h"

namespace svx::render {

struct CameraView {
  Float3 eye;
  Float3 forward;  // unit
  Float3 right;    // scaled, see above
  Float3 up;       // scaled
  int width = 1;
  int height = 1;
  // Pixels per unit of (distance-normalised) image plane: a segment of world length w at
  // distance z projects to about w·focal_px / z pixels (the LOD criterion, render/lod_cut.h).
  float focal_px = 1.0f;

  SVX_INLINE Ray ray(int px, int py) const {
    const float u = 2.0f * (float(px) + 0.5f) / float(width) - 1.0f;
    const float v = 1.0f - 2.0f * (float(py) + 0.5f) / float(height);
    return {eye, normalize(forward + right * u + up * v)};
  }
};

// Builds the view from position, look-at point, up vector and vertical field of view (degrees).
CameraView make_camera(Float3 eye, Float3 look_at, Float3 up, float fov_y_degrees, int width,
                       int height);

}  // namespace svx::render
