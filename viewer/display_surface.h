#pragma once
// Where svx-view's frames go and its input comes from: the window and OpenGL context layer
// under the viewer loop (viewer/viewer_app.cpp), so that one loop — frame scheduling,
// progressive refinement, reduced frames while moving, the presenter, CUDA–OpenGL interop, the
// UI — runs both in a window and without a display. Two implementations:
//   * viewer/glfw_window_surface.h — a GLFW window with an OpenGL 3.3 core context (X11 or
//     Wayland), mouse and keyboard;
//   * viewer/headless_surface.h — an EGL context with no window system
//     (viewer/egl_context.h) drawing into a framebuffer object of the "window" size
//     (viewer/gl_framebuffer.h); no input (`--headless`, driven by `--script`).
// The context is current on the constructing thread while the surface exists.

#include <functional>
#include <string>

#include "core/error.h"

namespace svx::viewer {

// No display or no OpenGL 3.3 context: the viewer cannot run here (exit 3).
class DisplayError : public UnavailableError {
 public:
  using UnavailableError::UnavailableError;
};

// The keys with an action of their own (docs/VIEWER.md §Controls).
enum class Key { kQuit, kToggleUi, kScreenshot, kOrbitMode, kFlyMode, kResetCamera };

// The mouse, read once a frame: position in window pixels, buttons, shift.
struct PointerState {
  double x = 0.0, y = 0.0;
  bool left = false, right = false, middle = false, shift = false;
};

// The fly-mode keys held down: −1, 0 or 1 along each axis (W/S, D/A, E/Q).
struct FlyKeys {
  float forward = 0.0f, right = 0.0f, up = 0.0f;
};

// What a surface reports as it happens (while polling or waiting for events).
struct SurfaceEvents {
  std::function<void(double dy)> scroll;  // wheel notches
  std::function<void(Key)> key;           // a key with an action went down
};

class DisplaySurface {
 public:
  virtual ~DisplaySurface() = default;

  // What frames are drawn on: "GLFW window (X11)", "EGL headless: …" — for `stats`.
  virtual std::string description() const = 0;
  // The size frames are rendered and drawn at (pixels) and the window's size (screen units;
  // equal to it but on a scaled display).
  virtual void framebuffer_size(int& width, int& height) const = 0;
  virtual void window_size(int& width, int& height) const = 0;
  // Asks for a new size; a window may take it later or never (the `size` command waits).
  virtual void request_size(int width, int height) = 0;
  virtual bool close_requested() const = 0;

  virtual void poll_events() = 0;
  virtual void wait_events(double seconds) = 0;  // until an event or `seconds` passed
  virtual double time() const = 0;               // seconds, monotonic
  virtual PointerState pointer() const = 0;
  virtual FlyKeys fly_keys() const = 0;

  // Dear ImGui's platform side (after ImGui::CreateContext, before the OpenGL 3 renderer
  // backend): input and display size for each ImGui::NewFrame.
  virtual void imgui_init() = 0;
  virtual void imgui_new_frame() = 0;
  virtual void imgui_shutdown() = 0;

  // Ends the frame: swaps a window's buffers; headless, waits until the frame is drawn.
  virtual void present() = 0;
  // The GL buffer screenshots read, before present() (GL_BACK or the FBO's attachment).
  virtual unsigned read_buffer() const = 0;
};

}  // namespace svx::viewer
