#include "io/raw_reader.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

constexpr Index3 kDims{13, 11, 7};  // odd sizes: no accidental alignment

template <typename T>
void round_trip_with_options(VoxelType type, ByteOrder order, uint64_t header_bytes) {
  test::TempDir dir;
  const std::string path = dir.file("volume.raw");
  const Bytes expected = test::make_volume<T>(kDims);
  Bytes file(header_bytes, std::byte{0x5a});
  file = test::concat(file, test::in_order(expected, sizeof(T), order));
  test::write_file(path, file);

  VolumeOpenOptions options;
  options.dims = kDims;
  options.type = type;
  options.byte_order = order;
  options.header_bytes = header_bytes;
  options.spacing = std::array<double, 3>{0.5, 0.25, 2.0};
  const auto reader = open_volume(path, options);
  EXPECT_EQ(reader->info().format, "raw");
  EXPECT_EQ(reader->info().dims, kDims);
  EXPECT_EQ(reader->info().type, type);
  EXPECT_EQ(reader->info().byte_order, order);
  EXPECT_EQ(reader->info().spacing, (std::array<double, 3>{0.5, 0.25, 2.0}));
  EXPECT_FALSE(reader->info().compressed);
  test::expect_reads_match(*reader, expected);
}

TEST(RawReader, RoundTripsEveryTypeAndByteOrder) {
  round_trip_with_options<uint8_t>(VoxelType::kU8, ByteOrder::kLittle, 0);
  round_trip_with_options<uint16_t>(VoxelType::kU16, ByteOrder::kLittle, 0);
  round_trip_with_options<uint16_t>(VoxelType::kU16, ByteOrder::kBig, 0);
  round_trip_with_options<int16_t>(VoxelType::kI16, ByteOrder::kBig, 17);
  round_trip_with_options<int16_t>(VoxelType::kI16, ByteOrder::kLittle, 0);
  round_trip_with_options<float>(VoxelType::kF32, ByteOrder::kLittle, 1024);
  round_trip_with_options<float>(VoxelType::kF32, ByteOrder::kBig, 3);
}

TEST(RawReader, SidecarDescribesTheFile) {
  test::TempDir dir;
  const std::string path = dir.file("scan.dat");
  const Bytes expected = test::make_volume<uint16_t>(kDims);
  test::write_file(path, test::concat(Bytes(100), test::in_order(expected, 2, ByteOrder::kBig)));
  test::write_file(path + ".toml", std::string("dims = [13, 11, 7]\n"
                                               "type = \"u16\"\n"
                                               "byte_order = \"big\"\n"
                                               "header_bytes = 100\n"
                                               "spacing = [1, 1.5, 3.25]\n"));
  const auto reader = open_volume(path);
  EXPECT_EQ(reader->info().dims, kDims);
  EXPECT_EQ(reader->info().type, VoxelType::kU16);
  EXPECT_EQ(reader->info().byte_order, ByteOrder::kBig);
  EXPECT_EQ(reader->info().spacing, (std::array<double, 3>{1.0, 1.5, 3.25}));
  test::expect_reads_match(*reader, expected);

  // Options that agree are fine; options that disagree are an error, not a silent choice.
  VolumeOpenOptions agree;
  agree.dims = kDims;
  EXPECT_NO_THROW(open_volume(path, agree));
  VolumeOpenOptions disagree;
  disagree.type = VoxelType::kU8;
  SVX_EXPECT_THROW_WITH(open_volume(path, disagree), InputError, path + ".toml", "type");
}

TEST(RawReader, BadSidecarsAreReported) {
  test::TempDir dir;
  const std::string path = dir.file("v.raw");
  test::write_file(path, Bytes(13 * 11 * 7));
  test::write_file(path + ".toml", std::string("dims = [13, 11, 7]\ntype = \"u12\"\n"));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path + ".toml", "u12");
  test::write_file(path + ".toml", std::string("dims = [13, 11]\ntype = \"u8\"\n"));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path + ".toml", "dims");
  test::write_file(path + ".toml", std::string("dims = [13, 11, 7]\ntype = \"u8\"\ndim = 3\n"));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path + ".toml", "unknown key 'dim'");
  test::write_file(path + ".toml", std::string("dims = [13, 11, 7\n"));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path + ".toml", "TOML");
}

TEST(RawReader, WithoutSidecarOrOptionsSaysWhatIsMissing) {
  test::TempDir dir;
  const std::string path = dir.file("bare.bin");
  test::write_file(path, Bytes(64));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, ".toml", "dimensions");
}

TEST(RawReader, TruncatedFileStatesExpectedAndActualSize) {
  test::TempDir dir;
  const std::string path = dir.file("short.raw");
  test::write_file(path, Bytes(13 * 11 * 7 * 2 - 1));
  VolumeOpenOptions options;
  options.dims = kDims;
  options.type = VoxelType::kU16;
  SVX_EXPECT_THROW_WITH(open_volume(path, options), InputError, path, "2001", "2002");
  options.header_bytes = 4;  // too long by header: also exact-size checked
  test::write_file(path, Bytes(13 * 11 * 7 * 2 + 5));
  SVX_EXPECT_THROW_WITH(open_volume(path, options), InputError, path, "2007", "2006");
}

TEST(RawReader, BoxOutsideTheVolumeIsAnInputError) {
  test::TempDir dir;
  const std::string path = dir.file("v.raw");
  test::write_file(path, Bytes(13 * 11 * 7));
  VolumeOpenOptions options;
  options.dims = kDims;
  options.type = VoxelType::kU8;
  const auto reader = open_volume(path, options);
  Bytes dst(2 * 2 * 2);
  SVX_EXPECT_THROW_WITH(reader->read_box({{12, 0, 0}, {14, 2, 2}}, dst), InputError, path,
                        "outside");
  SVX_EXPECT_THROW_WITH(reader->read_box({{-1, 0, 0}, {1, 2, 2}}, dst), InputError, path,
                        "outside");
  EXPECT_THROW(reader->read_box({{0, 0, 0}, {2, 2, 3}}, dst), std::invalid_argument);
  Bytes none;
  EXPECT_NO_THROW(reader->read_box({{3, 3, 3}, {3, 5, 5}}, none));  // empty box
}

TEST(RawReader, WideVolumeUsesRowPathsCorrectly) {
  // Rows longer than the reader's batching span (4 MiB) go straight into the destination.
  test::TempDir dir;
  const std::string path = dir.file("wide.raw");
  const Index3 dims{(5 << 20) / 2, 2, 2};  // 2.5 Mi u16 voxels per row = 5 MiB
  const Bytes expected = test::make_volume<uint16_t>(dims);
  test::write_file(path, expected);
  VolumeOpenOptions options;
  options.dims = dims;
  options.type = VoxelType::kU16;
  const auto reader = open_volume(path, options);
  const Box3 box{{1, 0, 0}, {dims.x - 1, 2, 2}};
  EXPECT_EQ(test::read_box(*reader, box), test::extract_box(expected, dims, 2, box));
}

}  // namespace
}  // namespace svx
