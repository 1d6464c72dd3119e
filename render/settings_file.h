#pragma once
// Render settings files — "scene files" to users: configs/scenes/*.toml, specified in
// docs/RENDERING.md (database, camera or camera path, image, transfer function, lighting, LOD
// tolerance, reconstruction mode and effects). They fill a RenderSettings
// (render/render_settings.h); the flags are applied onto it afterwards (render/render_flags.h).
// Not synth/scene_file.h, the analytic volumes ("scenes") of svx synth.

#include <filesystem>

#include "render/render_names.h"
#include "render/render_settings.h"

namespace svx::render {

// The file's settings over `settings` (keys the file omits keep their value there). Throws
// InputError naming the file and key.
void apply_settings_file(const std::filesystem::path& path, RenderSettings& settings);
// The file's settings over the defaults.
RenderSettings load_settings_file(const std::filesystem::path& path);

}  // namespace svx::render
