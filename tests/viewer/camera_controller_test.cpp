// The viewer's camera against the scene files' camera (render/render_settings.cpp, written
// independently): the same orbit must give the same view bit for bit, so a viewer frame can
// match svx-render's; and the interactions must move what they say and keep what they say.

#include "viewer/camera_controller.h"

#include <gtest/gtest.h>

#include "render/render_settings.h"

namespace {

using svx::render::Float3;
using svx::viewer::CameraController;

svx::DatabaseHeader header_64() {
  svx::DatabaseHeader h;
  h.dims = {64, 48, 32};
  h.spacing = {1.0, 1.5, 2.0};
  return h;
}

Float3 extent_of(const svx::DatabaseHeader& h) {
  return {float(double(h.dims.x) * h.spacing[0]), float(double(h.dims.y) * h.spacing[1]),
          float(double(h.dims.z) * h.spacing[2])};
}

void expect_same(Float3 a, Float3 b) {
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
}

float dist(Float3 a, Float3 b) {
  return svx::render::length(a - b);
}

TEST(CameraController, OrbitKeyMatchesTheSceneFileCameraExactly) {
  const auto h = header_64();
  svx::render::RenderSettings settings;
  settings.image.width = 320;
  settings.image.height = 200;
  svx::render::CameraKey key;
  key.orbit = true;
  key.azimuth = 35.0f;
  key.elevation = 25.0f;
  key.distance = 1.3f;
  key.fov = 35.0f;
  settings.camera.keyframes = {key};
  const auto expected = svx::render::path_camera(settings, 0, h);
  CameraController c(extent_of(h));
  c.set_key(key);
  const auto v = c.view(320, 200);
  expect_same(v.eye, expected.eye);
  expect_same(v.forward, expected.forward);
  expect_same(v.right, expected.right);
  expect_same(v.up, expected.up);
  EXPECT_EQ(v.focal_px, expected.focal_px);
}

TEST(CameraController, RelativeOrbitEqualsTheAbsoluteOrbit) {
  const auto h = header_64();
  CameraController a(extent_of(h)), b(extent_of(h));
  a.set_orbit(35.0f, 25.0f, 1.3f);
  a.orbit(40.0f, -10.0f);
  b.set_orbit(75.0f, 15.0f, 1.3f);
  expect_same(a.eye(), b.eye());
}

TEST(CameraController, OrbitAndZoomKeepTheTarget) {
  CameraController c({100, 100, 100});
  const Float3 t = c.target();
  const float d = dist(c.eye(), t);
  c.orbit(123.0f, 17.0f);
  expect_same(c.target(), t);
  EXPECT_NEAR(dist(c.eye(), t), d, 1e-3f * d);
  c.zoom(2.0f);
  EXPECT_NEAR(dist(c.eye(), t), 0.5f * d, 1e-3f * d);
  c.orbit(0.0f, 500.0f);  // clamped short of the pole: the view stays defined
  EXPECT_LT(c.elevation(), 90.0f);
  const auto v = c.view(10, 10);
  EXPECT_GT(svx::render::length(v.right), 0.0f);
}

TEST(CameraController, PanMovesEyeAndTargetInTheViewPlane) {
  CameraController c({100, 100, 100});
  const Float3 e0 = c.eye(), t0 = c.target();
  const auto v = c.view(100, 100);
  c.pan(0.25f, -0.1f);
  const Float3 de = c.eye() - e0, dt = c.target() - t0;
  EXPECT_NEAR(dist(de, dt), 0.0f, 1e-3f);
  EXPECT_NEAR(svx::render::dot(dt, v.forward), 0.0f, 1e-3f);  // perpendicular to the view
  // A quarter of the view height at the target: 2·tan(fov/2)·distance·0.25 (and 0.1 down).
  const float height = 2.0f * svx::render::length(v.up) * c.distance();
  EXPECT_NEAR(svx::render::length(dt), height * std::sqrt(0.25f * 0.25f + 0.1f * 0.1f),
              1e-3f * height);
}

TEST(CameraController, LookKeepsTheEyeAndFlyMovesAlongTheView) {
  CameraController c({100, 100, 100});
  const Float3 e0 = c.eye();
  c.look(30.0f, 10.0f);
  EXPECT_NEAR(dist(c.eye(), e0), 0.0f, 1e-3f);
  const Float3 f = c.view(10, 10).forward;
  c.fly(5.0f, 0.0f, 0.0f);
  const Float3 moved = c.eye() - e0;
  EXPECT_NEAR(moved.x, 5.0f * f.x, 1e-3f);
  EXPECT_NEAR(moved.y, 5.0f * f.y, 1e-3f);
  EXPECT_NEAR(moved.z, 5.0f * f.z, 1e-3f);
  c.fly(0.0f, 0.0f, 2.0f);
  EXPECT_NEAR(c.eye().z - e0.z, 5.0f * f.z + 2.0f, 1e-3f);
}

TEST(CameraController, LookAtRoundTrips) {
  CameraController c({64, 64, 64});
  c.set_look_at({10, -50, 30}, {32, 32, 32}, 40.0f);
  const Float3 e = c.eye();
  EXPECT_NEAR(e.x, 10.0f, 1e-3f);
  EXPECT_NEAR(e.y, -50.0f, 1e-3f);
  EXPECT_NEAR(e.z, 30.0f, 1e-3f);
  expect_same(c.target(), {32, 32, 32});
}

}  // namespace
