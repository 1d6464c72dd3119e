// The generator: bytes equal Scene::voxel everywhere, independent of threads and slab budget,
// files appear only on completion, and the header describes the data exactly.

#include "synth/volume_generator.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "synth/presets.h"
#include "synth/scene_file.h"

namespace svx::synth {
namespace {

namespace fs = std::filesystem;

class VolumeGeneratorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("svx_synth_gen_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

std::string read_all(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A scene with every shape type and all intensity features, small enough to check voxel by
// voxel, with odd dims so slabs and rows do not align with anything.
Scene busy_scene(ValueKind kind, VoxelType type) {
  Scene s = make_preset("intersecting", {37, 29, 23}, kind, type);
  if (kind == ValueKind::kIntensity) {
    s.smooth_width = 1.5;
    s.noise_sigma = 7.0;
    s.seed = 42;
  }
  return s;
}

std::vector<std::byte> fill_all(const Scene& s) {
  const std::size_t bytes = s.type == VoxelType::kU16 ? 2 : 1;
  std::vector<std::byte> out(static_cast<std::size_t>(s.dims.product()) * bytes);
  fill_rows(s, 0, s.dims.y * s.dims.z, out);
  return out;
}

TEST(FillRows, MatchesSceneVoxelEverywhere) {
  for (ValueKind kind : {ValueKind::kLabel, ValueKind::kIntensity}) {
    for (VoxelType type : {VoxelType::kU8, VoxelType::kU16}) {
      for (const char* preset : {"intersecting", "thin-shells", "nested-spheres"}) {
        Scene s = make_preset(preset, {37, 29, 23}, kind, type);
        if (kind == ValueKind::kIntensity && std::string(preset) == "intersecting") {
          s.smooth_width = 0.0;  // sharp intensity with noise: the third code path
        }
        const std::vector<std::byte> data = fill_all(s);
        std::size_t n = 0;
        for (int64_t k = 0; k < s.dims.z; ++k) {
          for (int64_t j = 0; j < s.dims.y; ++j) {
            for (int64_t i = 0; i < s.dims.x; ++i, ++n) {
              uint16_t v = 0;
              if (type == VoxelType::kU16) {
                v = static_cast<uint16_t>(std::to_integer<unsigned>(data[2 * n]) |
                                          (std::to_integer<unsigned>(data[2 * n + 1]) << 8));
              } else {
                v = static_cast<uint16_t>(std::to_integer<unsigned>(data[n]));
              }
              ASSERT_EQ(v, s.voxel(i, j, k)) << preset << " " << i << "," << j << "," << k;
            }
          }
        }
      }
    }
  }
}

// Anisotropic spacing and linear gradients (configs/synth/ct-soft.toml): the generator still
// stores exactly Scene::voxel, and the samples sit at ((i+0.5)·sx, (j+0.5)·sy, (k+0.5)·sz).
TEST(FillRows, SpacingAndGradientsMatchSceneVoxel) {
  for (double smooth : {0.0, 1.5}) {
    for (double noise : {0.0, 5.0}) {
      Scene s = make_preset("intersecting", {31, 27, 13}, ValueKind::kIntensity, VoxelType::kU16);
      s.spacing = {1.0, 1.25, 5.0};
      s.smooth_width = smooth;
      s.noise_sigma = noise;
      s.background = 3000;
      s.background_gradient = {10.0, -4.0, 2.5};
      for (std::size_t n = 0; n < s.shapes.size(); ++n)
        s.shapes[n].gradient = {double(n) * 7.0, 3.0, -1.0};
      s.validate("test");
      const std::vector<std::byte> data = fill_all(s);
      std::size_t n = 0;
      for (int64_t k = 0; k < s.dims.z; ++k)
        for (int64_t j = 0; j < s.dims.y; ++j)
          for (int64_t i = 0; i < s.dims.x; ++i, ++n) {
            const uint16_t v =
                static_cast<uint16_t>(std::to_integer<unsigned>(data[2 * n]) |
                                      (std::to_integer<unsigned>(data[2 * n + 1]) << 8));
            ASSERT_EQ(v, s.voxel(i, j, k))
                << smooth << " " << noise << " " << i << "," << j << "," << k;
          }
    }
  }
  // The background alone: value = background + gradient · (p − centre) at the sample point.
  Scene b;
  b.dims = {8, 8, 4};
  b.kind = ValueKind::kIntensity;
  b.type = VoxelType::kU16;
  b.spacing = {1.0, 1.0, 5.0};
  b.background = 1000;
  b.background_gradient = {0.0, 0.0, 10.0};
  EXPECT_EQ(b.voxel(0, 0, 0), 1000 + 10 * (2.5 - 10.0));
  EXPECT_EQ(b.voxel(3, 5, 3), 1000 + 10 * (17.5 - 10.0));
  // Labels take no gradient; spacing must be positive.
  Scene l = b;
  l.kind = ValueKind::kLabel;
  l.background = 0;
  EXPECT_THROW(l.validate("test"), InputError);
  b.spacing = {1.0, 0.0, 1.0};
  EXPECT_THROW(b.validate("test"), InputError);
}

TEST(FillRows, LabelPresetsUseEveryLabel) {
  for (const PresetInfo& p : presets()) {
    const Scene s = make_preset(p.name, {64, 64, 64}, ValueKind::kLabel);
    std::vector<bool> seen(s.shapes.size() + 1, false);
    for (std::byte b : fill_all(s)) seen[std::to_integer<std::size_t>(b)] = true;
    for (std::size_t label = 0; label < seen.size(); ++label) {
      EXPECT_TRUE(seen[label]) << p.name << " label " << label;
    }
  }
}

// The tiled preset repeats one 256-voxel tile (its shapes stay inside it), so every size has
// the same content per voxel (docs/SCALING.md): two neighbouring tiles hold the same bytes.
TEST(FillRows, TiledPresetRepeatsItsTile) {
  const Scene s = make_preset("tiled", {512, 256, 256}, ValueKind::kLabel, VoxelType::kU8);
  EXPECT_EQ(s.shapes.size(), 2u * 5u);
  std::vector<std::byte> a(256 * 256 * 16), b(a.size());
  fill_box(s, {{0, 0, 120}, {256, 256, 136}}, a);
  fill_box(s, {{256, 0, 120}, {512, 256, 136}}, b);
  EXPECT_EQ(a, b);
  int labelled = 0;
  for (std::byte v : a) labelled += v != std::byte{0} ? 1 : 0;
  EXPECT_GT(labelled, 256 * 256 * 16 / 10);  // the tile's middle slab holds its shapes
  // Smaller than a tile: one tile of the volume's least extent.
  EXPECT_EQ(make_preset("tiled", {100, 80, 60}, ValueKind::kLabel, VoxelType::kU8).shapes.size(),
            2u * 2u * 1u * 5u);
}

TEST_F(VolumeGeneratorTest, SameBytesForAnyThreadsAndSlabs) {
  for (ValueKind kind : {ValueKind::kLabel, ValueKind::kIntensity}) {
    const Scene s = busy_scene(kind, VoxelType::kU16);
    std::string reference;
    int run = 0;
    for (int threads : {1, 2}) {
      // A whole volume, a few planes, one row and a fraction of a row (rounded up to a row).
      for (std::size_t budget : {std::size_t{64} << 20, std::size_t{37 * 29 * 2 * 3},
                                 std::size_t{37 * 2}, std::size_t{5}}) {
        GenerateOptions o;
        o.threads = threads;
        o.slab_bytes = budget;
        o.sync = false;
        const auto r = generate_volume(s, path(fmt::format("v{}.nhdr", run++)), o);
        const std::string bytes = read_all(r.raw_path);
        if (reference.empty()) reference = bytes;
        EXPECT_EQ(bytes, reference) << "threads " << threads << " budget " << budget;
      }
    }
    EXPECT_EQ(reference.size(), static_cast<std::size_t>(s.dims.product()) * 2);
  }
}

TEST_F(VolumeGeneratorTest, WritesHeaderRawAndSceneOnlyOnCompletion) {
  const Scene s = busy_scene(ValueKind::kIntensity, VoxelType::kU8);
  const std::string nhdr = path("out.nhdr");
  GenerateOptions o;
  o.slab_bytes = 37 * 29 * 4;  // several slabs, so the callback sees an unfinished run
  int calls = 0;
  o.progress = [&](uint64_t done, uint64_t total) {
    ++calls;
    EXPECT_LE(done, total);
    EXPECT_FALSE(fs::exists(nhdr));
    EXPECT_FALSE(fs::exists(path("out.raw")));
    EXPECT_FALSE(fs::exists(path("out.scene.toml")));
    EXPECT_TRUE(fs::exists(path("out.raw.partial")));
  };
  const GenerateResult r = generate_volume(s, nhdr, o);
  EXPECT_GT(calls, 1);
  EXPECT_EQ(r.slabs, calls);
  EXPECT_EQ(r.raw_path, path("out.raw"));
  EXPECT_EQ(r.scene_path, path("out.scene.toml"));
  EXPECT_EQ(fs::file_size(r.raw_path), static_cast<uintmax_t>(37 * 29 * 23));
  EXPECT_EQ(r.bytes, 37u * 29u * 23u);
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".partial"), std::string::npos) << entry.path();
  }
  EXPECT_EQ(read_all(nhdr),
            "NRRD0004\n"
            "# svx synth: analytic intensity scene; exact description in out.scene.toml\n"
            "type: uint8\n"
            "dimension: 3\n"
            "sizes: 37 29 23\n"
            "spacings: 1 1 1\n"
            "endian: little\n"
            "encoding: raw\n"
            "data file: out.raw\n");
  EXPECT_EQ(load_scene(r.scene_path), s);
}

TEST_F(VolumeGeneratorTest, U16IsLittleEndian) {
  Scene s;
  s.dims = {2, 1, 1};
  s.type = VoxelType::kU16;
  s.background = 0x1234;
  s.shapes.push_back({Box{{1, 0, 0}, {2, 1, 1}}, 0xABCD});
  const auto r = generate_volume(s, path("le.nhdr"));
  EXPECT_EQ(read_all(r.raw_path), std::string("\x34\x12\xCD\xAB", 4));
  EXPECT_NE(read_all(path("le.nhdr")).find("type: uint16\n"), std::string::npos);
}

TEST_F(VolumeGeneratorTest, ErrorsLeaveNothingBehind) {
  const Scene s = busy_scene(ValueKind::kLabel, VoxelType::kU8);
  EXPECT_THROW(generate_volume(s, path("out.raw")), InputError);
  try {
    generate_volume(s, path("missing/dir/out.nhdr"));
    FAIL() << "expected IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("missing/dir/out.raw"), std::string::npos) << e.what();
  }
  Scene bad = s;
  bad.shapes[0].value = 300;
  EXPECT_THROW(generate_volume(bad, path("bad.nhdr")), InputError);

  // Failing mid-run (here: the callback throws, as an interrupt would) removes the partials.
  GenerateOptions o;
  o.slab_bytes = 37 * 29;
  o.progress = [](uint64_t done, uint64_t) {
    if (done > 37 * 29 * 3) throw IoError("simulated disk full");
  };
  EXPECT_THROW(generate_volume(s, path("cut.nhdr"), o), IoError);
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(VolumeGeneratorTest, ReplacesAnEarlierVolume) {
  Scene s = busy_scene(ValueKind::kLabel, VoxelType::kU8);
  generate_volume(s, path("v.nhdr"));
  s.dims = {10, 10, 10};
  generate_volume(s, path("v.nhdr"));
  EXPECT_EQ(fs::file_size(path("v.raw")), 1000u);
  EXPECT_EQ(load_scene(path("v.scene.toml")).dims, (Index3{10, 10, 10}));
}

TEST(Presets, ValidAtAnySize) {
  for (const PresetInfo& p : presets()) {
    for (Index3 dims :
         {Index3{1, 1, 1}, Index3{4, 4, 4}, Index3{2048, 2048, 2048}, Index3{300, 20, 7}}) {
      for (ValueKind kind : {ValueKind::kLabel, ValueKind::kIntensity}) {
        for (VoxelType type : {VoxelType::kU8, VoxelType::kU16}) {
          EXPECT_NO_THROW(make_preset(p.name, dims, kind, type)) << p.name;
        }
      }
    }
  }
  EXPECT_THROW(make_preset("nope", {8, 8, 8}, ValueKind::kLabel), InputError);
  EXPECT_THROW(make_preset("sphere", {0, 8, 8}, ValueKind::kLabel), InputError);
}

TEST(Presets, IntersectingHasEveryShapeType) {
  const Scene s = make_preset("intersecting", {256, 256, 256}, ValueKind::kLabel);
  std::vector<std::string> types;
  for (const SceneShape& shape : s.shapes) types.emplace_back(shape_type_name(shape.shape));
  for (const char* t : {"sphere", "box", "slab", "torus", "shell"}) {
    EXPECT_NE(std::find(types.begin(), types.end(), t), types.end()) << t;
  }
}

}  // namespace
}  // namespace svx::synth
