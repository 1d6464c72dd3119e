// The settings chain (render/render_settings.h): one default for each knob, the scene file over
// the defaults, the flags over the file through the one applier svx-render and svx-view share
// (render/render_flags.h), frame_settings(); and the one transfer-function resolver
// (render/transfer_resolve.h), which refuses a transfer function of the other kind.

#include <gtest/gtest.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/error.h"
#include "render/render_flags.h"
#include "render/settings_file.h"
#include "render/transfer_resolve.h"
#include "tests/support/error_of.h"
#include "tests/support/temp_dir.h"

namespace {

using svx::testing::error_of;

namespace fs = std::filesystem;
using namespace svx::render;

// The flags as CLI11 parses them for `program args…`.
RenderSettings settings_from(const std::vector<std::string>& args,
                             FlagProgram program = FlagProgram::kRender) {
  CLI::App app{"test"};
  RenderFlags flags;
  add_render_flags(app, flags, program);
  std::vector<std::string> argv = args;
  std::reverse(argv.begin(), argv.end());  // CLI11's vector form takes them last first
  app.parse(argv);
  return load_render_settings(flags);
}

TransferFunction label_tf() {
  return TransferFunction::from_json(
      nlohmann::json{{"type", "label"}, {"labels", {{{"value", 1}, {"color", {1, 0, 0}}}}}}, "t");
}
TransferFunction intensity_tf() {
  return TransferFunction::from_json(
      nlohmann::json{{"type", "intensity"}, {"points", {{{"value", 0}}, {{"value", 255}}}}}, "t");
}

svx::DatabaseHeader header(svx::ValueKind kind, uint8_t depths = 3) {
  svx::DatabaseHeader h;
  h.value_kind = kind;
  h.depth_count = depths;
  h.reconstruction = svx::Reconstruction::kSplit;
  return h;
}

TEST(RenderSettings, OneDefaultForEachKnob) {
  const RenderSettings s;
  EXPECT_EQ(s.draw.cut.pixel_tolerance, CutSettings{}.pixel_tolerance);
  EXPECT_EQ(FrameSettings{}.cut.pixel_tolerance, CutSettings{}.pixel_tolerance);
  EXPECT_EQ(s.draw.cut.pixel_tolerance, 1.0f);
  EXPECT_EQ(s.draw.params.step_cells, RenderParams{}.step_cells);
  EXPECT_EQ(s.renderer.cache_bytes, RendererOptions{}.cache_bytes);
  EXPECT_EQ(s.image.width, 800);
  EXPECT_EQ(s.image.height, 600);
  ASSERT_EQ(s.camera.keyframes.size(), 1u);
  EXPECT_TRUE(s.camera.keyframes[0].orbit);
  EXPECT_FALSE(s.draw.mode.has_value());
  EXPECT_TRUE(s.draw.wait_complete);
  EXPECT_EQ(s.draw.upload_budget_ms, FrameSettings{}.upload_budget_ms);
}

TEST(RenderSettings, FlagsApplyOverTheSceneFile) {
  const svx::testing::TempDir dir("render-settings");
  const std::string scene = dir.file("s.toml");
  std::ofstream(scene) << "database = \"from-file.svxdb\"\n"
                       << "[image]\nwidth = 100\nheight = 50\n"
                       << "[render]\npixel_tolerance = 2.0\nreconstruction = \"nearest\"\n"
                       << "cache_mb = 16\nlevel = 1\nupload_budget_ms = 3.5\n"
                       << "[effects]\nshading = true\n";
  const RenderSettings file = settings_from({scene});
  EXPECT_EQ(file.database, "from-file.svxdb");
  EXPECT_EQ(file.image.width, 100);
  EXPECT_EQ(file.image.height, 50);
  EXPECT_EQ(file.draw.cut.pixel_tolerance, 2.0f);
  EXPECT_EQ(file.draw.mode, Mode::kNearest);
  EXPECT_EQ(file.draw.level, 1);
  EXPECT_EQ(file.draw.effects, parse_effects("shading"));
  EXPECT_EQ(file.renderer.cache_bytes, uint64_t(16) << 20);
  EXPECT_EQ(file.draw.upload_budget_ms, 3.5);
  EXPECT_EQ(frame_settings(file.draw, CameraView{}, Mode::kSplit, header(svx::ValueKind::kLabel))
                .upload_budget_ms,
            3.5);

  const RenderSettings flagged = settings_from({scene,        "-d",
                                                "flag.svxdb", "--width",
                                                "64",         "--tolerance",
                                                "0.5",        "--effects",
                                                "fog",        "--reconstruction",
                                                "trilinear",  "--level",
                                                "0",          "--cache-mb",
                                                "8",          "--loader-threads",
                                                "2",          "--backend",
                                                "cpu",        "--tf",
                                                "tf.json",    "--upload-budget-ms",
                                                "0"});
  EXPECT_EQ(flagged.database, "flag.svxdb");
  EXPECT_EQ(flagged.image.width, 64);
  EXPECT_EQ(flagged.image.height, 50);  // the file's
  EXPECT_EQ(flagged.draw.cut.pixel_tolerance, 0.5f);
  EXPECT_EQ(flagged.draw.effects, parse_effects("fog"));
  EXPECT_EQ(flagged.draw.mode, Mode::kTrilinear);
  EXPECT_EQ(flagged.draw.level, 0);
  EXPECT_EQ(flagged.renderer.cache_bytes, uint64_t(8) << 20);
  EXPECT_EQ(flagged.renderer.loader_threads, 2);
  EXPECT_EQ(flagged.renderer.backend, BackendKind::kCpu);
  EXPECT_EQ(flagged.transfer.file, "tf.json");
  EXPECT_EQ(flagged.draw.upload_budget_ms, 0.0);

  // --reconstruction auto keeps the file's mode (as before the settings chain).
  EXPECT_EQ(settings_from({scene, "--reconstruction", "auto"}).draw.mode, Mode::kNearest);
  // The viewer registers the same flags.
  EXPECT_EQ(settings_from({scene, "--tolerance", "3"}, FlagProgram::kView).draw.cut.pixel_tolerance,
            3.0f);
}

TEST(RenderSettings, FlagErrorsNameTheFlag) {
  EXPECT_EQ(error_of([] { settings_from({}); }),
            "no database: give one in the scene file or with --database");
  EXPECT_EQ(error_of([] {
              settings_from({"-d", "a.svxdb", "--reconstruction", "cubic"});
            }),
            "--reconstruction cubic: expected auto, split, nearest or trilinear (or linear)");
  EXPECT_NE(error_of([] {
              settings_from({"-d", "a.svxdb", "--effects", "glow"});
            }).find("unknown effect 'glow'"),
            std::string::npos);
  EXPECT_THROW(settings_from({"-d", "a.svxdb", "--backend", "gpu"}), CLI::ValidationError);
}

// A value out of range is refused where it is set, by the same check for the flag and the scene
// file's key (before: --width -3 asked std::vector for ~2^64 elements, --cache-mb -5 for a cache
// of ~2^64 bytes, --tolerance nan and a file's `step = 0` were taken as they were).
TEST(RenderSettings, RangesCheckedForFlagsAndFileAlike) {
  auto flag_error = [](std::vector<std::string> args) {
    args.insert(args.begin(), {"-d", "a.svxdb"});
    return error_of([&] { settings_from(args); });
  };
  EXPECT_EQ(flag_error({"--width", "-3"}), "--width -3: expected 1 to 32768 pixels");
  EXPECT_EQ(flag_error({"--height", "0"}), "--height 0: expected 1 to 32768 pixels");
  EXPECT_EQ(flag_error({"--width", "40000"}), "--width 40000: expected 1 to 32768 pixels");
  EXPECT_EQ(flag_error({"--tolerance", "nan"}),
            "--tolerance nan: expected a pixel tolerance above 0 (1: a cell per pixel)");
  EXPECT_EQ(flag_error({"--tolerance", "-1"}),
            "--tolerance -1: expected a pixel tolerance above 0 (1: a cell per pixel)");
  EXPECT_EQ(flag_error({"--cache-mb", "-5"}), "--cache-mb -5: expected 1 to 16777216 MiB");
  EXPECT_EQ(flag_error({"--loader-threads", "-2"}),
            "--loader-threads -2: expected 0 (automatic) to 256 threads");
  EXPECT_EQ(flag_error({"--upload-budget-ms", "-1"}),
            "--upload-budget-ms -1: expected 0 to 10000 ms");
  EXPECT_EQ(flag_error({"--upload-budget-ms", "nan"}),
            "--upload-budget-ms nan: expected 0 to 10000 ms");
  EXPECT_EQ(flag_error({"--width", "64", "--cache-mb", "2"}), "");

  const fs::path dir = svx::testing::fresh_temp_dir("settings-ranges");
  auto file_error = [&](const std::string& text) {
    std::ofstream(dir / "s.toml") << "database = \"a.svxdb\"\n" << text;
    return error_of([&] { load_settings_file(dir / "s.toml"); });
  };
  const std::string f = (dir / "s.toml").string();
  EXPECT_EQ(file_error("[image]\nwidth = 0\n"),
            f + ":3:9: image.width 0: expected 1 to 32768 pixels");
  EXPECT_EQ(file_error("[image]\nheight = 4294967297\n"),
            f + ":3:10: image.height 4294967297: expected 1 to 32768 pixels");
  EXPECT_EQ(file_error("[render]\nstep = 0.0\n"),
            f + ":3:8: render.step 0: expected 1/64 to 8 cells");
  EXPECT_EQ(file_error("[render]\nearly_termination = 1.5\n"),
            f + ":3:21: render.early_termination 1.5: expected an opacity in (0, 1]");
  EXPECT_EQ(file_error("[render]\nupload_budget_ms = 1e9\n"),
            f + ":3:20: render.upload_budget_ms 1000000000: expected 0 to 10000 ms");
  EXPECT_EQ(file_error("[render]\ncache_mb = -1\n"),
            f + ":3:12: render.cache_mb -1: expected 1 to 16777216 MiB");
  EXPECT_EQ(file_error("[render]\npixel_tolerance = 0.0\n"),
            f + ":3:19: render.pixel_tolerance 0: expected a pixel tolerance above 0 (1: a cell "
                "per pixel)");
  // Wrong types and misspelt keys are refused at their line, never replaced by a default.
  EXPECT_EQ(file_error("[image]\nwidth = \"wide\"\n"),
            f + ":3:9: [image]: 'width' must be an integer");
  EXPECT_EQ(file_error("[image]\nwidht = 64\n"),
            f + ":3:1: [image]: unknown key 'widht' (expected one of: width, height, background)");
  EXPECT_EQ(file_error("[camera_path]\nframes = 1e300\n"),
            f + ":3:10: [camera_path]: 'frames' must be an integer");
  EXPECT_EQ(file_error("[effects]\nshading = 1\n"),
            f + ":3:11: [effects]: 'shading' must be true or false");
  EXPECT_EQ(file_error("[render]\nlevel = 40\n"),
            f + ":3:9: [render]: 'level' must be an integer in [0, 31], not 40");
  EXPECT_EQ(file_error("render = 1\n"), f + ":2:10: 'render' must be a table");
  fs::remove_all(dir);
}

TEST(RenderSettings, FrameSettingsResolveModeAndCheckLevel) {
  DrawSettings d;
  d.effects = parse_effects("shading");
  d.cut.pixel_tolerance = 2.5f;
  const svx::DatabaseHeader h = header(svx::ValueKind::kLabel);
  FrameSettings fs = frame_settings(d, CameraView{}, Mode::kNearest, h);
  EXPECT_EQ(fs.params.mode, Mode::kNearest);  // auto: what the database holds
  EXPECT_EQ(fs.cut.pixel_tolerance, 2.5f);
  EXPECT_EQ(fs.effects, d.effects);
  EXPECT_FALSE(fs.level.has_value());
  d.mode = Mode::kSplit;
  d.level = 2;
  fs = frame_settings(d, CameraView{}, Mode::kNearest, h);
  EXPECT_EQ(fs.params.mode, Mode::kSplit);
  EXPECT_EQ(fs.level, 2u);
  d.level = 3;
  EXPECT_EQ(error_of([&] { frame_settings(d, CameraView{}, Mode::kNearest, h); }),
            "--level 3: the database's levels are depths 0 (root) to 2 (leaves)");
}

TEST(TransferResolve, FirstGivenSourceWins) {
  const svx::testing::TempDir dir("tf-resolve");
  const fs::path file = dir.path() / "tf.json";
  std::ofstream(file) << intensity_tf().to_json().dump();
  const nlohmann::json meta = {{"transfer_function", intensity_tf().to_json()}};
  const svx::DatabaseHeader h = header(svx::ValueKind::kIntensity);
  TransferSource src;
  EXPECT_EQ(resolve_transfer_function(src, h, meta, "db.svxdb").to_json(),
            intensity_tf().to_json());
  src.inline_tf = intensity_tf();
  src.inline_tf->points[0].extinction = 0.25f;
  src.inline_file = "s.toml";
  EXPECT_EQ(resolve_transfer_function(src, h, meta, "db.svxdb").points[0].extinction, 0.25f);
  src.file = file;
  EXPECT_EQ(resolve_transfer_function(src, h, meta, "db.svxdb").points[0].extinction, 0.0f);
  EXPECT_NE(error_of([&] {
              resolve_transfer_function(TransferSource{}, h, nlohmann::json::object(), "db.svxdb");
            }).find("db.svxdb: no transfer function"),
            std::string::npos);
}

TEST(TransferResolve, RefusesTheOtherKindNamingFileAndKinds) {
  const svx::testing::TempDir dir("tf-kind");
  const fs::path file = dir.path() / "labels.json";
  std::ofstream(file) << label_tf().to_json().dump();
  TransferSource src;
  src.file = file;
  const svx::DatabaseHeader intensities = header(svx::ValueKind::kIntensity);
  EXPECT_EQ(
      error_of([&] {
        resolve_transfer_function(src, intensities, nlohmann::json::object(), "i.svxdb");
      }),
      file.string() + ": a transfer function for label data, but i.svxdb holds intensity data");
  TransferSource inl;
  inl.inline_tf = intensity_tf();
  inl.inline_file = "scene.toml";
  EXPECT_EQ(error_of([&] {
              resolve_transfer_function(inl, header(svx::ValueKind::kLabel),
                                        nlohmann::json::object(), "l.svxdb");
            }),
            "scene.toml: [transfer_function]: a transfer function for intensity data, but "
            "l.svxdb holds label data");
  const nlohmann::json meta = {{"transfer_function", label_tf().to_json()}};
  EXPECT_NE(error_of([&] {
              resolve_transfer_function(TransferSource{}, intensities, meta, "i.svxdb");
            }).find("i.svxdb: metadata transfer_function: a transfer function for label data"),
            std::string::npos);
}

// The fuzz campaign's finding (2026-12-21): "opacity.5 = 0" in a scene's label entry makes
// 'opacity' a table, and the JSON reading under it threw nlohmann's type_error, not an svx
// error. Every key of the wrong type, and every key the format does not have, is an InputError
// naming the entry and the key.
TEST(TransferFunctionJson, WrongTypesAndUnknownKeysAreInputErrors) {
  using nlohmann::json;
  auto error = [](const json& j) {
    return error_of<svx::InputError>([&] { TransferFunction::from_json(j, "tf"); });
  };
  const json one = {{"value", 1}, {"color", {1, 0, 0}}};
  auto labels = [&](const json& entry) {
    return json{{"type", "label"}, {"labels", {one, entry}}};
  };
  EXPECT_EQ(error(labels({{"value", 3}, {"opacity", {{"5", 0}}}})),
            "tf: label entry 1: 'opacity' must be a number");
  EXPECT_EQ(error(labels({{"value", 3}, {"extinction", "dense"}})),
            "tf: label entry 1: 'extinction' must be a number");
  EXPECT_EQ(error(labels({{"value", 3}, {"visible", 1}})),
            "tf: label entry 1: 'visible' must be true or false");
  EXPECT_EQ(error(labels({{"value", 3}, {"oapicty", 0.5}})),
            "tf: label entry 1: unknown key 'oapicty' (expected value, label, color, opacity, "
            "extinction, visible)");
  EXPECT_EQ(error(labels(json::array({1, 2}))), "tf: label entry 1: must be a table / object");
  EXPECT_EQ(error({{"type", "label"}, {"opacity_length", "1"}, {"labels", {one}}}),
            "tf: 'opacity_length' must be a number");
  EXPECT_EQ(error({{"type", "label"}, {"opacity_length0", 1.0}, {"labels", {one}}}),
            "tf: unknown key 'opacity_length0' (expected type, opacity_length, labels)");
  EXPECT_EQ(error({{"type", "label"}, {"labels", {{"value", 1}}}}),
            "tf: a label transfer function needs a 'labels' array");
  EXPECT_EQ(error({{"type", "intensity"}, {"points", {{{"value", 0}, {"extinction", true}}}}}),
            "tf: control point 0: 'extinction' must be a number");
  EXPECT_EQ(error({{"type", 7}}),
            "tf: transfer function 'type' must be \"label\" or \"intensity\"");
  // What svx writes reads back: to_json's keys, the build's default (with 'label' for signed
  // label sources), and a scene's inline table beside its 'source' key.
  EXPECT_EQ(TransferFunction::from_json(label_tf().to_json(), "t").labels.size(), 1u);
  EXPECT_EQ(
      TransferFunction::from_json(
          json{{"type", "label"}, {"labels", {{{"value", 2}, {"label", -5}, {"opacity", 1}}}}}, "t")
          .labels.size(),
      1u);
}

TEST(TransferFunctionJson, SceneFileEntryOfTheWrongTypeNamesTheFile) {
  const svx::testing::TempDir dir("tf-scene");
  const fs::path scene = dir.path() / "scene.toml";
  std::ofstream(scene) << "database = \"x.svxdb\"\n[transfer_function]\nsource = \"inline\"\n"
                          "type = \"label\"\nlabels = [\n  { value = 1, opacity = 0.5 },\n"
                          "  { value = 3, color = [0.25, 0.45, 0.95], opacity.5 = 0 },\n]\n";
  EXPECT_EQ(error_of<svx::InputError>([&] { load_settings_file(scene); }),
            scene.string() + ": transfer_function: label entry 1: 'opacity' must be a number");
}

}  // namespace
