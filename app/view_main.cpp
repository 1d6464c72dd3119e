// svx-view: the interactive viewer of an octree database (ARCHITECTURE §4, docs/VIEWER.md). Opens a
// window on the scene file's view (or the database's default), with live transfer-function
// editing, camera modes, tolerance / reconstruction / effect controls and a stats overlay;
// `--script FILE` replays interactions for tests and demos.

#include <CLI/CLI.hpp>
#include <iostream>

#include "core/error.h"
#include "viewer/viewer_app.h"

int main(int argc, char** argv) {
  CLI::App app{"svx-view: interactive viewer of an svx octree database (docs/VIEWER.md)"};
  svx::viewer::ViewerOptions o;
  app.add_option("scene", o.scene,
                 "scene file (configs/scenes/*.toml): database, camera, transfer function, …");
  app.add_option("-d,--database", o.database, "database (.svxdb); overrides the scene's");
  app.add_option("--linear", o.linear,
                 "companion linear grid pyramid of the same volume (trilinear mode)");
  app.add_option("--nearest", o.nearest,
                 "companion nearest grid pyramid of the same volume (nearest mode)");
  app.add_option("--backend", o.backend, "cpu (TBB) or cuda")
      ->check(CLI::IsMember({"cpu", "cuda"}));
  app.add_option("--reconstruction", o.reconstruction, "auto, split, nearest or linear at start");
  app.add_option("--effects", o.effects, "comma list: shading,specular,fog,boundary (or none)");
  app.add_option("--tf", o.transfer_function,
                 "transfer-function file to start with (.json or .toml)");
  app.add_option("--script", o.script, "replay interactions from FILE (docs/VIEWER.md)");
  app.add_option("--frame-log", o.frame_log,
                 "write every rendered frame's stats (JSON array) at exit");
  app.add_option("--screenshot-dir", o.screenshot_dir, "folder of F12 / P screenshots");
  app.add_option("--width", o.width, "window width (pixels)");
  app.add_option("--height", o.height, "window height (pixels)");
  app.add_option("--tolerance", o.tolerance, "LOD pixel tolerance at start");
  app.add_option("--cache-mb", o.cache_mb, "brick cache budget in MiB (per database)");
  app.add_option("--loader-threads", o.loader_threads, "brick loader threads (0: automatic, half the cores up to 4)");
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
  try {
    return svx::viewer::run_viewer(o);
  } catch (const std::exception& e) {
    std::cerr << "svx-view: " << e.what() << "\n";
    return 1;
  }
}
