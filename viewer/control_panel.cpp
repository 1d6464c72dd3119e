#include "viewer/control_panel.h"

#include <imgui.h>

#include <algorithm>

#include "render/effects.h"
#include "render/scene_file.h"

namespace svx::viewer {

PanelResult draw_control_panel(ViewState& s, const std::vector<render::Mode>& available) {
  PanelResult r;
  ImGui::SetNextWindowPos(ImVec2(10, 120), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(340, 195), ImGuiCond_FirstUseEver);
  if (ImGui::Begin("Controls")) {
    ImGui::PushItemWidth(170);
    int cam = s.camera_mode == CameraMode::kOrbit ? 0 : 1;
    ImGui::RadioButton("orbit", &cam, 0);
    ImGui::SameLine();
    ImGui::RadioButton("fly (WASD QE)", &cam, 1);
    s.camera_mode = cam == 0 ? CameraMode::kOrbit : CameraMode::kFly;
    ImGui::SameLine();
    r.reset_camera = ImGui::Button("reset");

    r.settings_changed |= ImGui::SliderFloat("tolerance (px)", &s.pixel_tolerance, 0.25f, 32.0f,
                                             "%.2f", ImGuiSliderFlags_Logarithmic);
    s.pixel_tolerance = std::max(s.pixel_tolerance, 0.01f);
    r.settings_changed |= ImGui::SliderInt("level (-1: LOD)", &s.level, -1, s.depth_count - 1);
    s.level = std::clamp(s.level, -1, s.depth_count - 1);

    if (ImGui::BeginCombo("reconstruction", render::mode_name(s.mode))) {
      for (render::Mode m :
           {render::Mode::kSplit, render::Mode::kNearest, render::Mode::kTrilinear}) {
        const bool can = std::find(available.begin(), available.end(), m) != available.end();
        if (ImGui::Selectable(render::mode_name(m), m == s.mode,
                              can ? 0 : ImGuiSelectableFlags_Disabled)) {
          r.mode_requested = m != s.mode;
          r.requested_mode = m;
        }
      }
      ImGui::EndCombo();
    }

    struct Bit {
      const char* name;
      uint32_t bit;
    };
    const Bit bits[] = {{"shading", render::kShading},
                        {"specular", render::kSpecular},
                        {"fog", render::kFog},
                        {"boundary", render::kBoundary}};
    for (std::size_t i = 0; i < 4; ++i) {
      bool on = (s.effects & bits[i].bit) != 0;
      if (i % 2 == 1) ImGui::SameLine(150);
      if (ImGui::Checkbox(bits[i].name, &on)) {
        s.effects = on ? (s.effects | bits[i].bit) : (s.effects & ~bits[i].bit);
        r.settings_changed = true;
      }
    }
    ImGui::SliderFloat("moving scale", &s.motion_scale, 0.125f, 1.0f, "%.3f");
    r.screenshot = ImGui::Button("screenshot (F12)");
    ImGui::SameLine();
    ImGui::TextDisabled("Tab: hide UI");
    ImGui::PopItemWidth();
  }
  ImGui::End();
  return r;
}

}  // namespace svx::viewer
