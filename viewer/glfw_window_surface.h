#pragma once
// svx-view's window (viewer/display_surface.h): GLFW, an OpenGL 3.3 core context, double
// buffered, resizable; mouse, wheel and keys; Dear ImGui's GLFW backend.

#include <memory>
#include <string>

#include "viewer/display_surface.h"

namespace svx::viewer {

// Opens the window and makes its context current. Throws DisplayError when GLFW cannot start
// (no display) or the context cannot be made.
std::unique_ptr<DisplaySurface> open_glfw_window(int width, int height, const std::string& title,
                                                 bool vsync, SurfaceEvents events);

}  // namespace svx::viewer
