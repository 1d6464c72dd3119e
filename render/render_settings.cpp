#include "render/render_settings.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace svx::render {
namespace {

CameraView resolve(const CameraKey& c, const DatabaseHeader& h, int width, int height) {
  if (!c.orbit) return make_camera(c.position, c.look_at, c.up, c.fov, width, height);
  const Float3 extent = volume_geometry(h).extent;
  const Float3 target = c.target.value_or(extent * 0.5f);
  const float r = c.distance * length(extent);
  const float az = c.azimuth * 3.14159265f / 180.0f, el = c.elevation * 3.14159265f / 180.0f;
  const Float3 eye =
      target + Float3{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)} * r;
  return make_camera(eye, target, c.up, c.fov, width, height);
}

[[noreturn]] void out_of_range(std::string_view what, auto value, std::string_view expected) {
  throw InputError(fmt::format("{} {}: expected {}", what, value, expected));
}

}  // namespace

int checked_image_edge(int64_t pixels, std::string_view what) {
  if (pixels < 1 || pixels > kMaxImageEdge)
    out_of_range(what, pixels, fmt::format("1 to {} pixels", kMaxImageEdge));
  return int(pixels);
}

float checked_tolerance(double pixels, std::string_view what) {
  if (!(std::isfinite(pixels) && pixels > 0.0 && pixels <= 1e6))
    out_of_range(what, pixels, "a pixel tolerance above 0 (1: a cell per pixel)");
  return float(pixels);
}

float checked_step(double cells, std::string_view what) {
  if (!(cells >= 1.0 / 64.0 && cells <= 8.0)) out_of_range(what, cells, "1/64 to 8 cells");
  return float(cells);
}

float checked_early_termination(double opacity, std::string_view what) {
  if (!(opacity > 0.0 && opacity <= 1.0)) out_of_range(what, opacity, "an opacity in (0, 1]");
  return float(opacity);
}

uint64_t checked_cache_bytes(int64_t mib, std::string_view what) {
  if (mib < 1 || mib > (int64_t(1) << 24)) out_of_range(what, mib, "1 to 16777216 MiB");
  return uint64_t(mib) << 20;
}

int checked_loader_threads(int64_t threads, std::string_view what) {
  if (threads < 0 || threads > 256) out_of_range(what, threads, "0 (automatic) to 256 threads");
  return int(threads);
}

double checked_upload_budget(double ms, std::string_view what) {
  if (!(ms >= 0.0 && ms <= 10000.0)) out_of_range(what, ms, "0 to 10000 ms");
  return ms;
}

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
  fs.upload_budget_ms = draw.upload_budget_ms;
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
