// The readers on the real scans shipped in data/ (see data/README.md). Expected checksums were
// computed independently of svx, with Python's own gzip/zlib, by tests/io/reference_checksums.py:
//
//   python3 tests/io/reference_checksums.py
//
// which decompresses each file, finds the voxels from the header (NIfTI: vox_offset at byte
// 108; MetaImage: the whole .zraw is one zlib stream), cuts each box out with plain index
// arithmetic (x fastest, then y, then z) and prints zlib.crc32 and the byte sum of the box.
// The boxes below are listed in the script's order; the test reads them in that order, so the
// late slab is read before the early one (the compressed readers must seek backwards).

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "io/volume_reader.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

struct ExpectedBox {
  Box3 box;
  uint32_t crc32;
  uint64_t sum;
};

std::string data_file(const char* name) {
  return std::string(SVX_TEST_DATA_DIR) + "/" + name;
}

void check_boxes(const VolumeReader& reader, const std::vector<ExpectedBox>& boxes) {
  for (const ExpectedBox& e : boxes) {
    SCOPED_TRACE(fmt::format("box lo=({}, {}, {}) hi=({}, {}, {})", e.box.lo.x, e.box.lo.y,
                             e.box.lo.z, e.box.hi.x, e.box.hi.y, e.box.hi.z));
    const Bytes bytes = test::read_box(reader, e.box);
    EXPECT_EQ(test::crc32_of(bytes), e.crc32);
    EXPECT_EQ(test::sum_of(bytes), e.sum);
  }
}

TEST(RealVolumes, BonsaiNiftiGz) {
  const auto reader = open_volume(data_file("bonsai.nii.gz"));
  const VolumeInfo& info = reader->info();
  EXPECT_EQ(info.format, "nifti");
  EXPECT_TRUE(info.compressed);
  EXPECT_EQ(info.dims, (Index3{256, 256, 256}));
  EXPECT_EQ(info.type, VoxelType::kU8);
  EXPECT_EQ(info.spacing, (std::array<double, 3>{1.0, 1.0, 1.0}));
  check_boxes(
      *reader,
      {
          {{{0, 0, 128}, {256, 256, 129}}, 0xa59e45ca, 120918},      // full z-slice
          {{{100, 90, 110}, {137, 119, 121}}, 0xc9d6ab75, 75120},    // interior box
          {{{160, 150, 200}, {256, 256, 256}}, 0xa253b51d, 633522},  // touches the far corner
          {{{0, 0, 226}, {256, 256, 236}}, 0x169bfe57, 99695},       // late slab ...
          {{{0, 0, 3}, {256, 256, 9}}, 0x911b71fc, 24269701},        // ... then an early one
          {{{0, 0, 0}, {256, 256, 256}}, 0xf5fd13a7, 225901147},     // everything
      });
}

TEST(RealVolumes, TorsoLabelNiftiGz) {
  const auto reader = open_volume(data_file("torsoLabel.nii.gz"));
  const VolumeInfo& info = reader->info();
  EXPECT_EQ(info.dims, (Index3{384, 320, 89}));
  EXPECT_EQ(info.type, VoxelType::kU8);
  // pixdim as stored: float32 0.782 and 5.
  EXPECT_DOUBLE_EQ(info.spacing[0], static_cast<double>(0.782f));
  EXPECT_DOUBLE_EQ(info.spacing[1], static_cast<double>(0.782f));
  EXPECT_DOUBLE_EQ(info.spacing[2], 5.0);
  check_boxes(*reader, {
                           {{{0, 0, 60}, {384, 320, 61}}, 0x84ada161, 77869},
                           {{{150, 120, 50}, {230, 200, 70}}, 0x2871a18d, 259234},
                           {{{250, 200, 70}, {384, 320, 89}}, 0xb560c39b, 438816},
                           {{{0, 0, 80}, {384, 320, 89}}, 0x06f5e250, 456391},
                           {{{0, 0, 14}, {384, 320, 20}}, 0xda06231d, 567292},
                           {{{0, 0, 0}, {384, 320, 89}}, 0xe441ee54, 5458798},
                       });
}

TEST(RealVolumes, FrogTissueMetaImageZraw) {
  const auto reader = open_volume(data_file("frogtissue.mhd"));
  const VolumeInfo& info = reader->info();
  EXPECT_EQ(info.format, "metaimage");
  EXPECT_TRUE(info.compressed);
  EXPECT_EQ(info.dims, (Index3{500, 470, 136}));
  EXPECT_EQ(info.type, VoxelType::kU8);
  EXPECT_EQ(info.spacing, (std::array<double, 3>{1.0, 1.0, 1.5}));
  check_boxes(*reader, {
                           {{{0, 0, 68}, {500, 470, 69}}, 0xf6cb0381, 95838},
                           {{{166, 156, 45}, {203, 185, 56}}, 0x035ba15b, 41310},
                           {{{300, 250, 90}, {500, 470, 136}}, 0x4d053c26, 15327},
                           {{{0, 0, 130}, {500, 470, 136}}, 0x1a0d81df, 63271},
                           {{{0, 0, 1}, {500, 470, 5}}, 0x3885589b, 25578},
                           {{{0, 0, 0}, {500, 470, 136}}, 0x676bd40f, 12279472},
                       });
}

TEST(RealVolumes, ConcurrentSlabReadsOfACompressedScan) {
  // The build reads slabs from several threads; the compressed path must serialise correctly.
  const auto reader = open_volume(data_file("bonsai.nii.gz"));
  const Bytes whole = test::read_box(*reader, {{0, 0, 0}, {256, 256, 256}});
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      try {
        for (int z = 255 - t * 7; z >= 0; z -= 29) {
          const Box3 box{{0, 10, z}, {256, 200, z + 1}};
          if (test::read_box(*reader, box) != test::extract_box(whole, {256, 256, 256}, 1, box)) {
            ++failures;
          }
        }
      } catch (...) {
        ++failures;  // an exception escaping a thread would abort the whole test binary
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(failures.load(), 0);
}

TEST(RealVolumes, TorsoTiledTwiceAlongZAsRaw) {
  // Re-tile the real scan into a bigger raw volume and read boxes straddling the seam.
  const auto torso = open_volume(data_file("torsoLabel.nii.gz"));
  const Index3 dims = torso->info().dims;
  const Bytes once = test::read_box(*torso, {{0, 0, 0}, dims});
  test::TempDir dir;
  const std::string path = dir.file("torso_x2.raw");
  test::write_file(path, test::concat(once, once));
  test::write_file(path + ".toml", std::string("dims = [384, 320, 178]\ntype = \"u8\"\n"
                                               "spacing = [0.782, 0.782, 5.0]\n"));
  const auto tiled = open_volume(path);
  EXPECT_EQ(tiled->info().dims, (Index3{384, 320, 178}));
  check_boxes(*tiled,
              {
                  {{{50, 60, 80}, {300, 250, 100}}, 0x230b58df, 369925},  // straddles z = 88 | 89
                  {{{0, 0, 88}, {384, 320, 90}}, 0x4acb38dd, 13299},  // the two planes at the seam
              });
  // The second copy reads like the original.
  const Box3 late{{20, 30, 89 + 60}, {380, 300, 89 + 75}};
  const Box3 early{{20, 30, 60}, {380, 300, 75}};
  EXPECT_EQ(test::read_box(*tiled, late), test::read_box(*torso, early));
}

TEST(RealVolumes, TruncatedCopyOfARealScanFailsWithTheFileName) {
  test::TempDir dir;
  Bytes compressed = test::read_file(data_file("bonsai.nii.gz"));
  compressed.resize(compressed.size() / 2);
  const std::string path = dir.file("bonsai_cut.nii.gz");
  test::write_file(path, compressed);
  const auto reader = open_volume(path);
  EXPECT_EQ(reader->info().dims, (Index3{256, 256, 256}));
  Bytes dst(256 * 256 * 8);
  SVX_EXPECT_THROW_WITH(reader->read_box({{0, 0, 240}, {256, 256, 248}}, dst), InputError, path,
                        "truncated");
}

}  // namespace
}  // namespace svx
