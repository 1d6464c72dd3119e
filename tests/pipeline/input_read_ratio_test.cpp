// The bytes a build's leaf level reads per byte of its own units (BuildReport's
// input_read_bytes / own_input_bytes, svx-build's input_read_ratio) for a chunked HDF5 input,
// read in svx-read-worker: the worker's reads count, and the direct chunk path
// (io/hdf5_reader.h) keeps them within 1.1 × the units' bytes where H5Dread's whole chunks
// cost more than twice that. A byte count, not a timing.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "io/hdf5_reader.h"
#include "merge/build_driver.h"
#include "pipeline/loopback_transport.h"
#include "test_volume.h"

namespace svx {
namespace {

namespace fs = std::filesystem;

// A u8 label volume as one dataset "/v" of 64³ chunks, uncompressed.
void write_labels(const fs::path& file, Index3 dims) {
  std::vector<uint8_t> v(std::size_t(dims.product()));
  std::size_t i = 0;
  for (int64_t z = 0; z < dims.z; ++z)
    for (int64_t y = 0; y < dims.y; ++y)
      for (int64_t x = 0; x < dims.x; ++x, ++i)
        v[i] = uint8_t((x * x + 2 * y * y + 3 * z * z) / 900 % 5);
  std::lock_guard lock(hdf5_mutex());
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const std::array<hsize_t, 3> extent{hsize_t(dims.z), hsize_t(dims.y), hsize_t(dims.x)};
  const std::array<hsize_t, 3> chunk{64, 64, 64};
  const hid_t space = H5Screate_simple(3, extent.data(), nullptr);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(dcpl, 3, chunk.data());
  const hid_t ds = H5Dcreate2(f, "/v", H5T_STD_U8LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  EXPECT_GE(H5Dwrite(ds, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
  H5Dclose(ds);
  H5Pclose(dcpl);
  H5Sclose(space);
  H5Fclose(f);
}

// The leaf level of a one-rank build of `spec`: bytes read / own bytes.
double leaf_read_ratio(const std::string& spec, const fs::path& out) {
  const auto reader = open_volume(spec);
  EXPECT_TRUE(reader->info().warnings.empty()) << "read in svx-read-worker";
  BuildConfig config;
  config.value_kind = ValueKind::kLabel;
  BuildRun run;
  run.input = spec;
  run.output = out;
  run.overwrite = true;
  run.restart = true;
  run.leaves_only = true;
  LoopbackHub hub(1);
  LoopbackTransport transport(hub, 0);
  const BuildReport report = run_build(*reader, config, run, transport);
  EXPECT_EQ(report.ranks.size(), 1u);
  const RankReport& rank = report.ranks.at(0);
  EXPECT_EQ(rank.own_input_bytes, uint64_t(report.voxels));
  return double(rank.input_read_bytes) / double(rank.own_input_bytes);
}

TEST(InputReadRatio, ChunkedHdf5ReadsWithinATenthOverItsUnits) {
  const fs::path dir = svx::testing::fresh_temp_dir("input_read_ratio");
  const fs::path file = dir / "v.h5";
  write_labels(file, {192, 192, 192});
  const std::string spec = file.string() + ":/v";
  const double direct = leaf_read_ratio(spec, dir / "direct.svxdb");
  EXPECT_GE(direct, 1.0) << "the worker's reads are counted";
  EXPECT_LE(direct, 1.1);
  ::setenv("SVX_HDF5_DIRECT", "0", 1);  // whole chunks through H5Dread, for contrast
  const double library = leaf_read_ratio(spec, dir / "library.svxdb");
  ::unsetenv("SVX_HDF5_DIRECT");
  EXPECT_GT(library, 2.0);
  RecordProperty("direct", std::to_string(direct));
  RecordProperty("library", std::to_string(library));
  std::printf("input_read_ratio: direct %.3f, H5Dread %.3f\n", direct, library);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace svx
