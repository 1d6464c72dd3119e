#pragma once
// The control panel (Dear ImGui): camera mode, pixel tolerance, reconstruction mode (those the
// session's databases can draw), the effect bitmask, reduced resolution while moving.

#include <vector>

#include "render/frame_view.h"
#include "viewer/view_state.h"

namespace svx::viewer {

struct PanelResult {
  bool settings_changed = false;  // tolerance or effects: re-render
  bool mode_requested = false;    // `requested_mode` picked
  render::Mode requested_mode = render::Mode::kSplit;
  bool reset_camera = false;
  bool screenshot = false;
};

PanelResult draw_control_panel(ViewState& state, const std::vector<render::Mode>& available);

}  // namespace svx::viewer
