#include "render/camera.h"

#include <cmath>

namespace svx::render {

CameraView make_camera(Float3 eye, Float3 look_at, Float3 up, float fov_y_degrees, int width,
                       int height) {
  CameraView c;
  c.eye = eye;
  c.forward = normalize(look_at - eye);
  Float3 right = cross(c.forward, up);
  if (length(right) < 1e-6f) {
    // up parallel to the view direction: any perpendicular will do, deterministically.
    right = cross(c.forward, std::fabs(c.forward.z) < 0.9f ? Float3{0, 0, 1} : Float3{0, 1, 0});
  }
  right = normalize(right);
  const Float3 true_up = cross(right, c.forward);
  const float half = std::tan(0.5f * fov_y_degrees * 3.14159265358979f / 180.0f);
  const float aspect = float(width) / float(height);
  c.right = right * (half * aspect);
  c.up = true_up * half;
  c.width = width;
  c.height = height;
  c.focal_px = 0.5f * float(height) / half;
  return c;
}

}  // namespace svx::render
