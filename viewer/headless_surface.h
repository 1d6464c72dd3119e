#pragma once
// svx-view without a display (`--headless`, viewer/display_surface.h): an OpenGL 3.3 core
// context through EGL with no window system (viewer/egl_context.h: on the EGL device that is
// the CUDA device where there is one, so CUDA–OpenGL interop works) and a framebuffer object of
// the requested size (viewer/gl_framebuffer.h) in place of the window. There is no input: a
// `--script` drives the viewer. `size W H` reallocates the framebuffer at once. Dear ImGui runs
// with no platform backend: the display size and the time step are set each frame, the mouse is
// absent.

#include <memory>

#include "viewer/display_surface.h"

namespace svx::viewer {

// Makes the context and the framebuffer; cuda_device ≥ 0: prefer the EGL device that is that
// CUDA device. Throws DisplayError naming every EGL display tried and why it failed.
std::unique_ptr<DisplaySurface> open_headless_surface(int width, int height, int cuda_device);

}  // namespace svx::viewer
