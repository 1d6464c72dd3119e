#include "viewer/camera_controller.h"

#include <algorithm>
#include <cmath>

namespace svx::viewer {
namespace {

using render::Float3;

// The same constant as render/render_settings.cpp, so an orbit resolves to the same eye.
constexpr float kPi = 3.14159265f;
// Elevation stops short of the poles, where the view direction would be parallel to up.
constexpr float kMaxElevation = 89.5f;

float wrap_degrees(float a) {
  a = std::fmod(a, 360.0f);
  return a < -180.0f ? a + 360.0f : (a > 180.0f ? a - 360.0f : a);
}

}  // namespace

CameraController::CameraController(Float3 extent) : extent_(extent) {
  reset();
}

void CameraController::reset() {
  render::CameraKey key;
  key.orbit = true;
  set_key(key);
}

void CameraController::set_key(const render::CameraKey& key) {
  up_ = key.up;
  fov_ = key.fov;
  if (key.orbit) {
    target_ = key.target.value_or(extent_ * 0.5f);
    set_orbit(key.azimuth, key.elevation, key.distance);
  } else {
    set_look_at(key.position, key.look_at, key.fov);
  }
}

void CameraController::set_orbit(float azimuth_deg, float elevation_deg, float distance_diagonals) {
  azimuth_ = azimuth_deg;
  elevation_ = std::clamp(elevation_deg, -kMaxElevation, kMaxElevation);
  distance_ = std::max(distance_diagonals * diagonal(), 1e-4f * diagonal());
}

void CameraController::set_look_at(Float3 eye, Float3 look_at, float fov_deg) {
  fov_ = fov_deg;
  target_ = look_at;
  const Float3 d = eye - look_at;
  distance_ = std::max(render::length(d), 1e-4f * diagonal());
  const Float3 u = render::normalize(d);
  elevation_ = std::clamp(std::asin(std::clamp(u.z, -1.0f, 1.0f)) * 180.0f / kPi, -kMaxElevation,
                          kMaxElevation);
  azimuth_ = std::atan2(u.y, u.x) * 180.0f / kPi;
}

void CameraController::set_fov(float fov_deg) {
  fov_ = std::clamp(fov_deg, 5.0f, 150.0f);
}

Float3 CameraController::direction() const {
  const float az = azimuth_ * kPi / 180.0f, el = elevation_ * kPi / 180.0f;
  return Float3{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

Float3 CameraController::eye() const {
  return target_ + direction() * distance_;
}

void CameraController::orbit(float d_azimuth_deg, float d_elevation_deg) {
  azimuth_ = wrap_degrees(azimuth_ + d_azimuth_deg);
  elevation_ = std::clamp(elevation_ + d_elevation_deg, -kMaxElevation, kMaxElevation);
}

void CameraController::pan(float dx, float dy) {
  const render::CameraView v = view(1, 1);
  // v.up has length tan(fov/2): one view height at the target is 2·tan(fov/2)·distance.
  const Float3 right = render::normalize(v.right), up = render::normalize(v.up);
  const float height = 2.0f * render::length(v.up) * distance_;
  target_ = target_ + (right * dx + up * dy) * height;
}

void CameraController::zoom(float factor) {
  if (!(factor > 0.0f)) return;
  distance_ = std::max(distance_ / factor, 1e-4f * diagonal());
}

void CameraController::look(float d_yaw_deg, float d_pitch_deg) {
  // The eye stays put: turning the view direction (−direction()) means moving the target.
  const Float3 e = eye();
  azimuth_ = wrap_degrees(azimuth_ + d_yaw_deg);
  elevation_ = std::clamp(elevation_ - d_pitch_deg, -kMaxElevation, kMaxElevation);
  target_ = e - direction() * distance_;
}

void CameraController::fly(float forward, float right, float up) {
  const Float3 f = direction() * -1.0f;
  Float3 r = render::cross(f, Float3{0, 0, 1});
  r = render::length(r) > 1e-6f ? render::normalize(r) : Float3{1, 0, 0};
  const Float3 move = f * forward + r * right + Float3{0, 0, 1} * up;
  target_ = target_ + move;
}

render::CameraView CameraController::view(int width, int height) const {
  return render::make_camera(eye(), target_, up_, fov_, width, height);
}

}  // namespace svx::viewer
