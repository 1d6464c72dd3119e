#include "io/nrrd_reader.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

constexpr Index3 kDims{9, 14, 5};

struct NrrdCase {
  bool detached;
  bool gzip;
  ByteOrder order;
};

std::string header_text(const std::string& type, Index3 dims, const NrrdCase& c,
                        const std::string& data_file, const std::string& extra = "") {
  std::string h = "NRRD0004\n# written by the svx tests\n";
  h += "type: " + type + "\n";
  h += "dimension: 3\n";
  h += fmt::format("sizes: {} {} {}\n", dims.x, dims.y, dims.z);
  h += "space directions: (0.5,0,0) (0,3,4) (0,0,2)\n";  // spacing 0.5, 5, 2
  h += std::string("endian: ") + (c.order == ByteOrder::kBig ? "big" : "little") + "\n";
  h += std::string("encoding: ") + (c.gzip ? "gzip" : "raw") + "\n";
  h += "key:=value pairs are ignored\n";
  h += extra;
  if (c.detached) h += "data file: " + data_file + "\n";
  return h;
}

// Writes the volume as NRRD; returns the path to open.
std::string write_nrrd(const test::TempDir& dir, const std::string& type, Index3 dims,
                       const Bytes& host_data, std::size_t esize, const NrrdCase& c) {
  Bytes payload = test::in_order(host_data, esize, c.order);
  if (c.gzip) payload = test::gzip(payload);
  if (c.detached) {
    const std::string data_name = c.gzip ? "payload.raw.gz" : "payload.raw";
    test::write_file(dir.file(data_name), payload);
    const std::string path = dir.file("volume.nhdr");
    test::write_file(path, header_text(type, dims, c, data_name));
    return path;
  }
  const std::string path = dir.file("volume.nrrd");
  test::write_file(path,
                   test::concat(test::to_bytes(header_text(type, dims, c, "") + "\n"), payload));
  return path;
}

class NrrdRoundTrip : public ::testing::TestWithParam<std::tuple<bool, bool, ByteOrder>> {};

template <typename T>
void check_round_trip(const std::string& type_name, VoxelType type, const NrrdCase& c) {
  SCOPED_TRACE(type_name);
  test::TempDir dir;
  const Bytes expected = test::make_volume<T>(kDims);
  const std::string path = write_nrrd(dir, type_name, kDims, expected, sizeof(T), c);
  const auto reader = open_volume(path);
  EXPECT_EQ(reader->info().format, "nrrd");
  EXPECT_EQ(reader->info().dims, kDims);
  EXPECT_EQ(reader->info().type, type);
  EXPECT_EQ(reader->info().compressed, c.gzip);
  EXPECT_EQ(reader->info().byte_order, sizeof(T) > 1 ? c.order : ByteOrder::kLittle);
  EXPECT_DOUBLE_EQ(reader->info().spacing[0], 0.5);
  EXPECT_DOUBLE_EQ(reader->info().spacing[1], 5.0);
  EXPECT_DOUBLE_EQ(reader->info().spacing[2], 2.0);
  test::expect_reads_match(*reader, expected);
}

TEST_P(NrrdRoundTrip, EveryType) {
  const auto [detached, gzip, order] = GetParam();
  const NrrdCase c{detached, gzip, order};
  check_round_trip<uint8_t>("uchar", VoxelType::kU8, c);
  check_round_trip<uint8_t>("unsigned char", VoxelType::kU8, c);
  check_round_trip<uint16_t>("ushort", VoxelType::kU16, c);
  check_round_trip<uint16_t>("uint16_t", VoxelType::kU16, c);
  check_round_trip<int16_t>("short", VoxelType::kI16, c);
  check_round_trip<int16_t>("signed short int", VoxelType::kI16, c);
  check_round_trip<float>("float", VoxelType::kF32, c);
}

INSTANTIATE_TEST_SUITE_P(AttachedDetachedRawGzipEndians, NrrdRoundTrip,
                         ::testing::Combine(::testing::Bool(), ::testing::Bool(),
                                            ::testing::Values(ByteOrder::kLittle,
                                                              ByteOrder::kBig)));

TEST(NrrdReader, SpacingsFieldAndByteAndLineSkip) {
  test::TempDir dir;
  const Bytes expected = test::make_volume<uint16_t>(kDims);
  // Detached raw data after two text lines and 6 junk bytes.
  Bytes payload = test::to_bytes("line one\nline two\n");
  payload = test::concat(payload, Bytes(6, std::byte{0x77}));
  payload = test::concat(payload, test::in_order(expected, 2, ByteOrder::kLittle));
  test::write_file(dir.file("skip.raw"), payload);
  const std::string path = dir.file("skip.nhdr");
  test::write_file(path, std::string("NRRD0005\ntype: uint16\ndimension: 3\nsizes: 9 14 5\n"
                                     "spacings: 0.7 0.8 nan\nendian: little\nencoding: raw\n"
                                     "line skip: 2\nbyte skip: 6\ndata file: skip.raw\n"));
  const auto reader = open_volume(path);
  EXPECT_EQ(reader->info().spacing, (std::array<double, 3>{0.7, 0.8, 1.0}));
  test::expect_reads_match(*reader, expected);

  // byte skip -1: the data are the last bytes of the file.
  const Bytes tail = test::concat(Bytes(33, std::byte{1}), expected);
  test::write_file(dir.file("tail.raw"), tail);
  const std::string tail_path = dir.file("tail.nhdr");
  test::write_file(tail_path, std::string("NRRD0004\ntype: ushort\ndimension: 3\nsizes: 9 14 5\n"
                                          "endian: little\nencoding: raw\nbyte skip: -1\n"
                                          "data file: tail.raw\n"));
  test::expect_reads_match(*open_volume(tail_path), expected);

  // gzip: byte skip applies to the decompressed stream.
  test::write_file(
      dir.file("skip.gz"),
      test::gzip(test::concat(Bytes(10), test::in_order(expected, 2, ByteOrder::kBig))));
  const std::string gz_path = dir.file("skipgz.nhdr");
  test::write_file(gz_path, std::string("NRRD0004\ntype: ushort\ndimension: 3\nsizes: 9 14 5\n"
                                        "endian: big\nencoding: gz\nbyte skip: 10\n"
                                        "data file: skip.gz\n"));
  test::expect_reads_match(*open_volume(gz_path), expected);
}

TEST(NrrdReader, CrLfHeaderIsAccepted) {
  test::TempDir dir;
  const Bytes expected = test::make_volume<uint8_t>(kDims);
  const std::string path = dir.file("crlf.nrrd");
  test::write_file(path, test::concat(test::to_bytes("NRRD0004\r\ntype: uint8\r\ndimension: 3\r\n"
                                                     "sizes: 9 14 5\r\nencoding: raw\r\n\r\n"),
                                      expected));
  test::expect_reads_match(*open_volume(path), expected);
}

TEST(NrrdReader, BadHeadersAreReported) {
  test::TempDir dir;
  const std::string path = dir.file("bad.nrrd");
  const Bytes data(9 * 14 * 5 * 4);
  auto write = [&](const std::string& header) {
    test::write_file(path, test::concat(test::to_bytes(header + "\n"), data));
  };
  write("NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "sizes");
  write("NRRD0004\ntype: double\ndimension: 3\nsizes: 9 14 5\nendian: little\nencoding: raw\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "double");
  write("NRRD0004\ntype: uchar\ndimension: 4\nsizes: 1 9 14 5\nencoding: raw\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "dimension", "4");
  write("NRRD0004\ntype: short\ndimension: 3\nsizes: 9 14 5\nencoding: raw\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "endian");
  write("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 9 14 5\nencoding: bzip2\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "bzip2");
  write("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 9 14\nencoding: raw\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "sizes");
  write("P5\n9 14\n255\n");
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "NRRD");
  // Too little data after the header.
  test::write_file(path, std::string("NRRD0004\ntype: float\ndimension: 3\nsizes: 9 14 5\n"
                                     "endian: little\nencoding: raw\n\n1234"));
  SVX_EXPECT_THROW_WITH(open_volume(path), InputError, path, "2520");
  // Detached header naming a data file that does not exist.
  const std::string nhdr = dir.file("missing.nhdr");
  test::write_file(nhdr, std::string("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 9 14 5\n"
                                     "encoding: raw\ndata file: nowhere.raw\n"));
  SVX_EXPECT_THROW_WITH(open_volume(nhdr), InputError, nhdr, "nowhere.raw");
}

}  // namespace
}  // namespace svx
