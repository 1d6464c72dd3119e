#include "io/tiff_reader.h"

#include <gtest/gtest.h>
#include <tiffio.h>

#include <filesystem>

#include "core/error.h"
#include "io/natural_order.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

// How a test slice file is written.
struct TiffLayout {
  uint16_t compression = COMPRESSION_NONE;
  uint32_t rows_per_strip = 0;  // 0: the whole slice in one strip
  uint32_t tile = 0;            // non-zero: square tiles of this size (a multiple of 16)
  bool big_endian = false;
  bool big_tiff = false;
  uint16_t predictor = 1;
  bool strips_reversed = false;  // uncompressed strips written last to first (raw strip writes)
};

struct TypeTags {
  uint16_t bits, format;
};
TypeTags tags_of(VoxelType t) {
  switch (t) {
    case VoxelType::kU8:
      return {8, SAMPLEFORMAT_UINT};
    case VoxelType::kU16:
      return {16, SAMPLEFORMAT_UINT};
    case VoxelType::kI16:
      return {16, SAMPLEFORMAT_INT};
    case VoxelType::kF32:
      return {32, SAMPLEFORMAT_IEEEFP};
  }
  return {0, 0};
}

// Writes slices [z0, z1) of a host-order volume as the pages of one TIFF file with libtiff.
void write_tiff(const std::string& path, const Bytes& volume, Index3 dims, VoxelType type,
                int64_t z0, int64_t z1, const TiffLayout& l, uint16_t samples = 1) {
  std::string mode = "w";
  mode += l.big_endian ? "b" : "l";
  if (l.big_tiff) mode += "8";
  TIFF* tif = TIFFOpen(path.c_str(), mode.c_str());
  ASSERT_NE(tif, nullptr);
  const std::size_t esize = voxel_type_size(type);
  const std::size_t plane = static_cast<std::size_t>(dims.x * dims.y) * esize;
  const TypeTags t = tags_of(type);
  for (int64_t z = z0; z < z1; ++z) {
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, static_cast<uint32_t>(dims.x));
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, static_cast<uint32_t>(dims.y));
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, t.bits);
    TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, t.format);
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, samples);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, samples == 1 ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB);
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif, TIFFTAG_COMPRESSION, l.compression);
    if (l.predictor != 1) TIFFSetField(tif, TIFFTAG_PREDICTOR, l.predictor);
    if (z1 - z0 > 1) {
      TIFFSetField(tif, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
      TIFFSetField(tif, TIFFTAG_PAGENUMBER, static_cast<uint16_t>(z - z0),
                   static_cast<uint16_t>(z1 - z0));
    }
    // Pixel data: the slice, or for samples > 1 the slice's values repeated per sample.
    Bytes slice(volume.begin() + static_cast<std::ptrdiff_t>(z * plane),
                volume.begin() + static_cast<std::ptrdiff_t>((z + 1) * plane));
    if (samples > 1) {
      Bytes wide;
      for (std::size_t i = 0; i < slice.size(); i += esize) {
        for (uint16_t s = 0; s < samples; ++s) {
          wide.insert(wide.end(), slice.begin() + static_cast<std::ptrdiff_t>(i),
                      slice.begin() + static_cast<std::ptrdiff_t>(i + esize));
        }
      }
      slice = wide;
    }
    const std::size_t row = static_cast<std::size_t>(dims.x) * esize * samples;
    if (l.tile) {
      TIFFSetField(tif, TIFFTAG_TILEWIDTH, l.tile);
      TIFFSetField(tif, TIFFTAG_TILELENGTH, l.tile);
      const std::size_t trow = std::size_t(l.tile) * esize * samples;
      Bytes tile(trow * l.tile);
      for (uint32_t ty = 0; ty < dims.y; ty += l.tile) {
        for (uint32_t tx = 0; tx < dims.x; tx += l.tile) {
          std::fill(tile.begin(), tile.end(), std::byte{0});
          for (uint32_t y = ty; y < std::min<uint32_t>(ty + l.tile, uint32_t(dims.y)); ++y) {
            const uint32_t w = std::min<uint32_t>(l.tile, uint32_t(dims.x) - tx);
            std::memcpy(tile.data() + (y - ty) * trow,
                        slice.data() + y * row + tx * esize * samples, w * esize * samples);
          }
          ASSERT_GE(TIFFWriteTile(tif, tile.data(), tx, ty, 0, 0), 0);
        }
      }
    } else {
      const uint32_t rps = l.rows_per_strip ? l.rows_per_strip : static_cast<uint32_t>(dims.y);
      TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, rps);
      if (l.strips_reversed) {  // no two neighbouring strips adjacent in the file
        const uint32_t strips = (uint32_t(dims.y) + rps - 1) / rps;
        for (uint32_t s = strips; s-- > 0;) {
          const uint32_t rows = std::min<uint32_t>(rps, uint32_t(dims.y) - s * rps);
          ASSERT_GE(TIFFWriteRawStrip(tif, s, slice.data() + s * rps * row, tmsize_t(rows * row)),
                    0);
        }
      } else {
        for (uint32_t y = 0; y < dims.y; ++y) {
          ASSERT_GE(TIFFWriteScanline(tif, slice.data() + y * row, y, 0), 0);
        }
      }
    }
    ASSERT_TRUE(TIFFWriteDirectory(tif));
  }
  TIFFClose(tif);
}

template <typename T>
Bytes volume_of(Index3 dims) {
  return test::make_volume<T>(dims);
}

Bytes volume_for(VoxelType type, Index3 dims) {
  switch (type) {
    case VoxelType::kU8:
      return volume_of<uint8_t>(dims);
    case VoxelType::kU16:
      return volume_of<uint16_t>(dims);
    case VoxelType::kI16:
      return volume_of<int16_t>(dims);
    case VoxelType::kF32:
      return volume_of<float>(dims);
  }
  return {};
}

// One file per slice in dir, named slice_<z>.tif (no zero padding: natural order matters).
void write_stack(const test::TempDir& dir, const Bytes& volume, Index3 dims, VoxelType type,
                 const TiffLayout& l) {
  for (int64_t z = 0; z < dims.z; ++z) {
    write_tiff(dir.file("slice_" + std::to_string(z) + ".tif"), volume, dims, type, z, z + 1, l);
  }
}

constexpr Index3 kDims{37, 29, 12};

class TiffStack : public ::testing::TestWithParam<std::tuple<VoxelType, int>> {};

TiffLayout layout_case(int c) {
  switch (c) {
    case 0:
      return {COMPRESSION_NONE, 0, 0, false, false, 1};  // one strip per slice
    case 1:
      return {COMPRESSION_NONE, 5, 0, true, false, 1};  // strips of 5 rows, big-endian
    case 2:
      return {COMPRESSION_LZW, 4, 0, false, false, 2};  // LZW + horizontal predictor
    case 3:
      return {COMPRESSION_ADOBE_DEFLATE, 0, 16, false, false, 1};  // Deflate tiles
    case 4:
      return {COMPRESSION_NONE, 0, 16, true, true, 1};  // raw tiles, big-endian BigTIFF
  }
  return {};
}

TEST_P(TiffStack, FolderReadsEveryVoxel) {
  const auto [type, c] = GetParam();
  TiffLayout l = layout_case(c);
  if (type == VoxelType::kF32 && l.predictor == 2) l.predictor = 3;  // floating-point predictor
  test::TempDir dir;
  const Bytes volume = volume_for(type, kDims);
  write_stack(dir, volume, kDims, type, l);
  const auto reader = open_tiff_volume(dir.file(""));
  EXPECT_EQ(reader->info().format, "tiff");
  EXPECT_EQ(reader->info().dims, kDims);
  EXPECT_EQ(reader->info().type, type);
  EXPECT_EQ(reader->info().data_files.size(), std::size_t(kDims.z));
  test::expect_reads_match(*reader, volume);
}

INSTANTIATE_TEST_SUITE_P(TypesAndLayouts, TiffStack,
                         ::testing::Combine(::testing::Values(VoxelType::kU8, VoxelType::kU16,
                                                              VoxelType::kI16, VoxelType::kF32),
                                            ::testing::Range(0, 5)));

// Uncompressed strips are read in runs of strips that lie back to back in the file (one pread
// a run): strips written in reverse order, so that no two neighbours are adjacent in the file,
// beside strips written in order, both of 3 rows and of 1 row, every voxel of every probe box.
TEST(TiffReader, StripsInAnyFileOrderReadAsRuns) {
  const VoxelType type = VoxelType::kU16;
  const Bytes volume = volume_for(type, kDims);
  for (const uint32_t rps : {1u, 3u}) {
    for (const bool reversed : {false, true}) {
      test::TempDir dir;
      TiffLayout l;
      l.rows_per_strip = rps;
      l.strips_reversed = reversed;
      write_stack(dir, volume, kDims, type, l);
      const auto reader = open_tiff_volume(dir.file(""));
      SCOPED_TRACE(::testing::Message() << rps << "-row strips" << (reversed ? ", reversed" : ""));
      test::expect_reads_match(*reader, volume);
    }
  }
}

TEST(TiffReader, MultiPageBigTiffIsOneVolume) {
  test::TempDir dir;
  const Bytes volume = volume_for(VoxelType::kU16, kDims);
  TiffLayout l{COMPRESSION_ADOBE_DEFLATE, 7, 0, false, true, 2};
  write_tiff(dir.file("stack.tif"), volume, kDims, VoxelType::kU16, 0, kDims.z, l);
  const auto reader = open_volume(dir.file("stack.tif"));
  EXPECT_EQ(reader->info().dims, kDims);
  ASSERT_FALSE(reader->info().details.empty());
  EXPECT_NE(reader->info().details[0].second.find("BigTIFF"), std::string::npos);
  test::expect_reads_match(*reader, volume);
}

TEST(TiffReader, FolderOfMultiPageFilesConcatenatesPages) {
  test::TempDir dir;
  const Bytes volume = volume_for(VoxelType::kU8, kDims);
  write_tiff(dir.file("part2.tif"), volume, kDims, VoxelType::kU8, 0, 5, {});
  write_tiff(dir.file("part10.tif"), volume, kDims, VoxelType::kU8, 5, kDims.z, {});
  const auto reader = open_volume(dir.file(""));
  test::expect_reads_match(*reader, volume);
}

TEST(TiffReader, GlobAndListFileKeepTheirOrder) {
  test::TempDir dir;
  const Bytes volume = volume_for(VoxelType::kU8, kDims);
  write_stack(dir, volume, kDims, VoxelType::kU8, {});
  write_tiff(dir.file("other_0.tif"), volume, kDims, VoxelType::kU8, 0, 1, {});
  // The glob must leave other_0.tif out and sort slice_10 after slice_9.
  test::expect_reads_match(*open_volume(dir.file("slice_*.tif")), volume);

  // A list in reverse order gives the volume upside down.
  std::string list = "# slices, top first\n\n";
  for (int64_t z = kDims.z - 1; z >= 0; --z) list += "slice_" + std::to_string(z) + ".tif\n";
  test::write_file(dir.file("slices.txt"), list);
  const auto reader = open_volume(dir.file("slices.txt"));
  const std::size_t plane = static_cast<std::size_t>(kDims.x * kDims.y);
  for (int64_t z = 0; z < kDims.z; ++z) {
    const Bytes got = test::read_box(*reader, {{0, 0, z}, {kDims.x, kDims.y, z + 1}});
    const Bytes want(volume.begin() + static_cast<std::ptrdiff_t>((kDims.z - 1 - z) * plane),
                     volume.begin() + static_cast<std::ptrdiff_t>((kDims.z - z) * plane));
    EXPECT_EQ(got, want) << "z " << z;
  }
}

TEST(TiffReader, OneSliceIsAVolumeOfDepthOne) {
  test::TempDir dir;
  const Index3 dims{20, 9, 1};
  const Bytes volume = volume_for(VoxelType::kF32, dims);
  write_tiff(dir.file("only.tiff"), volume, dims, VoxelType::kF32, 0, 1, {});
  const auto reader = open_volume(dir.file("only.tiff"));
  EXPECT_EQ(reader->info().dims, dims);
  test::expect_reads_match(*reader, volume);
}

TEST(TiffReader, SliceOfOtherSizeIsNamed) {
  test::TempDir dir;
  const Bytes volume = volume_for(VoxelType::kU16, kDims);
  write_stack(dir, volume, kDims, VoxelType::kU16, {});
  const Index3 small{kDims.x - 1, kDims.y, 1};
  write_tiff(dir.file("slice_7.tif"), volume_for(VoxelType::kU16, small), small, VoxelType::kU16, 0,
             1, {});
  SVX_EXPECT_THROW_WITH(open_tiff_volume(dir.file("")), InputError, "slice_7.tif", "slice 7",
                        "36x29 u16", "expected 37x29 u16");
}

TEST(TiffReader, SliceOfOtherTypeIsNamed) {
  test::TempDir dir;
  const Bytes volume = volume_for(VoxelType::kU16, kDims);
  write_stack(dir, volume, kDims, VoxelType::kU16, {});
  write_tiff(dir.file("slice_3.tif"), volume_for(VoxelType::kI16, kDims), kDims, VoxelType::kI16, 3,
             4, {});
  SVX_EXPECT_THROW_WITH(open_tiff_volume(dir.file("")), InputError, "slice_3.tif", "i16",
                        "expected 37x29 u16");
}

TEST(TiffReader, TruncatedSliceIsAnErrorBeforeReading) {
  test::TempDir dir;
  const Bytes volume = volume_for(VoxelType::kU16, kDims);
  write_stack(dir, volume, kDims, VoxelType::kU16, {COMPRESSION_NONE, 4});
  // libtiff writes the directory after the image data: keep the header and directory but drop
  // part of the data by rewriting the file with its last strip cut.
  const std::string victim = dir.file("slice_5.tif");
  Bytes bytes = test::read_file(victim);
  ASSERT_GT(bytes.size(), 100u);
  // Find the last strip: open with libtiff and read its offset.
  TIFF* tif = TIFFOpen(victim.c_str(), "r");
  ASSERT_NE(tif, nullptr);
  const uint32_t last = TIFFNumberOfStrips(tif) - 1;
  const uint64_t offset = TIFFGetStrileOffset(tif, last);
  TIFFClose(tif);
  if (offset + 10 < bytes.size()) {
    // Data after the directory: truncating the file there cuts the strip.
    bytes.resize(offset + 10);
  }
  test::write_file(victim, bytes);
  try {
    const auto reader = open_tiff_volume(dir.file(""));
    // If libtiff could still open the directory, reading the slice must fail cleanly.
    EXPECT_THROW(test::read_box(*reader, {{0, 0, 5}, {kDims.x, kDims.y, 6}}), InputError);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("slice_5.tif"), std::string::npos) << e.what();
  }
}

TEST(TiffReader, GarbageAndUnsupportedFilesAreInputErrors) {
  test::TempDir dir;
  test::write_file(dir.file("junk.tif"), std::string("this is not a TIFF file at all"));
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("junk.tif")), InputError, "junk.tif",
                        "cannot open as TIFF");
  const Bytes volume = volume_for(VoxelType::kU8, kDims);
  write_tiff(dir.file("rgb.tif"), volume, kDims, VoxelType::kU8, 0, 1, {}, 3);
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("rgb.tif")), InputError, "rgb.tif",
                        "3 samples per pixel");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("none_*.tif")), InputError, "no file matches");
  std::filesystem::create_directories(dir.file("empty"));
  SVX_EXPECT_THROW_WITH(open_tiff_volume(dir.file("empty")), InputError, "no .tif / .tiff file");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("empty")), InputError, "no DICOM image",
                        "nor TIFF slices");
  test::write_file(dir.file("list.lst"), std::string("missing.tif\n"));
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("list.lst")), IoError, "missing.tif");
}

// fuzz/fuzz_tiff's findings (2026-12-18). The first (CI): a 4 KiB file whose header gives tiles
// of 16 × 2147483664 made the reader ask for a 64 GiB tile buffer; refused at open now.
TEST(TiffReader, HugeTilesAndWidthsAreRefusedAtOpen) {
  const std::string file =
      std::string(SVX_TEST_DATA_DIR) + "/../fuzz/corpus/tiff/huge_tile_regression.tif";
  SVX_EXPECT_THROW_WITH(open_volume(file), InputError, "huge_tile_regression.tif",
                        "tiles of 16x2147483664", "over the 256 MiB a tile may hold");
  // Its second: a 4 KiB Deflate file claiming 3 422 552 072 × 8 pixels (a read asked for a
  // 6.8 GB strip). Every format is held to the per-axis limit of io/volume_limits.h, and since
  // 2026-12-21 a compressed strip to 1 GiB, which this file's first strip meets first.
  const std::string wide =
      std::string(SVX_TEST_DATA_DIR) + "/../fuzz/corpus/tiff/wide_strip_regression.tif";
  SVX_EXPECT_THROW_WITH(open_volume(wide), InputError, "wide_strip_regression.tif",
                        "strips of 1 rows of 3422552072 pixels (6845104144 bytes)");
  // Its third: a tile offset array shorter than the tile count aborted the process inside
  // libtiff's on-demand offset loading (an assertion); the offsets are loaded at open now.
  const std::string offsets =
      std::string(SVX_TEST_DATA_DIR) + "/../fuzz/corpus/tiff/short_offsets_regression.tif";
  SVX_EXPECT_THROW_WITH(open_volume(offsets), InputError, "short_offsets_regression.tif",
                        "cannot open as TIFF");
  // The long campaign's (2026-12-21): a 340-byte file of compressed strips of 63 239 rows of
  // 16 776 968 pixels made a read ask for a 2 TB strip buffer; refused at open now.
  const std::string tall =
      std::string(SVX_TEST_DATA_DIR) + "/../fuzz/corpus/tiff/tall_strip_regression.tif";
  SVX_EXPECT_THROW_WITH(open_volume(tall), InputError, "tall_strip_regression.tif",
                        "strips of 63239 rows of 16776968 pixels",
                        "over the 1024 MiB a compressed strip may hold");
  // The same campaign's, later: a 305-byte uncompressed file whose 270 353 strips all point at
  // the same bytes read as a 2 × 2 162 824 u16 image (8.7 MB of pixels from 305 bytes).
  const std::string phantom =
      std::string(SVX_TEST_DATA_DIR) + "/../fuzz/corpus/tiff/phantom_pixels_regression.tif";
  SVX_EXPECT_THROW_WITH(open_volume(phantom), InputError, "phantom_pixels_regression.tif",
                        "2x2162824 uncompressed pixels need 8651296 bytes, the file has 305");
}

TEST(TiffReader, BoxOutsideTheVolumeIsRefused) {
  test::TempDir dir;
  const Bytes volume = volume_for(VoxelType::kU8, kDims);
  write_stack(dir, volume, kDims, VoxelType::kU8, {});
  const auto reader = open_tiff_volume(dir.file(""));
  Bytes out(8);
  EXPECT_THROW(reader->read_box({{0, 0, kDims.z - 1}, {2, 2, kDims.z + 1}}, out), InputError);
}

TEST(NaturalOrder, NumbersCompareByValue) {
  std::vector<std::string> names{"s10.tif", "s9.tif", "s010b.tif", "s1.tif", "a.tif", "s2.tif"};
  natural_sort(names);
  EXPECT_EQ(names, (std::vector<std::string>{"a.tif", "s1.tif", "s2.tif", "s9.tif", "s10.tif",
                                             "s010b.tif"}));
  EXPECT_TRUE(natural_less("img2", "img10"));
  EXPECT_FALSE(natural_less("img10", "img2"));
  EXPECT_TRUE(natural_less("img02", "img2"));  // equal numbers: byte order decides
  EXPECT_FALSE(natural_less("x", "x"));
}

}  // namespace
}  // namespace svx
