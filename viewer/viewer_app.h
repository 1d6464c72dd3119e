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

namespace svx::viewer {

struct ViewerOptions {
  std::string scene;     // scene file (configs/scenes/*.toml); flags override it
  std::string database;  // overrides the scene's
  std::string linear;    // companion linear grid pyramid (trilinear mode)
  std::string nearest;   // companion nearest grid pyramid (nearest mode)
  std::string backend = "cpu";
  std::string reconstruction;  // auto (empty), split, nearest, linear
  std::string effects;
  std::string transfer_function;     // a transfer-function file to start with
  std::string script;                // interactions to replay (viewer/interaction_script.h)
  std::string frame_log;             // JSON array of every rendered frame, written at exit
  std::string screenshot_dir = ".";  // F12 / P screenshots
  std::optional<int> width, height;
  std::optional<float> tolerance;
  std::optional<int64_t> cache_mb;
  int loader_threads = 0;  // 0: automatic (render/renderer.h)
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

// Runs the window until it is closed or the script quits (headless: until the script ends).
// Returns the exit code: 0, or 3 when no window or headless context can be made (no display,
// no EGL) or the backend cannot run. Throws svx::Error on bad
// input (files, script) and render errors.
int run_viewer(const ViewerOptions& options);

}  // namespace svx::viewer
