#include "viewer/control_panel.h"

#include <imgui.h>

#include <algorithm>
#include <optional>

#include "render/effects.h"
#include "render/render_names.h"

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

    float& tolerance = s.draw.cut.pixel_tolerance;
    r.settings_changed |= ImGui::SliderFloat("tolerance (px)", &tolerance, 0.25f, 32.0f, "%.2f",
                                             ImGuiSliderFlags_Logarithmic);
    tolerance = std::max(tolerance, 0.01f);
    int level = s.draw.level.value_or(-1);
    r.settings_changed |= ImGui::SliderInt("level (-1: LOD)", &level, -1, s.depth_count - 1);
    level = std::clamp(level, -1, s.depth_count - 1);
    s.draw.level = level < 0 ? std::nullopt : std::optional<int>(level);

    const render::Mode mode = s.mode();
    if (ImGui::BeginCombo("reconstruction", render::mode_name(mode))) {
      for (render::Mode m :
           {render::Mode::kSplit, render::Mode::kNearest, render::Mode::kTrilinear}) {
        const bool can = std::find(available.begin(), available.end(), m) != available.end();
        if (ImGui::Selectable(render::mode_name(m), m == mode,
                              can ? 0 : ImGuiSelectableFlags_Disabled)) {
          r.mode_requested = m != mode;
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
      bool on = (s.draw.effects & bits[i].bit) != 0;
      if (i % 2 == 1) ImGui::SameLine(150);
      if (ImGui::Checkbox(bits[i].name, &on)) {
        s.draw.effects = on ? (s.draw.effects | bits[i].bit) : (s.draw.effects & ~bits[i].bit);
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
