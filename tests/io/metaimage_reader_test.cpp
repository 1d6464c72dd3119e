#include "io/metaimage_reader.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

constexpr Index3 kDims{12, 5, 9};

std::string meta_header(const std::string& element_type, bool msb, bool compressed,
                        const std::string& data_file, const std::string& extra = "") {
  return fmt::format(
      "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = {}\n"
      "CompressedData = {}\n{}TransformMatrix = 1 0 0 0 1 0 0 0 1\nOffset = 0 0 0\n"
      "ElementSpacing = 0.5 2 1.5\nDimSize = {} {} {}\nElementType = {}\n"
      "ElementDataFile = {}\n",
      msb ? "True" : "False", compressed ? "True" : "False", extra, kDims.x, kDims.y, kDims.z,
      element_type, data_file);
}

template <typename T>
void check_round_trip(const std::string& element_type, VoxelType type, bool msb, bool compressed,
                      bool local) {
  SCOPED_TRACE(::testing::Message()
               << element_type << (msb ? " MSB" : " LSB") << (compressed ? " zlib" : " raw")
               << (local ? " .mha" : " .mhd"));
  test::TempDir dir;
  const Bytes expected = test::make_volume<T>(kDims);
  const ByteOrder order = msb ? ByteOrder::kBig : ByteOrder::kLittle;
  Bytes payload = test::in_order(expected, sizeof(T), order);
  if (compressed) payload = test::zlib(payload);
  // A stale CompressedDataSize, as real files carry (see metaimage_reader.h): must not matter.
  const std::string extra = compressed ? "CompressedDataSize = 17\n" : "";
  std::string path;
  if (local) {
    path = dir.file("v.mha");
    test::write_file(
        path,
        test::concat(test::to_bytes(meta_header(element_type, msb, compressed, "LOCAL", extra)),
                     payload));
  } else {
    path = dir.file("v.mhd");
    const std::string data_name = compressed ? "v.zraw" : "v.raw";
    test::write_file(dir.file(data_name), payload);
    test::write_file(path, meta_header(element_type, msb, compressed, data_name, extra));
  }
  const auto reader = open_volume(path);
  EXPECT_EQ(reader->info().format, "metaimage");
  EXPECT_EQ(reader->info().dims, kDims);
  EXPECT_EQ(reader->info().type, type);
  EXPECT_EQ(reader->info().byte_order, order);
  EXPECT_EQ(reader->info().compressed, compressed);
  EXPECT_EQ(reader->info().spacing, (std::array<double, 3>{0.5, 2.0, 1.5}));
  test::expect_reads_match(*reader, expected);
}

TEST(MetaImageReader, RoundTripsTypesOrdersCompressionAndLocalData) {
  for (const bool msb : {false, true}) {
    for (const bool compressed : {false, true}) {
      for (const bool local : {false, true}) {
        check_round_trip<uint8_t>("MET_UCHAR", VoxelType::kU8, msb, compressed, local);
        check_round_trip<uint16_t>("MET_USHORT", VoxelType::kU16, msb, compressed, local);
        check_round_trip<int16_t>("MET_SHORT", VoxelType::kI16, msb, compressed, local);
        check_round_trip<float>("MET_FLOAT", VoxelType::kF32, msb, compressed, local);
      }
    }
  }
}

TEST(MetaImageReader, HeaderSizeElementSizeAndElementByteOrderMSB) {
  test::TempDir dir;
  const Bytes expected = test::make_volume<uint16_t>(kDims);
  test::write_file(dir.file("h.raw"),
                   test::concat(Bytes(21), test::in_order(expected, 2, ByteOrder::kBig)));
  const std::string path = dir.file("h.mhd");
  test::write_file(path, fmt::format("NDims = 3\nDimSize = {} {} {}\nElementSize = 3 4 5\n"
                                     "ElementByteOrderMSB = True\nHeaderSize = 21\n"
                                     "ElementType = MET_USHORT\nElementDataFile = h.raw\n",
                                     kDims.x, kDims.y, kDims.z));
  const auto reader = open_volume(path);
  EXPECT_EQ(reader->info().spacing, (std::array<double, 3>{3.0, 4.0, 5.0}));
  test::expect_reads_match(*reader, expected);

  // HeaderSize = -1: the data are the last bytes of the file.
  test::write_file(path, fmt::format("NDims = 3\nDimSize = {} {} {}\nElementByteOrderMSB = True\n"
                                     "HeaderSize = -1\nElementType = MET_USHORT\n"
                                     "ElementDataFile = h.raw\n",
                                     kDims.x, kDims.y, kDims.z));
  test::expect_reads_match(*open_volume(path), expected);
}

TEST(MetaImageReader, BadHeadersAreReported) {
  test::TempDir dir;
  const std::string path = dir.file("bad.mhd");
  test::write_file(path, meta_header("MET_UCHAR", false, false, "absent.raw"));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "absent.raw");
  test::write_file(dir.file("d.raw"), Bytes(12 * 5 * 9 * 8));
  test::write_file(path, meta_header("MET_DOUBLE", false, false, "d.raw"));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "MET_DOUBLE");
  test::write_file(path,
                   "NDims = 2\nDimSize = 3 4\nElementType = MET_UCHAR\n"
                   "ElementDataFile = d.raw\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "NDims");
  test::write_file(path, "NDims = 3\nElementType = MET_UCHAR\nElementDataFile = d.raw\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "DimSize");
  test::write_file(path, "NDims = 3\nDimSize = 3 4 5\nElementType = MET_UCHAR\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "ElementDataFile");
  test::write_file(path,
                   "NDims = 3\nDimSize = 300 4 5\nElementType = MET_FLOAT\n"
                   "ElementDataFile = d.raw\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, "d.raw", "24000");
  test::write_file(path,
                   "NDims = 3\nDimSize = 3 4 5\nElementType = MET_UCHAR\n"
                   "ElementDataFile = slice%03d.raw 1 5 1\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "multi-file");
}

}  // namespace
}  // namespace svx
