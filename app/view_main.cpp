// svx-view: the interactive viewer of an octree database (ARCHITECTURE §4, docs/VIEWER.md). Opens a
// window on the scene file's view (or the database's default), with live transfer-function
// editing, camera modes, tolerance / reconstruction / effect controls and a stats overlay;
// `--script FILE` replays interactions for tests and demos.

#include <CLI/CLI.hpp>
#include <iostream>

#include "core/error.h"
#include "core/exit_codes.h"
#include "viewer/viewer_app.h"

int main(int argc, char** argv) {
  CLI::App app{"svx-view: interactive viewer of an svx octree database (docs/VIEWER.md)"};
  svx::viewer::ViewerOptions o;
  add_render_flags(app, o.render, svx::render::FlagProgram::kView);
  app.add_option("--linear", o.linear,
                 "companion linear grid pyramid of the same volume (trilinear mode)");
  app.add_option("--nearest", o.nearest,
                 "companion nearest grid pyramid of the same volume (nearest mode)");
  app.add_option("--script", o.script, "replay interactions from FILE (docs/VIEWER.md)");
  app.add_option("--frame-log", o.frame_log,
                 "write every rendered frame's stats (JSON array) at exit");
  app.add_option("--screenshot-dir", o.screenshot_dir, "folder of F12 / P screenshots");
  app.add_option("--motion-scale", o.motion_scale,
                 "frame size factor while the camera moves (0.125..1)")
      ->check(CLI::Range(0.125f, 1.0f));
  app.add_option("--blend-ms", o.blend_ms, "fade-in of refined frames (ms, 0 = off)")
      ->check(CLI::Range(0.0, 5000.0));
  app.add_flag("--hide-ui", o.hide_ui, "start with the UI hidden (Tab toggles it)");
  app.add_flag("!--no-vsync", o.vsync, "present without waiting for vertical sync");
  app.add_flag("!--no-interop", o.interop,
               "CUDA backend: show frames through host memory, not CUDA-OpenGL interop");
  app.add_flag("--headless", o.headless,
               "no window: an EGL context (the CUDA device's where there is one) drawing into a "
               "framebuffer object of the window size; needs --script and ends with it");
  CLI11_PARSE(app, argc, argv);
  return svx::exit_code::run_guarded("svx-view", [&] { return svx::viewer::run_viewer(o); });
}
