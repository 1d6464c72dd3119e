#pragma once
// `svx-view`: the interactive window (ARCHITECTURE §4). GLFW + OpenGL 3.3 core; each rendered frame
// becomes a texture drawn full screen (viewer/gl_presenter.h) — from host memory, or on the
// CUDA backend straight from the device (viewer/cuda_gl_buffer.h); Dear ImGui draws the
// controls, the transfer-function editor and the stats overlay over it. The renderer runs in
// progressive mode (render/renderer.h: never blocks on bricks), at reduced resolution while the
// camera moves, and a refined frame of an unchanged view fades in over the previous one.
// docs/VIEWER.md is the user's guide.

#include <cstdint>
#include <optional>
#include <string>

#include "render/render_flags.h"

namespace svx::viewer {

struct ViewerOptions {
  // The scene file and the flags svx-render shares (render/render_flags.h): database, backend,
  // reconstruction, effects, --tf, window size, tolerance, level, cache, loader threads.
  render::RenderFlags render;
  std::string linear;                // companion linear grid pyramid (trilinear mode)
  std::string nearest;               // companion nearest grid pyramid (nearest mode)
  std::string script;                // interactions to replay (viewer/interaction_script.h)
  std::string frame_log;             // JSON array of every rendered frame, written at exit
  std::string screenshot_dir = ".";  // F12 / P screenshots
  bool hide_ui = false;
  float motion_scale = 0.5f;
  double blend_ms = 150.0;
  double settle_ms = 150.0;  // the camera counts as moving this long after its last change
  bool vsync = true;
  bool interop = true;  // CUDA–OpenGL interop where possible (viewer/cuda_gl_buffer.h)
  // No window: an EGL context and a framebuffer object (viewer/headless_surface.h), the same
  // loop; needs `script`, and ends with it.
  bool headless = false;
};

// Runs the window until it is closed or the script quits (headless: until the script ends) and
// returns exit_code::kOk. Throws DisplayError when no window or headless context can be made (no
// display, no EGL), render::DeviceError when the backend cannot run (both UnavailableError:
// exit code 3 through exit_code::run_guarded), other svx::Error on bad input (files, script)
// and render errors.
int run_viewer(const ViewerOptions& options);

}  // namespace svx::viewer
