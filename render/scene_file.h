#pragma once
// Render scene files (configs/scenes/*.toml, specified in docs/RENDERING.md): database, camera
// or camera path, image, transfer function, lighting, LOD tolerance, reconstruction mode and
// effects.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "db/database_header.h"
#include "render/camera.h"
#include "render/effects.h"
#include "render/frame_view.h"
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

struct SceneSpec {
  std::filesystem::path database;  // relative paths: relative to the working directory
  int width = 800, height = 600;
  std::array<float, 3> background{0, 0, 0};
  std::vector<CameraKey> keyframes;  // one = still image; more = a path
  int frames = 1;                    // frames over the path (linear between keyframes)
  std::optional<TransferFunction> transfer;  // nullopt: the database metadata's
  Lighting lighting;
  uint32_t effects = 0;
  float pixel_tolerance = 1.0f;
  std::optional<int> level;  // render.level: exactly this octree depth (FrameSettings::level)
  std::optional<Mode> mode;  // nullopt: what the database holds
  float step_cells = 0.5f;
  float opacity_cutoff = 0.99f;
  uint64_t cache_bytes = uint64_t(1) << 30;
  bool wait_complete = true;
};

// Throws InputError naming the file and key.
SceneSpec load_scene(const std::filesystem::path& path);

// The camera of frame `frame` (0-based) of the scene's path.
CameraView scene_camera(const SceneSpec& scene, int frame, const DatabaseHeader& header);

// "shading,specular" → bits; throws InputError for an unknown name.
uint32_t parse_effects(const std::string& list);
std::string effects_name(uint32_t effects);
std::optional<Mode> parse_mode(const std::string& name);  // split, nearest, linear|trilinear
const char* mode_name(Mode m);

}  // namespace svx::render
