// The fingerprint a resumed build must match (pipeline/octree_builder.h, build_fingerprint):
// it must change when the voxels the build reads change, or a resumed build would mix units
// of the old and the new data without notice.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "merge/octree_builder.h"
#include "test_volume.h"

namespace svx {
namespace {

namespace fs = std::filesystem;
using svx::testing::fresh_temp_dir;
using svx::testing::write_u8_volume;

nlohmann::json fingerprint_of(const fs::path& path, const VolumeOpenOptions& options) {
  const auto reader = open_volume(path.string(), options);
  BuildConfig config;
  const BuildPlan plan(make_plan_inputs(reader->info(), config, 0));
  return build_fingerprint(path.string(), reader->info(), config, plan);
}

// Moves the file's modification time an hour back (what a rewrite of it would do, forward).
void age(const fs::path& path) {
  fs::last_write_time(path, fs::last_write_time(path) - std::chrono::hours(1));
}

TEST(BuildFingerprint, ChangesWhenARawInputChanges) {
  const fs::path dir = fresh_temp_dir("fingerprint-raw");
  write_u8_volume(dir / "v.raw", {8, 8, 8}, [](int64_t x, int64_t, int64_t) { return uint8_t(x); });
  VolumeOpenOptions options;
  options.dims = Index3{8, 8, 8};
  options.type = VoxelType::kU8;
  const nlohmann::json before = fingerprint_of(dir / "v.raw", options);
  EXPECT_EQ(fingerprint_of(dir / "v.raw", options), before) << "deterministic";
  age(dir / "v.raw");
  EXPECT_NE(fingerprint_of(dir / "v.raw", options), before);
  fs::remove_all(dir);
}

// A detached NRRD header (the common .nhdr + .raw pair, also MetaImage .mhd + .raw) names its
// data file; rewriting that file changes the volume, so it must change the fingerprint.
// Fails today: the fingerprint stats only VolumeInfo::path, the header.
TEST(BuildFingerprint, ChangesWhenTheDataFileOfADetachedHeaderChanges) {
  const fs::path dir = fresh_temp_dir("fingerprint-nhdr");
  write_u8_volume(dir / "v.raw", {8, 8, 8}, [](int64_t x, int64_t, int64_t) { return uint8_t(x); });
  std::ofstream(dir / "v.nhdr")
      << "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n"
         "data file: v.raw\n";
  const nlohmann::json before = fingerprint_of(dir / "v.nhdr", {});
  write_u8_volume(dir / "v.raw", {8, 8, 8}, [](int64_t, int64_t y, int64_t) { return uint8_t(y); });
  age(dir / "v.raw");
  EXPECT_NE(fingerprint_of(dir / "v.nhdr", {}), before)
      << "the data file v.raw was rewritten but the fingerprint of v.nhdr did not change";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace svx
