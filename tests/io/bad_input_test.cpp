// Headers that lie (issue 14): dimensions out of limits or overflowing 64 bits, more data claimed
// than the file holds, corrupt or truncated compressed data, and spacings or scalings that are
// not numbers. Each case writes its own bad file and expects one InputError naming it.

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/error.h"
#include "io/volume_limits.h"
#include "io/volume_reader.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

std::string nrrd(const std::string& sizes, const std::string& extra = "",
                 const std::string& encoding = "raw") {
  return "NRRD0004\ntype: uint8\ndimension: 3\nsizes: " + sizes + "\nencoding: " + encoding + "\n" +
         extra + "\n";
}

std::string mhd(const std::string& dims, const std::string& extra = "") {
  return "ObjectType = Image\nNDims = 3\nDimSize = " + dims + "\nElementType = MET_UCHAR\n" +
         extra + "ElementDataFile = LOCAL\n";
}

TEST(VolumeLimits, CheckedArithmetic) {
  EXPECT_EQ(checked_multiply(1ull << 32, 1ull << 31), 1ull << 63);
  EXPECT_FALSE(checked_multiply(1ull << 32, 1ull << 32));
  EXPECT_EQ(checked_volume_bytes("v", {4, 5, 6}, VoxelType::kF32), 480u);
  SVX_EXPECT_THROW_WITH(checked_volume_bytes("v", {0, 5, 6}, VoxelType::kU8), InputError,
                        "v:", "x size 0", "not positive");
  SVX_EXPECT_THROW_WITH(checked_volume_bytes("v", {5, -1, 6}, VoxelType::kU8), InputError,
                        "y size -1");
  SVX_EXPECT_THROW_WITH(checked_volume_bytes("v", {1, 1, kMaxAxisVoxels + 1}, VoxelType::kU8),
                        InputError, "z size", "limit");
  SVX_EXPECT_THROW_WITH(
      checked_volume_bytes("v", {kMaxAxisVoxels, kMaxAxisVoxels, kMaxAxisVoxels}, VoxelType::kU8),
      InputError, "more than the limit");
  // The product of these wraps to 0 in 64 bits; it must be refused, not read as empty.
  SVX_EXPECT_THROW_WITH(checked_volume_bytes("v", {1ll << 40, 1ll << 24, 1}, VoxelType::kU8),
                        InputError, "limit");
  // Index3::product is unsigned arithmetic: no undefined behaviour even for such dims.
  EXPECT_EQ((Index3{1ll << 40, 1ll << 24, 1}).product(), 0);
}

TEST(BadInput, DimensionsBeyondLimitsOrTheFile) {
  test::TempDir dir;
  const std::string p = dir.file("big.nrrd");
  test::write_file(p, nrrd("1099511627776 1 1") + std::string(64, 'x'));  // 2^40
  SVX_EXPECT_THROW_WITH(open_volume(p), InputError, p, "sizes", "limit");
  test::write_file(p, nrrd("4294967296 4294967296 4294967296") + std::string(64, 'x'));
  SVX_EXPECT_THROW_WITH(open_volume(p), InputError, p, "limit");
  test::write_file(p, nrrd("4096 4096 4096") + std::string(64, 'x'));  // in limits, not in file
  SVX_EXPECT_THROW_WITH(open_volume(p), InputError, p, "68719476736");
  test::write_file(p, nrrd("0 4 4") + std::string(64, 'x'));
  SVX_EXPECT_THROW_WITH(open_volume(p), InputError, p, "not positive");

  const std::string m = dir.file("big.mha");
  test::write_file(m, mhd("4294967296 4294967296 1") + std::string(64, 'x'));
  SVX_EXPECT_THROW_WITH(open_volume(m), InputError, m, "DimSize", "limit");
  test::write_file(m, mhd("1024 1024 1024") + std::string(64, 'x'));
  SVX_EXPECT_THROW_WITH(open_volume(m), InputError, m, "1073741824");

  const std::string r = dir.file("v.raw");
  test::write_file(r, std::string(64, 'x'));
  VolumeOpenOptions o;
  o.type = VoxelType::kU16;
  o.dims = Index3{4294967296, 4294967296, 1};
  SVX_EXPECT_THROW_WITH(open_volume(r, o), InputError, r, "limit");
  o.dims = Index3{std::numeric_limits<int64_t>::max(), 2, 1};
  SVX_EXPECT_THROW_WITH(open_volume(r, o), InputError, r, "limit");
  o.dims = Index3{1 << 20, 1 << 20, 2};  // 2^41 voxels: in limits, far beyond the 64 bytes
  SVX_EXPECT_THROW_WITH(open_volume(r, o), InputError, r,
                        "file has 64 bytes, expected 4398046511104");
}

TEST(BadInput, CompressedDataCannotClaimMoreThanTheyExpandTo) {
  test::TempDir dir;
  // 8 GiB of voxels behind a few hundred bytes of gzip: no deflate stream expands so far.
  const std::string p = dir.file("bomb.nrrd");
  test::write_file(
      p, test::concat(test::to_bytes(nrrd("2048 2048 2048", "", "gzip")), test::gzip(Bytes(4096))));
  SVX_EXPECT_THROW_WITH(open_volume(p), InputError, p, "expand to at most");
  // In bounds of the ratio but not of the real data: refused when verified (once per build).
  Bytes noise(64 * 64 * 32);  // incompressible: the ratio bound allows the claim
  std::mt19937 random(14);
  for (std::byte& b : noise) b = std::byte(random() & 0xff);
  test::write_file(p,
                   test::concat(test::to_bytes(nrrd("64 64 64", "", "gzip")), test::gzip(noise)));
  const auto reader = open_volume(p);
  SVX_EXPECT_THROW_WITH(reader->verify(), InputError, p, "decode to 131072 bytes");
}

TEST(BadInput, BitFlipsOfCompressedDataAreCaughtByVerify) {
  test::TempDir dir;
  const Index3 dims{8, 6, 5};
  const Bytes volume = test::make_volume<uint16_t>(dims);
  for (const bool gzip : {true, false}) {
    SCOPED_TRACE(gzip ? "gzip (CRC-32, ISIZE)" : "zlib (Adler-32)");
    const std::string header =
        "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 8 6 5\nendian: "
        "little\nencoding: gzip\n\n";
    const Bytes compressed = test::compress(volume, gzip);
    const std::string p = dir.file("flip.nrrd");
    // Past the fixed header (gzip: 10 bytes, zlib: 2), whose fields no check value covers.
    const std::size_t first = gzip ? 10 : 2;
    int caught = 0, total = 0, harmless = 0;
    for (std::size_t at = first; at < compressed.size(); ++at) {
      {  // one bit per byte, a different one each byte
        const int bit = static_cast<int>(at * 3 % 8);
        Bytes bad = compressed;
        bad[at] ^= std::byte(1u << bit);
        test::write_file(p, test::concat(test::to_bytes(header), bad));
        ++total;
        try {
          const auto reader = open_volume(p);
          reader->verify();
          // Only padding bits after the last deflate block are not covered; such a flip must
          // leave every voxel as it was.
          EXPECT_EQ(test::read_box(*reader, {{0, 0, 0}, dims}), volume) << at << ":" << bit;
          ++harmless;
        } catch (const InputError& e) {
          ++caught;
          EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
        }
      }
    }
    EXPECT_EQ(caught + harmless, total);
    EXPECT_LE(harmless, 1);  // at most a padding bit of the last deflate byte
    // Truncated: every prefix that lacks any trailer byte fails too.
    for (std::size_t cut = 1; cut <= (gzip ? 8u : 4u); ++cut) {
      test::write_file(
          p, test::concat(test::to_bytes(header),
                          Bytes(compressed.begin(), compressed.end() - static_cast<long>(cut))));
      SVX_EXPECT_THROW_WITH(open_volume(p)->verify(), InputError, p);
    }
    test::write_file(p, test::concat(test::to_bytes(header), compressed));
    EXPECT_NO_THROW(open_volume(p)->verify());
  }
}

TEST(BadInput, SpacingAndScaling) {
  test::TempDir dir;
  const std::string p = dir.file("s.nrrd");
  const std::string body(4 * 4 * 4, 'x');
  test::write_file(p, nrrd("4 4 4", "spacings: 0 -2 nan\n") + body);
  const auto reader = open_volume(p);
  EXPECT_EQ(reader->info().spacing, (std::array<double, 3>{1.0, 2.0, 1.0}));
  ASSERT_EQ(reader->info().warnings.size(), 3u);
  EXPECT_NE(reader->info().warnings[0].find("x spacing is 0"), std::string::npos);
  EXPECT_NE(reader->info().warnings[1].find("negative"), std::string::npos);
  EXPECT_NE(reader->info().warnings[2].find("unknown"), std::string::npos);
  test::write_file(p, nrrd("4 4 4", "spacings: 1 inf 1\n") + body);
  SVX_EXPECT_THROW_WITH(open_volume(p), InputError, p, "y spacing is inf");

  const std::string m = dir.file("s.mha");
  test::write_file(m, mhd("4 4 4", "ElementSpacing = 1 1 nan\n") + body);
  SVX_EXPECT_THROW_WITH(open_volume(m), InputError, m, "ElementSpacing", "z spacing is nan");

  const std::string r = dir.file("s.raw");
  test::write_file(r, body);
  test::write_file(r + ".toml", "dims = [4, 4, 4]\ntype = \"u8\"\nspacing = [1.0, nan, 1.0]\n");
  SVX_EXPECT_THROW_WITH(open_volume(r), InputError, r, "y spacing is nan");
  // A float where an integer belongs: refused, never converted (toml++ would overflow).
  test::write_file(r + ".toml", "dims = [4.0, 4.0, 1e300]\ntype = \"u8\"\n");
  SVX_EXPECT_THROW_WITH(open_volume(r), InputError, r + ".toml:1:9", "'dims' must be an integer");
}

// A NIfTI-1 header with the given pixdim and scl_slope.
Bytes nifti(float pixdim_x, float slope) {
  test::ByteWriter w(352, ByteOrder::kLittle);
  w.put<int32_t>(0, 348);
  const int16_t dim[8] = {3, 4, 4, 4, 1, 1, 1, 1};
  for (std::size_t i = 0; i < 8; ++i) w.put<int16_t>(40 + 2 * i, dim[i]);
  w.put<int16_t>(70, 2);
  w.put<int16_t>(72, 8);
  const float pixdim[4] = {1.0f, pixdim_x, 1.0f, 1.0f};
  for (std::size_t i = 0; i < 4; ++i) w.put<float>(76 + 4 * i, pixdim[i]);
  w.put<float>(108, 352.0f);
  w.put<float>(112, slope);
  w.put_text(344, "n+1", 4);
  Bytes file = w.bytes();
  file.resize(file.size() + 64);  // the voxels, all zero
  return file;
}

TEST(BadInput, NiftiPixdimAndScaling) {
  test::TempDir dir;
  const std::string p = dir.file("s.nii");
  test::write_file(p, nifti(std::nanf(""), 1.0f));
  SVX_EXPECT_THROW_WITH(open_volume(p), InputError, p, "pixdim", "x spacing is nan");
  test::write_file(p, nifti(0.0f, 1.0f));
  EXPECT_EQ(open_volume(p)->info().warnings.size(), 1u);
  test::write_file(p, nifti(1.0f, std::numeric_limits<float>::infinity()));
  SVX_EXPECT_THROW_WITH(open_volume(p), InputError, p, "scl_slope inf");
  test::write_file(p, nifti(1.0f, std::nanf("")));
  SVX_EXPECT_THROW_WITH(open_volume(p), InputError, p, "scl_slope nan");
}

// An HDF5 file with one dataset "/v" of `extent` ([z][y][x]) and, if `write`, its data.
void write_hdf5(const std::string& path, std::array<hsize_t, 3> extent, bool write,
                bool chunked = false) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t space = H5Screate_simple(3, extent.data(), nullptr);
  const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  if (chunked) {
    const std::array<hsize_t, 3> chunk{1, 4, 4};
    H5Pset_chunk(plist, 3, chunk.data());
  }
  const hid_t set =
      H5Dcreate2(file, "/v", H5T_NATIVE_UINT8, space, H5P_DEFAULT, plist, H5P_DEFAULT);
  if (write) {
    std::vector<uint8_t> data(extent[0] * extent[1] * extent[2], 7);
    H5Dwrite(set, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  }
  H5Dclose(set);
  H5Pclose(plist);
  H5Sclose(space);
  H5Fclose(file);
}

TEST(BadInput, Hdf5StorageMustHoldTheDataset) {
  test::TempDir dir;
  const std::string p = dir.file("v.h5");
  write_hdf5(p, {1024, 1024, 1024}, false);  // claims 1 GiB, stores nothing
  SVX_EXPECT_THROW_WITH(open_volume(p + ":/v"), InputError, p, "stores 0 bytes");
  write_hdf5(p, {32, 32, 16}, false, true);
  SVX_EXPECT_THROW_WITH(open_volume(p + ":/v"), InputError, p, "no chunk written");
  write_hdf5(p, {0, 32, 16}, false);
  SVX_EXPECT_THROW_WITH(open_volume(p + ":/v"), InputError, p, "z size 0");
  write_hdf5(p, {4, 8, 16}, true);
  // Each reader closed before the file is rewritten: its svx-read-worker holds libhdf5's lock
  // on the file while open, as any other process reading it would.
  EXPECT_EQ(open_volume(p + ":/v")->info().dims, (Index3{16, 8, 4}));
  write_hdf5(p, {4, 8, 16}, true, true);
  EXPECT_EQ(open_volume(p + ":/v")->info().dims, (Index3{16, 8, 4}));
}

}  // namespace
}  // namespace svx
