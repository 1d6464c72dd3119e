#pragma once
// What the user controls besides camera and transfer function: the renderer's knobs (the
// settings chain's DrawSettings, render/render_settings.h: pixel tolerance, level,
// reconstruction mode, effect bitmask, as the scene file and the flags set them at start) and
// the viewer's own (camera mode, UI, reduced resolution while moving). The control panel and
// the script change it; render::frame_settings turns it into the frame's settings.

#include <cstdint>

#include "render/frame_view.h"
#include "render/render_settings.h"
#include "viewer/camera_controller.h"

namespace svx::viewer {

struct ViewState {
  // draw.mode is always set once the session has chosen its mode; draw.level: exactly this
  // octree depth (--level, render.level), else the view-dependent LOD cut.
  render::DrawSettings draw;
  int depth_count = 1;  // bounds the control panel's level slider
  CameraMode camera_mode = CameraMode::kOrbit;
  bool ui_visible = true;
  // Frame size factor while the camera moves (full resolution once it stops).
  float motion_scale = 0.5f;

  render::Mode mode() const { return draw.mode.value_or(render::Mode::kSplit); }
};

}  // namespace svx::viewer
