#pragma once
// What the user controls besides camera and transfer function: the renderer's knobs (pixel
// tolerance, reconstruction mode, effect bitmask) and the viewer's own (camera mode, UI,
// reduced resolution while moving). The control panel and the script change it; the app turns
// it into render::FrameSettings each frame.

#include <cstdint>

#include "render/frame_view.h"
#include "viewer/camera_controller.h"

namespace svx::viewer {

struct ViewState {
  float pixel_tolerance = 1.0f;
  // Exactly this octree depth (render::FrameSettings::level, --level, render.level), or −1: the
  // view-dependent LOD cut. depth_count bounds the control panel's slider.
  int level = -1;
  int depth_count = 1;
  render::Mode mode = render::Mode::kSplit;
  uint32_t effects = 0;
  CameraMode camera_mode = CameraMode::kOrbit;
  bool ui_visible = true;
  // Frame size factor while the camera moves (full resolution once it stops).
  float motion_scale = 0.5f;
};

}  // namespace svx::viewer
