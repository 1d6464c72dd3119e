#pragma once
// The one settings chain of svx-render, svx-view, svx-accuracy and the Python module
// (docs/RENDERING.md): a RenderSettings starts with the defaults below (one place for each),
// the settings file (configs/scenes/*.toml, "scene file" to users: render/settings_file.h) fills
// it, the command-line flags are applied onto the same object (render/render_flags.h), and the
// renderer and the viewer read it as it is: frame_settings() turns its DrawSettings into the
// renderer's FrameSettings, RendererOptions is the renderer's own struct, the transfer function
// comes from render/transfer_resolve.h.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/database_header.h"
#include "render/camera.h"
#include "render/frame_view.h"
#include "render/lod_cut.h"
#include "render/renderer.h"
#include "render/transfer_function.h"

namespace svx::render {

// A camera either given directly or as an orbit around a target (default: the volume centre)
// at `distance` volume diagonals; resolved against the volume once the database is open.
struct CameraKey {
  bool orbit = false;
  Float3 position{0, 0, 0};
  Float3 look_at{0, 0, 0};
  Float3 up{0, 0, 1};
  float fov = 40.0f;
  std::optional<Float3> target;  // orbit
  float azimuth = 30.0f, elevation = 20.0f, distance = 1.2f;
};
// The default view of settings files and the viewer: the orbit above about the volume centre.
inline CameraKey default_orbit() {
  CameraKey k;
  k.orbit = true;
  return k;
}

// [image], --width / --height.
struct ImageSettings {
  int width = 800, height = 600;
  std::array<float, 3> background{0, 0, 0};
};

// [camera] (one keyframe: a still image) or [camera_path] (frames over the keyframes, linear
// between them).
struct CameraPath {
  std::vector<CameraKey> keyframes{default_orbit()};
  int frames = 1;
};

// Where the transfer function comes from, the first that is given (render/transfer_resolve.h):
// a file (--tf), the settings file's inline [transfer_function], the database metadata's.
struct TransferSource {
  std::filesystem::path file;
  std::optional<TransferFunction> inline_tf;
  std::filesystem::path inline_file;  // the settings file that held inline_tf (for messages)
};

// How a frame is drawn besides camera and transfer function: [render], [effects] and
// [lighting]; --reconstruction, --effects, --tolerance, --level, --progressive; svx-view's
// control panel and script change it while the viewer runs.
struct DrawSettings {
  std::optional<Mode> mode;  // nullopt ("auto"): what the database holds
  std::optional<int> level;  // exactly this octree depth (checked against the database)
  uint32_t effects = 0;
  RenderParams params;  // step, early termination, lighting (params.mode: from `mode`)
  CutSettings cut;      // pixel tolerance and the cut's other knobs (max_bricks: the renderer's)
  bool wait_complete = true;
  double upload_budget_ms = kDefaultUploadBudgetMs;  // progressive frames (render/renderer.h)
};

struct RenderSettings {
  std::filesystem::path database;  // relative paths: relative to the working directory
  ImageSettings image;
  CameraPath camera;
  TransferSource transfer;
  DrawSettings draw;
  RendererOptions renderer;  // backend, cache budget, loader threads
};

// The ranges of the chain's values, one check each, used where a value is set — by the settings
// file (what: "FILE: image.width") and by the flags (what: "--width") — before it is converted:
// InputError "WHAT V: expected …".
inline constexpr int kMaxImageEdge = 32768;
int checked_image_edge(int64_t pixels, std::string_view what);           // 1..kMaxImageEdge
float checked_tolerance(double pixels, std::string_view what);           // finite, > 0
float checked_step(double cells, std::string_view what);                 // in [1/64, 8] cells
float checked_early_termination(double opacity, std::string_view what);  // in (0, 1]
uint64_t checked_cache_bytes(int64_t mib, std::string_view what);    // 1 MiB .. 16 TiB, as bytes
int checked_loader_threads(int64_t threads, std::string_view what);  // 0 (automatic) .. 256
double checked_upload_budget(double ms, std::string_view what);      // finite, in [0, 10 000]

// The renderer's input for one frame: `draw` as it is, the mode resolved (auto: `auto_mode`,
// what the database holds), the level checked against `header` (InputError naming
// `level_what`, e.g. "--level").
FrameSettings frame_settings(const DrawSettings& draw, const CameraView& camera, Mode auto_mode,
                             const DatabaseHeader& header, const char* level_what = "--level");

// The camera of frame `frame` (0-based) of the settings' path.
CameraView path_camera(const RenderSettings& settings, int frame, const DatabaseHeader& header);

}  // namespace svx::render
