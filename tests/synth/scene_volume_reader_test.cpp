// A synthetic scene as a build input (synth/scene_volume_reader.h): any box read from it holds
// exactly the bytes `svx synth` (generate_volume) writes for those voxels, for presets and scene
// files, labels and intensities (smooth, noisy, 16-bit); a bad spec names the key, a bad scene
// file its line.

#include "synth/scene_volume_reader.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.h"
#include "synth/volume_generator.h"

namespace svx::synth {
namespace {

namespace fs = std::filesystem;

class SceneVolumeReaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("svx_scene_reader_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Generates the reader's scene as `svx synth` does and compares boxes against the file.
  void expect_boxes_match(const SceneVolumeReader& reader) {
    const std::string nhdr = (dir_ / "v.nhdr").string();
    GenerateOptions options;
    options.sync = false;
    const GenerateResult generated = generate_volume(reader.scene(), nhdr, options);
    std::ifstream in(generated.raw_path, std::ios::binary);
    const std::vector<char> file((std::istreambuf_iterator<char>(in)),
                                 std::istreambuf_iterator<char>());
    const Index3 d = reader.info().dims;
    const std::size_t sample = reader.info().type == VoxelType::kU16 ? 2 : 1;
    ASSERT_EQ(file.size(), std::size_t(d.product()) * sample);
    const Box3 boxes[] = {
        {{0, 0, 0}, d},                                                          // the whole volume
        {{3, 5, 2}, {d.x - 4, d.y - 1, d.z - 3}},                                // an interior box
        {{d.x / 2, d.y / 3, d.z / 2}, {d.x / 2 + 1, d.y / 3 + 1, d.z / 2 + 1}},  // one voxel
        {{0, d.y - 1, 0}, {d.x, d.y, d.z}},                // the last row of every plane
        {{d.x - 7, 0, d.z / 3}, {d.x, d.y, d.z / 3 + 2}},  // the volume's +x face
    };
    uint64_t nonzero = 0;
    for (const Box3& box : boxes) {
      std::vector<std::byte> got(std::size_t(box.volume()) * sample);
      reader.read_box(box, got);
      std::size_t at = 0, mismatches = 0;
      for (int64_t z = box.lo.z; z < box.hi.z; ++z) {
        for (int64_t y = box.lo.y; y < box.hi.y; ++y) {
          const std::size_t row =
              (std::size_t(z) * std::size_t(d.y) + std::size_t(y)) * std::size_t(d.x);
          const std::size_t bytes = std::size_t(box.size().x) * sample;
          mismatches +=
              std::memcmp(got.data() + at, file.data() + (row + std::size_t(box.lo.x)) * sample,
                          bytes) != 0;
          for (std::size_t i = 0; i < bytes; ++i) nonzero += got[at + i] != std::byte{0};
          at += bytes;
        }
      }
      EXPECT_EQ(mismatches, 0u) << "rows of box [" << box.lo.x << "," << box.hi.x << ")x["
                                << box.lo.y << "," << box.hi.y << ")x[" << box.lo.z << ","
                                << box.hi.z << ") differ";
    }
    EXPECT_GT(nonzero, 0u) << "the scene has content (otherwise equality proves little)";
  }

  fs::path dir_;
};

TEST_F(SceneVolumeReaderTest, PresetBoxesAreTheBytesSvxSynthWrites) {
  const auto labels = open_scene_volume("preset=intersecting:dims=41x36x30");
  EXPECT_EQ(labels->info().dims, (Index3{41, 36, 30}));
  EXPECT_EQ(labels->info().type, VoxelType::kU8);
  EXPECT_EQ(labels->info().format, "synth");
  EXPECT_EQ(labels->scene().kind, ValueKind::kLabel);
  expect_boxes_match(*labels);
  const auto intensities =
      open_scene_volume("preset=nested-spheres:dims=33:kind=intensity:type=u16");
  EXPECT_EQ(intensities->info().dims, (Index3{33, 33, 33}));
  EXPECT_EQ(intensities->info().type, VoxelType::kU16);
  expect_boxes_match(*intensities);
}

TEST_F(SceneVolumeReaderTest, SceneFileBoxesAreTheBytesSvxSynthWrites) {
  const std::string path = (dir_ / "s.toml").string();
  std::ofstream(path) << R"([volume]
dims = [45, 38, 29]
kind = "intensity"
type = "u16"
background = 1000
smooth_width = 1.0
noise_sigma = 40.0
seed = 7

[[shape]]
type = "sphere"
center = [20.3, 18.1, 14.7]
radius = 11.5
value = 20000

[[shape]]
type = "slab"
normal = [0.2, 1.0, 0.4]
offset = 25.0
thickness = 3.0
value = 50000
)";
  const auto reader = open_scene_volume(path);
  EXPECT_EQ(reader->info().path, path);
  EXPECT_EQ(reader->info().data_files, std::vector<std::string>{path});
  expect_boxes_match(*reader);
}

TEST_F(SceneVolumeReaderTest, BadSpecsNameTheKey) {
  auto message = [](const std::string& spec) {
    try {
      open_scene_volume(spec);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("preset=sphere").find("'dims' missing"), std::string::npos);
  EXPECT_NE(message("preset=sphere:dims=0").find("'dims' = \"0\""), std::string::npos);
  EXPECT_NE(message("preset=sphere:dims=4x4").find("'dims'"), std::string::npos);
  EXPECT_NE(message("preset=sphere:dims=8:colour=red").find("'colour=red'"), std::string::npos);
  EXPECT_NE(message("preset=sphere:dims=8:kind=bone").find("'kind' = \"bone\""), std::string::npos);
  EXPECT_NE(message("preset=sphere:dims=8:type=f32").find("'type' = \"f32\""), std::string::npos);
  EXPECT_NE(message("preset=nonesuch:dims=8").find("'preset'"), std::string::npos);
  EXPECT_NE(message("preset=nonesuch:dims=8").find("nonesuch"), std::string::npos);
  const std::string bad = (dir_ / "bad.toml").string();
  std::ofstream(bad) << "[volume]\ndims = [8, 8, 8]\n\n[[shape]]\ntype = \"sphere\"\ncenter = [4, "
                        "4, 4]\nradius = -1\n";
  const std::string what = message(bad);
  EXPECT_NE(what.find(bad), std::string::npos) << what;
  EXPECT_NE(what.find("radius"), std::string::npos) << what;
  EXPECT_NE(what.find(":7:"), std::string::npos) << what << " (the line of the bad key)";
}

}  // namespace
}  // namespace svx::synth
