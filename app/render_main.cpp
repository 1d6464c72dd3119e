// svx-render: headless rendering of an octree database (ARCHITECTURE §4). A scene file
// (configs/scenes/*.toml, docs/RENDERING.md) gives the camera or camera path, transfer
// function, lighting, tolerance, mode and effects; flags override it. Writes PNG frames, an
// optional float image and a stats JSON with one entry per frame.

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/error.h"
#include "render/image_io.h"
#include "render/renderer.h"
#include "render/scene_file.h"

namespace {

namespace fs = std::filesystem;
using namespace svx::render;

struct Options {
  std::string scene;
  std::string database;
  std::string output = "render.png";
  std::string float_output;
  std::string stats_output;
  std::string backend = "cpu";
  std::string reconstruction;
  std::string effects;
  std::optional<int> width, height;
  std::optional<float> tolerance;
  std::optional<int> level;
  std::optional<int64_t> cache_mb;
  int repeat = 1;
  int loader_threads = 0;
  bool progressive = false;
};

std::string frame_path(const std::string& base, int frame, int frames) {
  if (frames <= 1) return base;
  const fs::path p(base);
  return (p.parent_path() / fmt::format("{}_{:04d}{}", p.stem().string(), frame, p.extension().string())).string();
}

int run(const Options& o) {
  SceneSpec scene;
  if (!o.scene.empty()) scene = load_scene(o.scene);
  if (!o.database.empty()) scene.database = o.database;
  if (scene.database.empty()) throw svx::InputError("no database: give one in the scene file or with --database");
  if (scene.keyframes.empty()) {  // no scene file: the scene files' default orbit
    CameraKey orbit;
    orbit.orbit = true;
    scene.keyframes.push_back(orbit);
  }
  if (o.width) scene.width = *o.width;
  if (o.height) scene.height = *o.height;
  if (o.tolerance) scene.pixel_tolerance = *o.tolerance;
  if (o.level) scene.level = *o.level;
  if (o.cache_mb) scene.cache_bytes = uint64_t(*o.cache_mb) << 20;
  if (!o.effects.empty()) scene.effects = parse_effects(o.effects);
  if (!o.reconstruction.empty() && o.reconstruction != "auto") {
    scene.mode = parse_mode(o.reconstruction);
    if (!scene.mode) throw svx::InputError("--reconstruction must be auto, split, nearest or linear");
  }
  if (o.progressive) scene.wait_complete = false;

  RendererOptions ro;
  ro.cache_bytes = scene.cache_bytes;
  ro.loader_threads = o.loader_threads;
  if (o.backend == "cuda") {
    ro.backend = BackendKind::kCuda;
  } else if (o.backend != "cpu") {
    throw svx::InputError("--backend must be cpu or cuda");
  }
  const auto open_start = std::chrono::steady_clock::now();
  Renderer renderer(scene.database, ro);
  const svx::DatabaseHeader& h = renderer.header();
  if (scene.transfer) {
    renderer.set_transfer_function(*scene.transfer);
  } else {
    const nlohmann::json meta = renderer.database().metadata();
    if (!meta.contains("transfer_function"))
      throw svx::InputError(scene.database.string() + ": the scene gives no transfer function and the database metadata has none");
    const std::string where = scene.database.string() + ": metadata transfer_function";
    renderer.set_transfer_function(TransferFunction::from_json(meta["transfer_function"], where.c_str()));
  }

  FrameSettings fs;
  fs.params.mode = scene.mode.value_or(renderer.default_mode());
  fs.params.opacity_cutoff = scene.opacity_cutoff;
  fs.params.step_cells = scene.step_cells;
  fs.params.lighting = scene.lighting;
  fs.effects = scene.effects;
  fs.pixel_tolerance = scene.pixel_tolerance;
  fs.wait_complete = scene.wait_complete;
  if (scene.level) fs.level = checked_level(*scene.level, h, "--level");

  nlohmann::json stats = {{"database", scene.database.string()},
                          {"backend", renderer.backend().name()},
                          {"device", renderer.backend().device_description()},
                          {"width", scene.width},
                          {"height", scene.height},
                          {"mode", mode_name(fs.params.mode)},
                          {"effects", effects_name(fs.effects)},
                          {"pixel_tolerance", fs.pixel_tolerance},
                          {"level", scene.level ? nlohmann::json(*scene.level) : nlohmann::json()},
                          {"cache_bytes", scene.cache_bytes},
                          {"frames", nlohmann::json::array()}};
  std::vector<Rgba> image;
  uint64_t broken_frames = 0;
  std::optional<BrokenBrick> first_broken;
  for (int f = 0; f < scene.frames; ++f) {
    fs.camera = scene_camera(scene, f, h);
    for (int r = 0; r < std::max(1, o.repeat); ++r) {
      const FrameStats s = renderer.render(fs, image);
      nlohmann::json j = to_json(s);
      j["path_frame"] = f;
      if (f == 0 && r == 0)
        j["since_open_ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - open_start).count();
      stats["frames"].push_back(j);
      // A corrupt or missing record is never a silent wrong image: named here, exit status 1.
      for (const BrokenBrick& b : s.broken_bricks) {
        std::cerr << fmt::format("svx-render: error: {}: frame {}: {}\n", scene.database.string(), f, describe(b));
      }
      if (s.broken > s.broken_bricks.size()) {
        std::cerr << fmt::format("svx-render: error: {}: frame {}: {} more broken bricks\n", scene.database.string(),
                                 f, s.broken - s.broken_bricks.size());
      }
      if (s.broken > 0) {
        ++broken_frames;
        if (!first_broken) first_broken = s.broken_bricks.front();
      }
      std::cerr << fmt::format("frame {} ({}): {:.1f} ms, cut {} bricks{}, {} uploaded, {} DDA steps\n", f, r,
                               s.seconds * 1e3, s.cut.brick_leaves, s.cut.budget_limited ? " (budget-limited)" : "",
                               s.bricks_uploaded, s.dda_steps);
      if (fs.level && s.cut.budget_limited)
        std::cerr << fmt::format("svx-render: level {} needs more bricks than the cache holds: "
                                 "parts are drawn coarser (raise --cache-mb)\n", *fs.level);
    }
    write_png(frame_path(o.output, f, scene.frames), image, scene.width, scene.height, scene.background);
    if (!o.float_output.empty())
      write_float_image(frame_path(o.float_output, f, scene.frames), image, scene.width, scene.height);
  }
  nlohmann::json kernels = nlohmann::json::object();
  for (const auto& [name, t] : renderer.backend().timer().times())
    kernels[name] = {{"total_ms", t.seconds * 1e3}, {"last_ms", t.last * 1e3}, {"launches", t.launches}};
  stats["kernels"] = kernels;
  if (!o.stats_output.empty()) {
    std::ofstream out(o.stats_output);
    out << stats.dump(2) << "\n";
    if (!out) throw svx::IoError(o.stats_output + ": cannot write stats");
  }
  if (broken_frames > 0) {
    std::cerr << fmt::format("svx-render: error: {}: {} of {} frames drew bricks whose record is corrupt or "
                             "missing (first: {}); the images are not the database's rendering\n",
                             scene.database.string(), broken_frames, stats["frames"].size(),
                             describe(*first_broken));
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svx-render: render an svx octree database headless (PNG, float image, stats JSON)"};
  Options o;
  app.add_option("scene", o.scene, "scene file (configs/scenes/*.toml, docs/RENDERING.md)");
  app.add_option("-d,--database", o.database, "database (.svxdb); overrides the scene's");
  app.add_option("-o,--output", o.output, "PNG output (camera paths: NAME_0000.png …)");
  app.add_option("--float", o.float_output, "float32 RGBA output (+ FILE.json header)");
  app.add_option("--stats", o.stats_output, "stats JSON output");
  app.add_option("--backend", o.backend, "cpu (TBB, the reference) or cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  app.add_option("--reconstruction", o.reconstruction, "auto, split, nearest or linear (must suit the database)");
  app.add_option("--effects", o.effects, "comma list: shading,specular,fog,boundary (or none)");
  app.add_option("--width", o.width, "image width");
  app.add_option("--height", o.height, "image height");
  app.add_option("--tolerance", o.tolerance, "LOD pixel tolerance (projected cell size, pixels)");
  app.add_option("--level", o.level,
                 "draw exactly octree depth K (0 = root, as `svx info` lists them) instead of the LOD cut");
  app.add_option("--cache-mb", o.cache_mb, "brick cache budget in MiB (device memory for cuda)");
  app.add_option("--repeat", o.repeat, "render each frame this many times (steady-state timing)");
  app.add_option("--loader-threads", o.loader_threads, "brick loader threads (0: automatic, half the cores up to 4)");
  app.add_flag("--progressive", o.progressive, "do not wait for bricks: draw resident ancestors meanwhile");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(o);
  } catch (const svx::render::DeviceError& e) {
    std::cerr << "svx-render: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "svx-render: " << e.what() << "\n";
    return 1;
  }
}
