#include "viewer/stats_overlay.h"

#include <imgui.h>

namespace svx::viewer {

void draw_stats_overlay(const OverlayInfo& o) {
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.6f);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoSavedSettings |
                                 ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav |
                                 ImGuiWindowFlags_NoMove;
  if (ImGui::Begin("##stats", nullptr, flags)) {
    const render::FrameStats& s = o.last;
    ImGui::Text("frame %.1f ms, render %.1f ms (cut %.1f, kernel %.1f)", o.present_ms,
                s.seconds * 1e3, s.cut_seconds * 1e3, s.kernel_seconds * 1e3);
    ImGui::Text("%d x %d%s", o.frame_width, o.frame_height,
                o.reduced ? " (reduced while moving)" : "");
    ImGui::Text("%s | cut: %llu nodes, %llu bricks, %llu constant, depth %d%s", o.mode,
                static_cast<unsigned long long>(s.cut.nodes),
                static_cast<unsigned long long>(s.cut.brick_leaves),
                static_cast<unsigned long long>(s.cut.constant_leaves), s.cut.max_depth,
                s.cut.budget_limited ? " (budget-limited)" : "");
    ImGui::Text("cache %u / %u slots (%.0f%%), loader queue %zu, loaded %llu", s.bricks_resident,
                s.cache_slots,
                s.cache_slots > 0 ? 100.0 * double(s.bricks_resident) / double(s.cache_slots) : 0.0,
                o.loader_pending, static_cast<unsigned long long>(s.loader.loaded));
    ImGui::Text("%s: %llu stand-ins, %llu holes%s", s.settled ? "final" : "refining",
                static_cast<unsigned long long>(s.stand_ins),
                static_cast<unsigned long long>(s.holes), o.blending ? ", blending" : "");
    ImGui::Text("present: %s", o.presentation);
    if (s.broken > 0) {
      // A corrupt or missing brick record: said on screen, never a silently wrong image.
      ImGui::TextColored(
          ImVec4(1.0f, 0.35f, 0.3f, 1.0f), "%llu broken brick record%s, e.g. %s",
          static_cast<unsigned long long>(s.broken), s.broken == 1 ? "" : "s",
          s.broken_bricks.empty() ? "?" : render::describe(s.broken_bricks.front()).c_str());
    }
  }
  ImGui::End();
}

}  // namespace svx::viewer
