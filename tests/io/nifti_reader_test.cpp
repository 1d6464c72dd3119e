#include "io/nifti_reader.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

constexpr Index3 kDims{10, 7, 6};

// A NIfTI-1 header written field by field at the offsets of the standard.
Bytes nifti_header(Index3 dims, int16_t datatype, int16_t bitpix, ByteOrder order,
                   const char* magic = "n+1", float vox_offset = 352.0f) {
  test::ByteWriter w(352, order);  // 348 header bytes + 4 extension bytes (all zero)
  w.put<int32_t>(0, 348);
  const int16_t dim[8] = {3,
                          static_cast<int16_t>(dims.x),
                          static_cast<int16_t>(dims.y),
                          static_cast<int16_t>(dims.z),
                          1,
                          1,
                          1,
                          1};
  for (std::size_t i = 0; i < 8; ++i) w.put<int16_t>(40 + 2 * i, dim[i]);
  w.put<int16_t>(70, datatype);
  w.put<int16_t>(72, bitpix);
  const float pixdim[8] = {1.0f, 0.75f, 1.25f, 3.5f, 1.0f, 0, 0, 0};
  for (std::size_t i = 0; i < 8; ++i) w.put<float>(76 + 4 * i, pixdim[i]);
  w.put<float>(108, vox_offset);
  w.put<float>(112, 2.0f);   // scl_slope
  w.put<float>(116, -5.0f);  // scl_inter
  w.put_text(344, magic, 4);
  return w.bytes();
}

template <typename T>
void check_round_trip(int16_t datatype, VoxelType type, ByteOrder order, bool gz) {
  SCOPED_TRACE(::testing::Message() << "datatype " << datatype << (gz ? " .nii.gz" : " .nii")
                                    << (order == ByteOrder::kBig ? " big" : " little"));
  test::TempDir dir;
  const Bytes expected = test::make_volume<T>(kDims);
  Bytes file = test::concat(nifti_header(kDims, datatype, 8 * sizeof(T), order),
                            test::in_order(expected, sizeof(T), order));
  const std::string path = dir.file(gz ? "v.nii.gz" : "v.nii");
  test::write_file(path, gz ? test::gzip(file) : file);
  const auto reader = open_volume(path);
  EXPECT_EQ(reader->info().format, "nifti");
  EXPECT_EQ(reader->info().dims, kDims);
  EXPECT_EQ(reader->info().type, type);
  EXPECT_EQ(reader->info().byte_order, order);
  EXPECT_EQ(reader->info().compressed, gz);
  EXPECT_EQ(reader->info().spacing, (std::array<double, 3>{0.75, 1.25, 3.5}));
  test::expect_reads_match(*reader, expected);
}

TEST(NiftiReader, RoundTripsTypesOrdersAndCompression) {
  for (const ByteOrder order : {ByteOrder::kLittle, ByteOrder::kBig}) {
    for (const bool gz : {false, true}) {
      check_round_trip<uint8_t>(2, VoxelType::kU8, order, gz);
      check_round_trip<int16_t>(4, VoxelType::kI16, order, gz);
      check_round_trip<uint16_t>(512, VoxelType::kU16, order, gz);
      check_round_trip<float>(16, VoxelType::kF32, order, gz);
    }
  }
}

TEST(NiftiReader, HeaderFieldsAreDecodedByOffset) {
  const Bytes h = nifti_header(kDims, 512, 16, ByteOrder::kBig);
  const NiftiHeader parsed = parse_nifti_header(h, "mem");
  EXPECT_EQ(parsed.byte_order, ByteOrder::kBig);
  EXPECT_EQ(parsed.dim[0], 3);
  EXPECT_EQ(parsed.dim[1], 10);
  EXPECT_EQ(parsed.datatype, 512);
  EXPECT_EQ(parsed.bitpix, 16);
  EXPECT_FLOAT_EQ(parsed.pixdim[3], 3.5f);
  EXPECT_FLOAT_EQ(parsed.vox_offset, 352.0f);
  EXPECT_FLOAT_EQ(parsed.scl_slope, 2.0f);
  EXPECT_FLOAT_EQ(parsed.scl_inter, -5.0f);
}

TEST(NiftiReader, LargerVoxOffsetIsHonoured) {
  test::TempDir dir;
  const Bytes expected = test::make_volume<uint8_t>(kDims);
  Bytes file = nifti_header(kDims, 2, 8, ByteOrder::kLittle, "n+1", 400.0f);
  file.resize(400, std::byte{0xee});
  file = test::concat(file, expected);
  const std::string path = dir.file("off.nii");
  test::write_file(path, file);
  test::expect_reads_match(*open_volume(path), expected);
}

TEST(NiftiReader, BadFilesAreReported) {
  test::TempDir dir;
  const Bytes data(10 * 7 * 6 * 8);
  const std::string path = dir.file("bad.nii");
  test::write_file(path, test::concat(nifti_header(kDims, 2, 8, ByteOrder::kLittle, "n+2"), data));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "magic", "344");
  test::write_file(path, test::concat(nifti_header(kDims, 2, 8, ByteOrder::kLittle, "ni1"), data));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "ni1");
  test::write_file(path, test::concat(nifti_header(kDims, 64, 64, ByteOrder::kBig), data));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "datatype 64");
  test::write_file(path, test::concat(nifti_header(kDims, 16, 8, ByteOrder::kLittle), data));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "bitpix");
  Bytes bad_size = nifti_header(kDims, 2, 8, ByteOrder::kLittle);
  bad_size[0] = std::byte{0x11};
  test::write_file(path, test::concat(bad_size, data));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "sizeof_hdr");
  test::write_file(
      path, test::concat(nifti_header(kDims, 512, 16, ByteOrder::kLittle), Bytes(10 * 7 * 6)));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "expected at least 1192");
  test::write_file(path, Bytes(100));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "348");

  // A .nii.gz cut short: opening works (the header is intact), reading the end fails.
  const std::string gz = dir.file("cut.nii.gz");
  Bytes compressed = test::gzip(test::concat(nifti_header({64, 64, 64}, 2, 8, ByteOrder::kLittle),
                                             test::make_volume<uint8_t>({64, 64, 64})));
  compressed.resize(compressed.size() * 2 / 3);
  test::write_file(gz, compressed);
  const auto reader = open_volume(gz);
  Bytes dst(64 * 64 * 4);
  SVX_EXPECT_THROW_WITH(reader->read_box({{0, 0, 60}, {64, 64, 64}}, dst), InputError, gz,
                        "truncated");
}

}  // namespace
}  // namespace svx
