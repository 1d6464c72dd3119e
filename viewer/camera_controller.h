#pragma once
// The viewer's camera: orbit, pan, zoom and fly-through over one parametrisation, so switching
// modes never jumps. The state is a target point, a direction from the target to the eye given
// by azimuth and elevation (degrees, in world axes with z up, exactly as the scene files' `orbit`
// table: eye = target + r·(cos el·cos az, cos el·sin az, sin el)) and the distance r in world
// units. Orbit and zoom move the eye about a fixed target; pan moves both in the view plane; fly
// mode turns the view about a fixed eye (the target moves) and translates eye and target
// together. Keeping the scene files' formula lets a viewer frame match `svx-render` of the same
// orbit bit for bit (tests/viewer).
//
// No GL, no window: the app feeds it mouse and key deltas, the script feeds it numbers.

#include "render/camera.h"
#include "render/render_settings.h"
#include "render/vec_math.h"

namespace svx::viewer {

enum class CameraMode { kOrbit, kFly };

class CameraController {
 public:
  // `extent` = dims × spacing of the volume, the unit of orbit distances (volume diagonals).
  explicit CameraController(render::Float3 extent = {1, 1, 1});

  // The scene files' default view (azimuth 30°, elevation 20°, 1.2 diagonals, about the centre).
  void reset();
  // A scene-file camera: an orbit (distance in diagonals) or position / look-at / up / fov.
  void set_key(const render::CameraKey& key);
  void set_orbit(float azimuth_deg, float elevation_deg, float distance_diagonals);
  void set_look_at(render::Float3 eye, render::Float3 look_at, float fov_deg);

  // Orbit: rotate the eye about the target (degrees).
  void orbit(float d_azimuth_deg, float d_elevation_deg);
  // Pan: move the target (and eye) by dx, dy view heights at the target's distance.
  void pan(float dx, float dy);
  // Zoom: the distance to the target divided by `factor` (> 1 comes closer).
  void zoom(float factor);
  // Fly-through: turn the view about the eye (degrees), and move eye and target in world units
  // along the view direction, its horizontal right and world up.
  void look(float d_yaw_deg, float d_pitch_deg);
  void fly(float forward, float right, float up);

  render::CameraView view(int width, int height) const;
  render::Float3 eye() const;
  render::Float3 target() const { return target_; }
  float azimuth() const { return azimuth_; }
  float elevation() const { return elevation_; }
  float distance() const { return distance_; }
  float fov() const { return fov_; }
  float diagonal() const { return render::length(extent_); }
  void set_fov(float fov_deg);

 private:
  render::Float3 direction() const;  // unit, target → eye

  render::Float3 extent_;
  render::Float3 target_;
  render::Float3 up_{0, 0, 1};
  float azimuth_ = 30.0f, elevation_ = 20.0f;
  float distance_ = 1.0f;
  float fov_ = 40.0f;
};

}  // namespace svx::viewer
