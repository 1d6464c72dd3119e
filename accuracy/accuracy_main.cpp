// svx-accuracy: what accuracy costs in time (ARCHITECTURE §5, docs/ACCURACY.md). One invocation
// builds one or more databases of one input with one set of build knobs, renders them headless on
// the CPU backend at every octree level (and at pixel tolerances, and with effect sets), and
// appends one JSON line per database to --out: build time, database bytes, split fractions,
// split-plane errors against the scene (analytic inputs), and per frame its time and its error
// against the reference frame.
//
//   svx-accuracy scene  --scene labels|intensity --dims 128 --recon split,nearest,linear ...
//       reference = the exact analytic render of the scene (accuracy/analytic_render.h)
//   svx-accuracy volume data/bonsai.nii.gz --kind intensity --recon split,nearest,linear ...
//       reference = the full-resolution nearest render (leaf level of the nearest pyramid)

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "accuracy/accuracy_scenes.h"
#include "accuracy/analytic_render.h"
#include "accuracy/image_metrics.h"
#include "accuracy/plane_metrics.h"
#include "core/error.h"
#include "core/exit_codes.h"
#include "core/split_names.h"
#include "db/database_reader.h"
#include "db/database_writer.h"
#include "io/value_kind_guess.h"
#include "merge/build_driver.h"
#include "merge/database_metadata.h"
#include "pipeline/loopback_transport.h"
#include "render/image_io.h"
#include "render/render_names.h"
#include "render/renderer.h"
#include "render/transfer_resolve.h"
#include "synth/volume_generator.h"

namespace {

namespace fs = std::filesystem;
using namespace svx;
using Clock = std::chrono::steady_clock;
using render::Rgba;

struct Options {
  std::string scene = "labels";
  std::string input;
  std::string kind = "auto";  // as svx-build: guessed from the input (io/value_kind_guess.h)
  int dims = 128;
  double noise = 6.0;
  std::vector<std::string> recon{"split"};
  // svx-build's defaults (BuildConfig), so the databases measured are the ones users get.
  int n = BuildConfig{}.split.block_width, m = BuildConfig{}.split.overlap,
      mi = -1 /* the value kind's default */, brick = BuildConfig{}.brick_size,
      iterations = BuildConfig{}.split.max_iterations;
  double threshold = BuildConfig{}.split.separation_threshold;
  std::string solver{solver_name(SplitParams{}.solver)};
  // Intensities: error (default) or threshold (the paper).
  std::string construction{split_choice_name(SplitParams{}.choice)};
  std::string inner_construction;  // the inner levels' (empty: as --construction)
  double margin = SplitParams{}.split_margin;
  std::string inner_resample{inner_resample_name(SplitParams{}.inner_resample)};
  bool partial_volume = SplitParams{}.partial_volume;
  bool axis_candidates = SplitParams{}.axis_candidates;
  // The error construction at the inner levels: median or mean.
  std::string inner_values{split_values_name(SplitParams{}.inner_side_values)};
  int width = 320, height = 240, repeat = 3;
  float azimuth = 0.0f;  // degrees the study's view is turned about the vertical axis
  std::vector<float> tolerances;
  std::vector<std::string> effects;
  bool levels = true;
  bool planes = true;
  bool refine_constant = true;  // renderer default is false: see docs/ACCURACY.md
  float extinction = 0.08f;
  std::string work = "out/accuracy-work";
  std::string out = "out/accuracy.jsonl";
  std::string tag;
  std::string png_dir;
  std::string float_dir;   // the frames and the reference as float RGBA (alpha kept)
  std::string png_prefix;  // set per input: scene name or volume file stem
};

Reconstruction parse_recon(const std::string& s) {
  return parse_reconstruction(s, "--recon");
}

struct Built {
  fs::path db;
  BuildReport report;
  double seconds = 0;
};

Built build(const VolumeReader& reader, const BuildConfig& config, const fs::path& out) {
  Built b;
  b.db = out;
  const auto t0 = Clock::now();
  BuildRun run;
  run.input = reader.info().path;
  run.output = out;
  run.overwrite = true;
  run.restart = true;
  LoopbackHub hub(1);
  LoopbackTransport transport(hub, 0);
  b.report = run_build(reader, config, run, transport);
  b.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return b;
}

struct Frame {
  std::vector<Rgba> image;
  render::FrameStats stats;
  double frame_ms = 0, kernel_ms = 0;
};

// What a measured frame varies; the rest is the settings chain's defaults (DrawSettings,
// render/render_settings.h), made into the renderer's FrameSettings by frame_settings() as in
// svx-render and svx-view.
render::DrawSettings draw_settings(const Options& o, render::Mode mode, float tolerance = 0.0f,
                                   uint32_t max_depth = 0xFFFFFFFFu, uint32_t effects = 0) {
  render::DrawSettings d;
  d.mode = mode;
  d.cut.pixel_tolerance = tolerance;
  d.cut.max_depth = max_depth;
  d.cut.refine_constant = o.refine_constant;
  d.effects = effects;
  return d;
}

// One warm-up frame (loads the bricks), then `repeat` timed frames: medians.
Frame render_frame(render::Renderer& r, const render::CameraView& cam,
                   const render::DrawSettings& draw, int repeat) {
  render::FrameSettings fs = render::frame_settings(draw, cam, *draw.mode, r.header());
  fs.count_steps = false;
  Frame f;
  f.stats = r.render(fs, f.image);
  std::vector<double> t, k;
  for (int i = 0; i < repeat; ++i) {
    const render::FrameStats s = r.render(fs, f.image);
    t.push_back(s.seconds * 1e3);
    k.push_back(s.kernel_seconds * 1e3);
    f.stats = s;
  }
  std::sort(t.begin(), t.end());
  std::sort(k.begin(), k.end());
  f.frame_ms = t.empty() ? f.stats.seconds * 1e3 : t[t.size() / 2];
  f.kernel_ms = k.empty() ? f.stats.kernel_seconds * 1e3 : k[k.size() / 2];
  return f;
}

double alpha_rmse(const std::vector<Rgba>& a, const std::vector<Rgba>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += double(a[i].a - b[i].a) * double(a[i].a - b[i].a);
  return std::sqrt(s / double(std::max<std::size_t>(1, a.size())));
}

nlohmann::json error_json(const accuracy::ImageError& e) {
  return {{"rmse", e.rmse},
          {"psnr", e.psnr},
          {"max_abs", e.max_abs},
          {"sil_mean", e.silhouette_mean},
          {"sil_p95", e.silhouette_p95},
          {"sil_max", e.silhouette_max},
          {"sil_xor", e.silhouette_xor}};
}

uint64_t file_bytes(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : uint64_t(n);
}

// Renders one database at every level / tolerance / effect set and returns the JSON record.
nlohmann::json measure(const Options& o, const Built& b, Reconstruction recon,
                       const render::TransferFunction& tf, const render::CameraView& cam,
                       const std::vector<Rgba>& reference, bool labels, const synth::Scene* scene) {
  render::Renderer r(b.db, {});
  const DatabaseHeader& h = r.header();
  render::check_transfer_kind(tf, h.value_kind, "svx-accuracy: the study's transfer function",
                              b.db);
  r.set_transfer_function(tf);
  const render::Mode mode = render::mode_for(recon);
  const DatabaseStats st = r.database().scan();
  nlohmann::json j;
  j["recon"] = std::string(reconstruction_name(recon));
  j["build_seconds"] = b.seconds;
  j["db_file_bytes"] = file_bytes(b.db);
  j["db_stored_bytes"] = st.stored_bytes;
  j["brick_bytes_uncompressed"] = st.uncompressed_bytes;
  j["brick_records"] = st.brick_records;
  j["depth_count"] = h.depth_count;
  j["block_width"] = h.block_width;
  nlohmann::json levels = nlohmann::json::array();
  for (const LevelReport& l : b.report.levels) {
    levels.push_back({{"depth", l.depth},
                      {"level", accuracy::level_of_depth(h, l.depth)},
                      {"cells", l.cells},
                      {"split_cells", l.split_cells},
                      {"stored_bricks", l.stored_bricks},
                      {"stored_bytes", l.stored_bytes}});
  }
  j["levels"] = levels;
  if (scene != nullptr && recon == Reconstruction::kSplit && o.planes) {
    nlohmann::json pe = nlohmann::json::array();
    for (const auto& e : accuracy::plane_errors(r.database(), *scene)) {
      pe.push_back({{"depth", e.depth},
                    {"level", e.level},
                    {"cell_width", e.cell_width},
                    {"cells", e.cells},
                    {"split_cells", e.split_cells},
                    {"spurious", e.spurious},
                    {"plane_outside", e.plane_outside},
                    {"missed", e.missed},
                    {"position_mean", e.position_mean},
                    {"position_rms", e.position_rms},
                    {"position_p95", e.position_p95},
                    {"position_max", e.position_max},
                    {"normal_mean", e.normal_mean},
                    {"normal_p95", e.normal_p95},
                    {"normal_max", e.normal_max}});
    }
    j["plane"] = pe;
  }
  const int w = cam.width, hgt = cam.height;
  auto record = [&](const Frame& f, nlohmann::json extra) {
    nlohmann::json e = error_json(accuracy::compare_images(f.image, reference, w, hgt));
    e["frame_ms"] = f.frame_ms;
    e["kernel_ms"] = f.kernel_ms;
    e["brick_leaves"] = f.stats.cut.brick_leaves;
    e["cut_max_depth"] = f.stats.cut.max_depth;
    e["bleeding"] =
        labels ? nlohmann::json(accuracy::bleeding_pixels(f.image, 1)) : nlohmann::json();
    e["bleeding_reference"] =
        labels ? nlohmann::json(accuracy::bleeding_pixels(reference, 1)) : nlohmann::json();
    e["alpha_rmse"] = alpha_rmse(f.image, reference);
    for (auto it = extra.begin(); it != extra.end(); ++it) e[it.key()] = it.value();
    return e;
  };
  nlohmann::json renders = nlohmann::json::array();
  if (o.levels) {
    for (int d = int(h.depth_count) - 1; d >= 0; --d) {
      const Frame f = render_frame(r, cam, draw_settings(o, mode, 0.0f, uint32_t(d)), o.repeat);
      renders.push_back(
          record(f, {{"what", "level"}, {"depth", d}, {"level", accuracy::level_of_depth(h, d)}}));
      if (!o.png_dir.empty()) {
        fs::create_directories(o.png_dir);
        render::write_png(fs::path(o.png_dir) / fmt::format("{}-{}-{}-L{}.png", o.png_prefix, o.tag,
                                                            reconstruction_name(recon),
                                                            accuracy::level_of_depth(h, d)),
                          f.image, w, hgt, {1, 1, 1});
      }
      if (!o.float_dir.empty()) {
        fs::create_directories(o.float_dir);
        render::write_float_image(
            fs::path(o.float_dir) / fmt::format("{}-{}-{}-L{}.rgba", o.png_prefix, o.tag,
                                                reconstruction_name(recon),
                                                accuracy::level_of_depth(h, d)),
            f.image, w, hgt);
      }
    }
  }
  for (float tol : o.tolerances) {
    const Frame f = render_frame(r, cam, draw_settings(o, mode, tol), o.repeat);
    renders.push_back(record(f, {{"what", "tolerance"}, {"tolerance", tol}}));
  }
  if (!o.effects.empty()) {
    const Frame base = render_frame(r, cam, draw_settings(o, mode), o.repeat);
    for (const std::string& name : o.effects) {
      const uint32_t bits = name == "none" ? 0u : render::parse_effects(name);
      const Frame f =
          render_frame(r, cam, draw_settings(o, mode, 0.0f, 0xFFFFFFFFu, bits), o.repeat);
      auto e = record(f, {{"what", "effects"}, {"effects", name}});
      e["rmse_vs_no_effects"] = accuracy::compare_images(f.image, base.image, w, hgt).rmse;
      renders.push_back(e);
    }
  }
  j["renders"] = renders;
  return j;
}

BuildConfig config_for(const Options& o, ValueKind kind, Reconstruction recon) {
  BuildConfig c;
  c.value_kind = kind;
  c.reconstruction = recon;
  c.split.block_width = o.n;
  c.split.overlap = o.m;
  if (o.mi >= 0) c.inner_overlap = o.mi;
  c.split.separation_threshold = o.threshold;
  c.split.max_iterations = o.iterations;
  c.split.solver = parse_solver(o.solver, "--solver");
  c.split.set_choice(parse_split_choice(o.construction, "--construction"));
  if (!o.inner_construction.empty())
    c.split.inner_choice = parse_split_choice(o.inner_construction, "--inner-construction");
  c.split.split_margin = o.margin;
  c.split.inner_resample = parse_inner_resample(o.inner_resample, "--inner-resample");
  c.split.partial_volume = o.partial_volume;
  c.split.axis_candidates = o.axis_candidates;
  c.split.inner_side_values = parse_split_values(o.inner_values, "--inner-values");
  c.brick_size = o.brick;
  return c;
}

// The knobs as built: the inner overlap resolved for the value kind.
nlohmann::json knobs(const Options& o, ValueKind kind) {
  return {{"n", o.n},
          {"m", o.m},
          {"mi", o.mi >= 0 ? o.mi : BuildConfig::default_inner_overlap(kind)},
          {"brick", o.brick},
          {"threshold", o.threshold},
          {"iterations", o.iterations},
          {"solver", o.solver},
          {"width", o.width},
          {"height", o.height},
          {"azimuth", o.azimuth},
          {"refine_constant", o.refine_constant},
          {"construction", o.construction},
          {"inner_construction", o.inner_construction},
          {"margin", o.margin},
          {"axis_candidates", o.axis_candidates},
          {"inner_values", o.inner_values},
          {"inner_resample", o.inner_resample},
          {"partial_volume", o.partial_volume}};
}

void append(const Options& o, const nlohmann::json& j) {
  if (fs::path(o.out).has_parent_path()) fs::create_directories(fs::path(o.out).parent_path());
  std::ofstream f(o.out, std::ios::app);
  f << j.dump() << "\n";
  if (!f) throw IoError("cannot append to " + o.out);
}

void run_scene(const Options& o) {
  const ValueKind kind = o.scene == "labels" ? ValueKind::kLabel : ValueKind::kIntensity;
  if (o.scene != "labels" && o.scene != "intensity")
    throw InputError("--scene " + o.scene + ": expected labels or intensity");
  const synth::Scene scene = accuracy::accuracy_scene(kind, o.dims, o.noise);
  const fs::path dir = fs::path(o.work) / fmt::format("{}-{}", o.scene, o.dims);
  fs::create_directories(dir);
  const fs::path nhdr = dir / "v.nhdr";
  if (!fs::exists(nhdr)) {
    synth::GenerateOptions go;
    go.sync = false;
    synth::generate_volume(scene, nhdr.string(), go);
  }
  const auto reader = open_volume(nhdr.string());
  const render::CameraView cam = accuracy::study_camera(
      {float(o.dims), float(o.dims), float(o.dims)}, o.width, o.height, o.azimuth);
  for (const std::string& rs : o.recon) {
    const Reconstruction recon = parse_recon(rs);
    const Built b = build(*reader, config_for(o, kind, recon),
                          dir / fmt::format("{}-{}.svxdb", o.tag.empty() ? "db" : o.tag, rs));
    render::TransferFunction tf;
    if (kind == ValueKind::kLabel) {
      std::vector<uint64_t> present(256, 0);
      for (const auto& s : scene.shapes) present[std::size_t(s.value)] = 1;
      tf = accuracy::guard_label_tf(present, o.extinction);
    } else {
      tf = accuracy::intensity_scene_tf();
    }
    const render::TransferTable table(tf, 8);
    const std::vector<Rgba> reference =
        accuracy::to_rgba(accuracy::analytic_render(scene, cam, table.entries()));
    Options named = o;
    named.png_prefix = o.scene;
    nlohmann::json j =
        measure(named, b, recon, tf, cam, reference, kind == ValueKind::kLabel, &scene);
    j["input"] = "scene:" + o.scene;
    j["dims"] = o.dims;
    j["value_kind"] = std::string(value_kind_name(kind));
    j["noise"] = kind == ValueKind::kIntensity ? o.noise : 0.0;
    j["knobs"] = knobs(o, kind);
    j["tag"] = o.tag;
    append(o, j);
    std::cerr << fmt::format("{} {} {}: build {:.2f} s, {} bytes\n", o.tag, o.scene, rs, b.seconds,
                             j["db_file_bytes"].get<uint64_t>());
    std::error_code ec;
    fs::remove(b.db, ec);
  }
}

void run_volume(const Options& o) {
  const auto reader = open_volume(o.input);
  ValueKind kind;
  if (const auto given = parse_value_kind_or_auto(o.kind, "--kind")) {
    kind = *given;
  } else {
    const ValueKindGuess guess = guess_value_kind(*reader);
    kind = guess.kind;
    std::cerr << fmt::format("svx-accuracy: {}: value kind {} (guessed: {}; --kind overrides)\n",
                             o.input, value_kind_name(kind), guess.reason);
  }
  const VolumeInfo& info = reader->info();
  const fs::path dir = fs::path(o.work) / fs::path(o.input).stem().stem();
  fs::create_directories(dir);
  const render::Float3 extent{float(double(info.dims.x) * info.spacing[0]),
                              float(double(info.dims.y) * info.spacing[1]),
                              float(double(info.dims.z) * info.spacing[2])};
  const render::CameraView cam = accuracy::study_camera(extent, o.width, o.height, o.azimuth);
  // The reference: the nearest pyramid's leaf level is the volume itself.
  const Built ref = build(*reader, config_for(o, kind, Reconstruction::kNearest),
                          dir / "reference-nearest.svxdb");
  render::TransferFunction tf;
  if (kind == ValueKind::kLabel) {
    std::vector<uint64_t> counts = ref.report.histogram;  // 8-bit: one bin per value
    if (ref.report.header.value_bits >
        8) {  // 16-bit: the histogram holds high bytes; scan the leaves
      counts.assign(65536, 0);
      const DatabaseReader db(ref.db);
      const uint32_t leaf = uint32_t(db.header().depth_count - 1);
      db.for_each_node([&](const NodeKey& k, const NodeSummary& s) {
        if (k.depth != leaf) return;
        if (s.is_constant()) {
          ++counts[s.min_value];
        } else if (const auto b = db.grid_brick(k)) {
          for (uint16_t v : b->values()) ++counts[v];
        }
      });
    }
    tf = accuracy::guard_label_tf(counts, o.extinction);
  } else {
    tf = render::TransferFunction::from_json(
        default_transfer_function(kind, ref.report.histogram, ref.report.header.value_bits),
        "default transfer function");
  }
  std::vector<Rgba> reference;
  {
    render::Renderer r(ref.db, {});
    r.set_transfer_function(tf);
    // Always the full-resolution leaves, whatever cut the measured frames use.
    render::DrawSettings full = draw_settings(o, render::Mode::kNearest);
    full.cut.refine_constant = true;
    reference = render_frame(r, cam, full, 0).image;
  }
  if (!o.float_dir.empty()) {
    fs::create_directories(o.float_dir);
    render::write_float_image(
        fs::path(o.float_dir) /
            fmt::format("{}-reference.rgba", fs::path(o.input).stem().stem().string()),
        reference, o.width, o.height);
  }
  for (const std::string& rs : o.recon) {
    const Reconstruction recon = parse_recon(rs);
    const Built b = recon == Reconstruction::kNearest ? ref
                                                      : build(*reader, config_for(o, kind, recon),
                                                              dir / fmt::format("{}.svxdb", rs));
    Options named = o;
    named.png_prefix = fs::path(o.input).stem().stem().string();
    nlohmann::json j =
        measure(named, b, recon, tf, cam, reference, kind == ValueKind::kLabel, nullptr);
    j["input"] = o.input;
    j["dims"] = {info.dims.x, info.dims.y, info.dims.z};
    j["value_kind"] = std::string(value_kind_name(kind));
    j["knobs"] = knobs(o, kind);
    j["tag"] = o.tag;
    append(o, j);
    std::cerr << fmt::format("{} {} {}: build {:.2f} s\n", o.tag, o.input, rs, b.seconds);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"svx-accuracy: build, render and measure against ground truth (docs/ACCURACY.md)"};
  app.require_subcommand(1);
  Options o;
  auto common = [&](CLI::App* c) {
    c->add_option("--recon", o.recon, "split, nearest, linear (several: one database each)")
        ->delimiter(',');
    c->add_option("--block-width,-N", o.n, "N (2, 4)");
    c->add_option("--overlap,-M", o.m, "M of the leaves (0-2)");
    c->add_option("--inner-overlap", o.mi,
                  "M of the inner levels (0-2; default: 2 for intensities, 0 for labels)");
    c->add_option("--brick-size", o.brick, "S: split voxels per brick edge");
    c->add_option("--threshold", o.threshold, "2-means separation threshold");
    c->add_option("--iterations", o.iterations, "Lloyd iteration cap");
    c->add_option("--solver", o.solver, "lloyd or exact");
    c->add_option("--construction", o.construction,
                  "intensities: error (fit to the block's own samples) or threshold (the paper)");
    c->add_option("--inner-construction", o.inner_construction,
                  "the inner levels': error or threshold");
    c->add_option("--margin", o.margin, "construction error: required relative error reduction");
    c->add_option("--inner-resample", o.inner_resample, "intensities: mean or dominant");
    c->add_flag("!--no-partial-volume", o.partial_volume, "construction error: plane mid-gap");
    c->add_option("--inner-values", o.inner_values,
                  "construction error, inner levels: median or mean");
    c->add_flag("!--no-axis-candidates", o.axis_candidates, "construction error: no axis normals");
    c->add_option("--width", o.width);
    c->add_option("--height", o.height);
    c->add_option("--repeat", o.repeat, "timed frames per measurement (median)");
    c->add_option("--tolerances", o.tolerances, "pixel tolerances to render at")->delimiter(',');
    c->add_option("--effects", o.effects, "effect sets (none, shading, shading+specular, ...)")
        ->delimiter(',');
    c->add_flag("!--no-levels", o.levels, "skip the per-level renders");
    c->add_flag("!--no-planes", o.planes, "skip the split-plane metrics");
    c->add_flag("!--keep-constant-leaves", o.refine_constant,
                "the renderer's default cut: constant nodes are never refined");
    c->add_option("--extinction", o.extinction, "label extinction per world unit");
    c->add_option("--work", o.work, "work directory (volumes, databases)");
    c->add_option("--out", o.out, "JSON lines file to append to");
    c->add_option("--tag", o.tag, "name of this measurement");
    c->add_option("--png-dir", o.png_dir, "write the per-level frames as PNG here");
    c->add_option("--azimuth", o.azimuth, "turn the view about the vertical axis (degrees)");
    c->add_option("--float-dir", o.float_dir,
                  "write the per-level frames (and a volume's reference) as float RGBA here");
  };
  CLI::App* sc = app.add_subcommand("scene", "an analytic scene, exact reference");
  sc->add_option("--scene", o.scene, "labels or intensity");
  sc->add_option("--dims", o.dims, "volume edge (voxels)");
  sc->add_option("--noise", o.noise, "intensity noise sigma");
  common(sc);
  CLI::App* vc = app.add_subcommand("volume", "a real volume, full-resolution reference");
  vc->add_option("input", o.input)->required();
  vc->add_option("--kind", o.kind, "label, intensity or auto (default: guessed, as svx-build)");
  common(vc);
  CLI11_PARSE(app, argc, argv);
  // "shading+specular" on the command line (commas separate the sets).
  for (std::string& e : o.effects) std::replace(e.begin(), e.end(), '+', ',');
  return svx::exit_code::run_guarded("svx-accuracy", [&] {
    if (*sc) run_scene(o);
    if (*vc) run_volume(o);
    return svx::exit_code::kOk;
  });
}
