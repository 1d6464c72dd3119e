#pragma once
// The stats overlay (Dear ImGui, top left): frame time, the cut, cache fill, loader queue,
// whether the frame on screen is final — the numbers that show streaming and LOD at work — and
// which path frames take to the screen.

#include <cstddef>

#include "render/renderer.h"

namespace svx::viewer {

struct OverlayInfo {
  render::FrameStats last;  // the last rendered frame
  double present_ms = 0.0;  // time between presented frames (UI loop)
  std::size_t loader_pending = 0;
  int frame_width = 0, frame_height = 0;  // of the last rendered frame
  bool reduced = false;                   // rendered at reduced resolution (camera moving)
  bool blending = false;                  // a refined frame is fading in
  const char* mode = "";
  const char* presentation = "";  // host copy or CUDA-GL interop, and why (viewer_app.cpp)
};

void draw_stats_overlay(const OverlayInfo& info);

}  // namespace svx::viewer
