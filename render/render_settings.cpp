#include "render/render_settings.h"

#include <algorithm>
#include <cmath>

namespace svx::render {
namespace {

CameraView resolve(const CameraKey& c, const DatabaseHeader& h, int width, int height) {
  if (!c.orbit) return make_camera(c.position, c.look_at, c.up, c.fov, width, height);
  const Float3 extent{float(double(h.dims.x) * h.spacing[0]),
                      float(double(h.dims.y) * h.spacing[1]),
                      float(double(h.dims.z) * h.spacing[2])};
  const Float3 target = c.target.value_or(extent * 0.5f);
  const float r = c.distance * length(extent);
  const float az = c.azimuth * 3.14159265f / 180.0f, el = c.elevation * 3.14159265f / 180.0f;
  const Float3 eye =
      target + Float3{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)} * r;
  return make_camera(eye, target, c.up, c.fov, width, height);
}

}  // namespace

FrameSettings frame_settings(const DrawSettings& draw, const CameraView& camera, Mode auto_mode,
                             const DatabaseHeader& header, const char* level_what) {
  FrameSettings fs;
  fs.camera = camera;
  fs.params = draw.params;
  fs.params.mode = draw.mode.value_or(auto_mode);
  fs.effects = draw.effects;
  fs.cut = draw.cut;
  if (draw.level) fs.level = checked_level(*draw.level, header, level_what);
  fs.wait_complete = draw.wait_complete;
  return fs;
}

CameraView path_camera(const RenderSettings& settings, int frame, const DatabaseHeader& h) {
  const std::vector<CameraKey>& keys = settings.camera.keyframes;
  const int frames = settings.camera.frames;
  const int width = settings.image.width, height = settings.image.height;
  if (keys.size() == 1 || frames <= 1) return resolve(keys.front(), h, width, height);
  // Linear interpolation of the resolved eye and look-at between consecutive keyframes.
  const float u = float(frame) / float(frames - 1) * float(keys.size() - 1);
  const std::size_t i = std::min(std::size_t(u), keys.size() - 2);
  const float f = u - float(i);
  const CameraView a = resolve(keys[i], h, width, height);
  const CameraView b = resolve(keys[i + 1], h, width, height);
  const Float3 eye = a.eye + (b.eye - a.eye) * f;
  const Float3 fwd = normalize(a.forward + (b.forward - a.forward) * f);
  const float fov = keys[i].fov + (keys[i + 1].fov - keys[i].fov) * f;
  return make_camera(eye, eye + fwd, keys[i].up, fov, width, height);
}

}  // namespace svx::render
