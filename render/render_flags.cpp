#include "render/render_flags.h"

#include <CLI/CLI.hpp>

#include "core/error.h"
#include "render/render_names.h"
#include "render/settings_file.h"

namespace svx::render {

void add_render_flags(CLI::App& app, RenderFlags& f, FlagProgram program) {
  const bool view = program == FlagProgram::kView;
  app.add_option("scene", f.settings_file,
                 view ? "scene file (configs/scenes/*.toml): database, camera, transfer function, …"
                      : "scene file (configs/scenes/*.toml, docs/RENDERING.md)");
  app.add_option("-d,--database", f.database, "database (.svxdb); overrides the scene's");
  app.add_option("--backend", f.backend,
                 view ? "cpu (TBB) or cuda" : "cpu (TBB, the reference) or cuda")
      ->check(CLI::IsMember({"cpu", "cuda"}));
  app.add_option("--reconstruction", f.reconstruction,
                 view ? "auto, split, nearest or linear at start"
                      : "auto, split, nearest or linear (must suit the database)");
  app.add_option("--effects", f.effects, "comma list: shading,specular,fog,boundary (or none)");
  app.add_option("--tf", f.transfer_function,
                 view ? "transfer-function file to start with (.json or .toml)"
                      : "transfer-function file (.json or .toml); overrides the scene's");
  app.add_option("--width", f.width, view ? "window width (pixels)" : "image width");
  app.add_option("--height", f.height, view ? "window height (pixels)" : "image height");
  app.add_option(
      "--tolerance", f.tolerance,
      view ? "LOD pixel tolerance at start" : "LOD pixel tolerance (projected cell size, pixels)");
  app.add_option("--level", f.level,
                 "draw exactly octree depth K (0 = root, as `svx info` lists them) instead of the "
                 "LOD cut");
  app.add_option("--cache-mb", f.cache_mb,
                 view ? "brick cache budget in MiB (per database)"
                      : "brick cache budget in MiB (device memory for cuda)");
  app.add_option("--loader-threads", f.loader_threads,
                 "brick loader threads (0: automatic, three quarters of the cores up to 12)");
  app.add_option("--upload-budget-ms", f.upload_budget_ms,
                 "progressive frames: at most this long moving loaded bricks into the cache per "
                 "frame, the rest in later frames (default 8)");
}

void apply_render_flags(const RenderFlags& f, RenderSettings& s) {
  if (!f.database.empty()) s.database = f.database;
  if (!f.backend.empty()) s.renderer.backend = parse_backend(f.backend, "--backend");
  if (const auto m = parse_mode_or_auto(f.reconstruction, "--reconstruction")) s.draw.mode = m;
  if (!f.effects.empty()) s.draw.effects = parse_effects(f.effects);
  if (!f.transfer_function.empty()) s.transfer.file = f.transfer_function;
  if (f.width) s.image.width = checked_image_edge(*f.width, "--width");
  if (f.height) s.image.height = checked_image_edge(*f.height, "--height");
  if (f.tolerance) s.draw.cut.pixel_tolerance = checked_tolerance(*f.tolerance, "--tolerance");
  if (f.level) s.draw.level = *f.level;  // checked against the database (frame_settings)
  if (f.cache_mb) s.renderer.cache_bytes = checked_cache_bytes(*f.cache_mb, "--cache-mb");
  if (f.loader_threads)
    s.renderer.loader_threads = checked_loader_threads(*f.loader_threads, "--loader-threads");
  if (f.upload_budget_ms)
    s.draw.upload_budget_ms = checked_upload_budget(*f.upload_budget_ms, "--upload-budget-ms");
}

RenderSettings load_render_settings(const RenderFlags& flags) {
  RenderSettings s;
  if (!flags.settings_file.empty()) apply_settings_file(flags.settings_file, s);
  apply_render_flags(flags, s);
  if (s.database.empty())
    throw InputError("no database: give one in the scene file or with --database");
  return s;
}

}  // namespace svx::render
