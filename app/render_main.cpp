// svx-render: headless rendering of an octree database (ARCHITECTURE §4). A scene file
// (configs/scenes/*.toml, docs/RENDERING.md) gives the camera or camera path, transfer
// function, lighting, tolerance, mode and effects; flags override it (one settings chain,
// render/render_settings.h, shared with svx-view). Writes PNG frames, an
// optional float image and a stats JSON with one entry per frame.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_set>

#include "core/error.h"
#include "core/exit_codes.h"
#include "render/image_io.h"
#include "render/render_flags.h"
#include "render/render_names.h"
#include "render/renderer.h"
#include "render/transfer_resolve.h"

namespace {

namespace fs = std::filesystem;
using namespace svx::render;

struct Options {
  RenderFlags render;  // the flags svx-view shares (render/render_flags.h)
  std::string output = "render.png";
  std::string float_output;
  std::string stats_output;
  int repeat = 1;
  bool progressive = false;
};

std::string frame_path(const std::string& base, int frame, int frames) {
  if (frames <= 1) return base;
  const fs::path p(base);
  return (p.parent_path() /
          fmt::format("{}_{:04d}{}", p.stem().string(), frame, p.extension().string()))
      .string();
}

int run(const Options& o) {
  RenderSettings settings = load_render_settings(o.render);
  if (o.progressive) settings.draw.wait_complete = false;

  const auto open_start = std::chrono::steady_clock::now();
  Renderer renderer(settings.database, settings.renderer);
  const svx::DatabaseHeader& h = renderer.header();
  renderer.set_transfer_function(resolve_transfer_function(
      settings.transfer, h, renderer.database().metadata(), settings.database));
  const double open_total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - open_start)
          .count();
  FrameSettings fs = frame_settings(settings.draw, CameraView{}, renderer.default_mode(), h);
  const ImageSettings& image = settings.image;
  const int frames = settings.camera.frames;

  nlohmann::json stats = {
      {"database", settings.database.string()},
      {"width", image.width},
      {"height", image.height},
      {"mode", mode_name(fs.params.mode)},
      {"effects", effects_name(fs.effects)},
      {"pixel_tolerance", fs.cut.pixel_tolerance},
      {"level", settings.draw.level ? nlohmann::json(*settings.draw.level) : nlohmann::json()},
      {"cache_bytes", settings.renderer.cache_bytes},
      {"frames", nlohmann::json::array()}};
  // Frames go to the PNG as 8-bit pixels (composited where they were rendered: a quarter of the
  // float frame's bytes leave the GPU); the float frame only when it is written too.
  const bool float_frames = !o.float_output.empty();
  std::vector<Rgba> pixels;
  std::vector<Rgba8> pixels8(float_frames ? 0
                                          : std::size_t(image.width) * std::size_t(image.height));
  const Rgba8Target target{reinterpret_cast<uint8_t*>(pixels8.data()), 4 * std::size_t(image.width),
                           Float3{image.background[0], image.background[1], image.background[2]},
                           true};
  uint64_t broken_frames = 0;
  std::optional<BrokenBrick> first_broken;
  std::unordered_set<svx::NodeKey, svx::NodeKeyHash> reported;
  // Progressive frames are timed as frames of a running renderer (none waits for the disk): the
  // backend is waited for here, not inside the first of them. Waited-for frames keep the overlap
  // of its making with their bricks' loading.
  if (o.progressive) (void)renderer.backend();
  for (int f = 0; f < frames; ++f) {
    fs.camera = path_camera(settings, f, h);
    for (int r = 0; r < std::max(1, o.repeat); ++r) {
      const FrameStats s =
          float_frames ? renderer.render(fs, pixels) : renderer.render_rgba8(fs, target);
      nlohmann::json j = to_json(s);
      j["path_frame"] = f;
      if (f == 0 && r == 0)
        j["since_open_ms"] =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - open_start)
                .count();
      stats["frames"].push_back(j);
      // A corrupt or missing record is never a silent wrong image: named here (each brick once,
      // however many frames and repeats draw it), exit status 1.
      uint64_t unlisted = s.broken - s.broken_bricks.size();
      for (const BrokenBrick& b : s.broken_bricks) {
        if (!reported.insert(b.key).second) continue;
        std::cerr << fmt::format("svx-render: error: {}: frame {}: {}\n",
                                 settings.database.string(), f, describe(b));
      }
      if (unlisted > 0 && r == 0) {
        std::cerr << fmt::format("svx-render: error: {}: frame {}: {} more broken bricks\n",
                                 settings.database.string(), f, unlisted);
      }
      if (s.broken > 0) {
        ++broken_frames;
        if (!first_broken) first_broken = s.broken_bricks.front();
      }
      std::cerr << fmt::format(
          "frame {} ({}): {:.1f} ms, cut {} bricks{}, {} uploaded, {} DDA steps\n", f, r,
          s.seconds * 1e3, s.cut.brick_leaves, s.cut.budget_limited ? " (budget-limited)" : "",
          s.bricks_uploaded, s.dda_steps);
      if (fs.level && s.cut.budget_limited)
        std::cerr << fmt::format(
            "svx-render: level {} needs more bricks than the cache holds: "
            "parts are drawn coarser (raise --cache-mb)\n",
            *fs.level);
    }
    if (float_frames) {
      write_png(frame_path(o.output, f, frames), pixels, image.width, image.height,
                image.background);
      write_float_image(frame_path(o.float_output, f, frames), pixels, image.width, image.height);
    } else {
      write_png(frame_path(o.output, f, frames), pixels8, image.width, image.height);
    }
  }
  // The backend was made while the first frame loaded its bricks (render/renderer.h's OpenStats):
  // what opening cost, known once that frame has waited for it.
  stats["backend"] = renderer.backend().name();
  stats["device"] = renderer.backend().device_description();
  const OpenStats& opened = renderer.open_stats();
  stats["open_ms"] = {{"backend", opened.backend_ms},     {"database", opened.database_ms},
                      {"summaries", opened.summaries_ms}, {"pool", opened.pool_ms},
                      {"waited", opened.waited_ms},       {"total", open_total_ms}};
  nlohmann::json kernels = nlohmann::json::object();
  for (const auto& [name, t] : renderer.backend().timer().times())
    kernels[name] = {
        {"total_ms", t.seconds * 1e3}, {"last_ms", t.last * 1e3}, {"launches", t.launches}};
  stats["kernels"] = kernels;
  if (!o.stats_output.empty()) {
    std::ofstream out(o.stats_output);
    out << stats.dump(2) << "\n";
    if (!out) throw svx::IoError(o.stats_output + ": cannot write stats");
  }
  if (broken_frames > 0) {
    std::cerr << fmt::format(
        "svx-render: error: {}: {} of {} frames drew bricks whose record is corrupt or "
        "missing (first: {}); the images are not the database's rendering\n",
        settings.database.string(), broken_frames, stats["frames"].size(), describe(*first_broken));
    return svx::exit_code::kError;
  }
  return svx::exit_code::kOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svx-render: render an svx octree database headless (PNG, float image, stats JSON)"};
  Options o;
  add_render_flags(app, o.render, FlagProgram::kRender);
  app.add_option("-o,--output", o.output, "PNG output (camera paths: NAME_0000.png …)");
  app.add_option("--float", o.float_output, "float32 RGBA output (+ FILE.json header)");
  app.add_option("--stats", o.stats_output, "stats JSON output");
  app.add_option("--repeat", o.repeat, "render each frame this many times (steady-state timing)");
  app.add_flag("--progressive", o.progressive,
               "do not wait for bricks: draw resident ancestors meanwhile");
  CLI11_PARSE(app, argc, argv);
  return svx::exit_code::run_guarded("svx-render", [&] { return run(o); });
}
