// Scene files: round trip, defaults, normalisation, and errors that name file, line and key.

#include "synth/scene_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "synth/presets.h"
#include "tests/support/error_of.h"

namespace svx::synth {
namespace {

// The message of the InputError that parsing `text` throws ("" if none).
std::string parse_error(const std::string& text) {
  return svx::testing::error_of([&] { parse_scene(text, "bad.toml"); });
}

const char* kHeader = "[volume]\ndims = [16, 16, 16]\n";

TEST(SceneFile, ParsesEveryShapeWithDefaults) {
  const Scene s = parse_scene(R"(
[volume]
dims = [32, 16, 8]

[[shape]]
type = "sphere"
center = [16, 8.5, 4]
radius = 3

[[shape]]
type = "box"
min = [1, 2, 3]
max = [4, 5, 6]
value = 2

[[shape]]
type = "slab"
normal = [0, 3, 4]
offset = 2.5

[[shape]]
type = "torus"
center = [16.0, 8.0, 4.0]
major_radius = 5.0
minor_radius = 1.0
value = 4

[[shape]]
type = "shell"
center = [16.0, 8.0, 4.0]
radius = 6
value = 5
)",
                              "scene.toml");
  EXPECT_EQ(s.dims, (Index3{32, 16, 8}));
  EXPECT_EQ(s.kind, ValueKind::kLabel);
  EXPECT_EQ(s.type, VoxelType::kU8);
  EXPECT_EQ(s.background, 0.0);
  EXPECT_EQ(s.seed, 1u);
  ASSERT_EQ(s.shapes.size(), 5u);
  EXPECT_EQ(s.shapes[0].shape, Shape{(Sphere{{16, 8.5, 4}, 3})});
  EXPECT_EQ(s.shapes[0].value, 1.0);
  EXPECT_EQ(s.shapes[1].shape, Shape{(Box{{1, 2, 3}, {4, 5, 6}})});
  const Slab slab = std::get<Slab>(s.shapes[2].shape);
  EXPECT_DOUBLE_EQ(slab.normal.y, 0.6);  // normalised
  EXPECT_DOUBLE_EQ(slab.normal.z, 0.8);
  EXPECT_EQ(slab.thickness, 1.0);
  EXPECT_EQ(std::get<Torus>(s.shapes[3].shape).axis, (Vec3{0, 0, 1}));
  EXPECT_EQ(std::get<Shell>(s.shapes[4].shape).thickness, 1.0);
}

TEST(SceneFile, RoundTripsExactly) {
  Scene s;
  s.dims = {100, 37, 5};
  s.kind = ValueKind::kIntensity;
  s.type = VoxelType::kU16;
  s.background = 12.25;
  s.smooth_width = 0.1;  // not exactly representable: must still round-trip
  s.noise_sigma = 1.0 / 3.0;
  s.seed = 9007199254740993ULL;
  s.shapes.push_back({Sphere{{0.1, 1e-300, -2.5e17}, 1.0 / 7.0}, 65535});
  s.shapes.push_back({Box{{-0.0, 1, 2}, {3, 4, 5}}, 0.3});
  s.shapes.push_back({Slab{normalized({1, 2, 3}), 3.14159, 2.0 / 3.0}, 1000});
  s.shapes.push_back({Torus{{5, 6, 7}, normalized({-1, 0.3, 0.7}), 9.87654321, 1.23456789}, 2});
  s.shapes.push_back({Shell{{50, 18.5, 2.5}, 17.0 / 3.0, 1.0}, 40000});
  const std::string text = format_scene(s);
  const Scene back = parse_scene(text, "written.toml");
  EXPECT_EQ(back, s) << text;
  EXPECT_EQ(format_scene(back), text);  // and the text is a fixed point

  for (const PresetInfo& p : presets()) {
    for (ValueKind kind : {ValueKind::kLabel, ValueKind::kIntensity}) {
      const Scene preset = make_preset(p.name, {97, 64, 33}, kind, VoxelType::kU16);
      EXPECT_EQ(parse_scene(format_scene(preset), "p.toml"), preset) << p.name;
    }
  }
}

TEST(SceneFile, SpacingAndGradientsRoundTrip) {
  const Scene s = parse_scene(R"(
[volume]
dims = [16, 16, 8]
kind = "intensity"
type = "u16"
spacing = [1.0, 1.0, 1.5]
background_gradient = [2.0, 0.0, 1.0]
[[shape]]
type = "sphere"
center = [8.0, 8.0, 6.0]
radius = 4.0
value = 2000
gradient = [25.0, -10.0, 0.5]
)",
                              "ct.toml");
  EXPECT_EQ(s.spacing, (Vec3{1.0, 1.0, 1.5}));
  EXPECT_EQ(s.background_gradient, (Vec3{2.0, 0.0, 1.0}));
  EXPECT_EQ(s.shapes.at(0).gradient, (Vec3{25.0, -10.0, 0.5}));
  EXPECT_EQ(parse_scene(format_scene(s), "written.toml"), s);
  EXPECT_NE(parse_error(std::string(kHeader) + "spacing = [1.0, -1.0, 1.0]\n").find("spacing"),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(kHeader) +
                        "[[shape]]\ntype = \"sphere\"\ncenter = [1.0, 1.0, 1.0]\nradius = 1.0\n"
                        "gradient = [1.0, 0.0, 0.0]\n")
                .find("gradient"),
            std::string::npos);  // label scene (the default kind)
}

TEST(SceneFile, WrittenFileDocumentsTheConvention) {
  Scene s;
  s.dims = {2, 2, 2};
  const std::string text = format_scene(s);
  EXPECT_NE(text.find("(i+0.5, j+0.5, k+0.5)"), std::string::npos);
  EXPECT_NE(text.find("smooth_width = 0.0"), std::string::npos);  // defaults resolved
}

TEST(SceneFile, LoadAndSaveFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "svx_synth_scene_file_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "s.toml").string();
  Scene s = make_preset("intersecting", {40, 30, 20}, ValueKind::kLabel);
  save_scene(s, path);
  EXPECT_EQ(load_scene(path), s);
  EXPECT_THROW(load_scene((dir / "missing.toml").string()), IoError);
  EXPECT_THROW(save_scene(s, (dir / "no" / "such" / "dir.toml").string()), IoError);
  std::filesystem::remove_all(dir);
}

TEST(SceneFile, ErrorsNameFileLineAndKey) {
  const std::string bad_radius = std::string(kHeader) +
                                 "[[shape]]\ntype = \"sphere\"\ncenter = [1, 2, 3]\nradius = 1\n"
                                 "[[shape]]\ntype = \"box\"\nmin = [0, 0, 0]\nmax = [1, 1, 1]\n"
                                 "[[shape]]\ntype = \"sphere\"\ncenter = [1, 2, 3]\nradius = -2\n";
  const std::string e = parse_error(bad_radius);
  EXPECT_NE(e.find("bad.toml:14:"), std::string::npos) << e;
  EXPECT_NE(e.find("shape 3: 'radius' must be a positive number"), std::string::npos) << e;

  EXPECT_NE(parse_error("[volume]\ndims = [16, 16]\n").find("bad.toml:2:"), std::string::npos);
  EXPECT_NE(parse_error("[volume]\ndims = [16, 16, 16]\nkind = \"lable\"\n").find("'kind'"),
            std::string::npos);
  EXPECT_NE(parse_error("[volume]\ndims = [16, 16, 16]\ntype = \"f32\"\n").find("'type'"),
            std::string::npos);
  EXPECT_NE(parse_error("[volume]\ndims = [16, 16, 16]\nbogus = 1\n").find("unknown key 'bogus'"),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(kHeader) + "[[shape]]\ntype = \"cone\"\n")
                .find("unknown shape type \"cone\""),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(kHeader) + "[[shape]]\ntype = \"sphere\"\nradius = 1\n")
                .find("missing key 'center'"),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(kHeader) +
                        "[[shape]]\ntype = \"sphere\"\ncenter = [1, 2, 3]\nradius = 1\nradus = 2\n")
                .find("bad.toml:7:1: shape 1: unknown key 'radus'"),
            std::string::npos);
  EXPECT_NE(parse_error(std::string(kHeader) +
                        "[[shape]]\ntype = \"slab\"\nnormal = [0, 0, 0]\noffset = 1\n")
                .find("'normal' must be a non-zero vector"),
            std::string::npos);
  EXPECT_NE(parse_error("[volume\n").find("bad.toml:1:"), std::string::npos);  // TOML syntax
  EXPECT_NE(parse_error("[other]\n").find("unknown key 'other'"), std::string::npos);
  EXPECT_NE(parse_error("x = 1\n").find("unknown key 'x'"), std::string::npos);
}

TEST(SceneFile, RejectsOutOfRangeValues) {
  const std::string shape = "[[shape]]\ntype = \"sphere\"\ncenter = [1, 2, 3]\nradius = 1\n";
  const std::string e = parse_error(std::string(kHeader) + shape + "value = 256\n");
  EXPECT_NE(e.find("bad.toml:7:9: shape 1: 'value' must be a number in [0, 255]"),
            std::string::npos)
      << e;
  EXPECT_EQ(
      parse_error("[volume]\ndims = [16, 16, 16]\ntype = \"u16\"\n" + shape + "value = 65535\n"),
      "");
  EXPECT_NE(
      parse_error("[volume]\ndims = [16, 16, 16]\ntype = \"u16\"\n" + shape + "value = 65536\n")
          .find("[0, 65535]"),
      std::string::npos);
  EXPECT_NE(parse_error(std::string(kHeader) + shape + "value = 2.5\n").find("integer"),
            std::string::npos);
  EXPECT_NE(parse_error("[volume]\ndims = [16, 16, 16]\nbackground = -1\n").find("'background'"),
            std::string::npos);
  EXPECT_NE(parse_error("[volume]\ndims = [0, 16, 16]\n").find("'dims'"), std::string::npos);
  EXPECT_NE(parse_error("[volume]\ndims = [16, 16, 16]\nnoise_sigma = 2.0\n")
                .find("intensity scenes only"),
            std::string::npos);
  EXPECT_NE(parse_error("[volume]\ndims = [16, 16, 16]\nseed = -1\n").find("'seed'"),
            std::string::npos);
}

}  // namespace
}  // namespace svx::synth

namespace svx::synth {
namespace {

// The example scenes shipped in configs/synth/ stay valid and round-trip.
TEST(SceneFile, ShippedExamplesLoad) {
  const auto dir = std::filesystem::path(SVX_TEST_DATA_DIR) / ".." / "configs" / "synth";
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".toml") continue;
    ++count;
    const Scene s = load_scene(entry.path().string());
    EXPECT_FALSE(s.shapes.empty()) << name;
    EXPECT_EQ(parse_scene(format_scene(s), name), s) << name;
  }
  EXPECT_GE(count, 2);
}

}  // namespace
}  // namespace svx::synth
