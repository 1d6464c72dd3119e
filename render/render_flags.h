#pragma once
// The flags svx-render and svx-view share, and the one applier that writes them onto the
// RenderSettings the settings file filled (render/render_settings.h): each flag defined once,
// with one help text and one error. svx-accuracy shares the enum parsers, the transfer-function
// resolver and the settings chain below the flags (each measured frame a DrawSettings made into
// a FrameSettings by frame_settings()); its own flags are lists (tolerances, effect sets, one
// database per mode), which these single-valued flags cannot say.

#include <cstdint>
#include <optional>
#include <string>

#include "render/render_settings.h"

namespace CLI {
class App;
}

namespace svx::render {

// What the shared flags said; unset members leave the file's (or the default) value.
struct RenderFlags {
  std::string settings_file;      // the positional "scene" (configs/scenes/*.toml)
  std::string database;           // -d, --database
  std::string backend;            // --backend cpu | cuda
  std::string reconstruction;     // --reconstruction auto | split | nearest | linear
  std::string effects;            // --effects shading,specular,fog,boundary | none
  std::string transfer_function;  // --tf FILE (.json or .toml)
  std::optional<int> width, height;
  std::optional<float> tolerance;
  std::optional<int> level;
  std::optional<int64_t> cache_mb;
  std::optional<int> loader_threads;
  std::optional<double> upload_budget_ms;
};

// Which program registers them: the help texts differ where the flag means something else
// ("image width" vs "window width").
enum class FlagProgram { kRender, kView };

// Registers the shared flags on `app`, written into `flags` when parsed.
void add_render_flags(CLI::App& app, RenderFlags& flags, FlagProgram program);

// The flags onto `settings` (InputError for a bad value, naming the flag).
void apply_render_flags(const RenderFlags& flags, RenderSettings& settings);

// The whole chain: the defaults, the settings file when given, the flags; InputError when no
// database is named ("no database: give one in the scene file or with --database").
RenderSettings load_render_settings(const RenderFlags& flags);

}  // namespace svx::render
