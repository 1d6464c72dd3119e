#include "io/zarr_reader.h"

#include <blosc.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "core/error.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;
namespace fs = std::filesystem;

enum class Codec { kNone, kZlib, kGzip, kBlosc };

struct ZarrCase {
  VoxelType type = VoxelType::kU16;
  Codec codec = Codec::kNone;
  bool fortran = false;
  char separator = '.';
  ByteOrder order = ByteOrder::kLittle;
  Index3 chunk{8, 16, 5};         // x y z: none divides kDims
  bool five_d = false;            // t c z y x with t = c = 1
  std::set<std::string> missing;  // chunk keys left unwritten
  std::string fill = "0";         // fill_value as JSON
};

constexpr Index3 kDims{37, 29, 12};

std::string dtype_of(VoxelType t, ByteOrder o) {
  const char* e = o == ByteOrder::kBig ? ">" : "<";
  switch (t) {
    case VoxelType::kU8:
      return "|u1";
    case VoxelType::kU16:
      return std::string(e) + "u2";
    case VoxelType::kI16:
      return std::string(e) + "i2";
    case VoxelType::kF32:
      return std::string(e) + "f4";
  }
  return "";
}

Bytes volume_for(VoxelType type, Index3 dims) {
  switch (type) {
    case VoxelType::kU8:
      return test::make_volume<uint8_t>(dims);
    case VoxelType::kU16:
      return test::make_volume<uint16_t>(dims);
    case VoxelType::kI16:
      return test::make_volume<int16_t>(dims);
    case VoxelType::kF32:
      return test::make_volume<float>(dims);
  }
  return {};
}

// Writes a Zarr v2 array of the host-order volume into `dir` by hand: .zarray and one file per
// chunk, each a full-size chunk (edges padded), in C or F order, compressed as the case says.
void write_zarr(const std::string& dir, const Bytes& volume, Index3 dims, const ZarrCase& c) {
  fs::create_directories(dir);
  const std::size_t esize = voxel_type_size(c.type);
  std::vector<int64_t> shape{dims.z, dims.y, dims.x}, chunks{c.chunk.z, c.chunk.y, c.chunk.x};
  if (c.five_d) {
    shape.insert(shape.begin(), {1, 1});
    chunks.insert(chunks.begin(), {1, 1});
  }
  std::string compressor = "null";
  if (c.codec == Codec::kZlib) compressor = R"({"id": "zlib", "level": 1})";
  if (c.codec == Codec::kGzip) compressor = R"({"id": "gzip", "level": 1})";
  if (c.codec == Codec::kBlosc) {
    compressor = R"({"id": "blosc", "cname": "lz4", "clevel": 5, "shuffle": 1, "blocksize": 0})";
  }
  auto list = [](const std::vector<int64_t>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + "]";
  };
  std::string zarray = fmt::format(
      R"({{"zarr_format": 2, "shape": {}, "chunks": {}, "dtype": "{}", "compressor": {},
          "fill_value": {}, "order": "{}", "filters": null)",
      list(shape), list(chunks), dtype_of(c.type, c.order), compressor, c.fill,
      c.fortran ? "F" : "C");
  if (c.separator == '/') zarray += R"(, "dimension_separator": "/")";
  test::write_file(dir + "/.zarray", zarray + "}\n");

  const Index3 grid{(dims.x + c.chunk.x - 1) / c.chunk.x, (dims.y + c.chunk.y - 1) / c.chunk.y,
                    (dims.z + c.chunk.z - 1) / c.chunk.z};
  for (int64_t gz = 0; gz < grid.z; ++gz) {
    for (int64_t gy = 0; gy < grid.y; ++gy) {
      for (int64_t gx = 0; gx < grid.x; ++gx) {
        const std::string sep(1, c.separator);
        std::string key = fmt::format("{}{}{}{}{}", gz, sep, gy, sep, gx);
        if (c.five_d) key = "0" + sep + "0" + sep + key;
        if (c.missing.count(key)) continue;
        Bytes chunk(static_cast<std::size_t>(c.chunk.product()) * esize, std::byte{0x5a});
        for (int64_t z = 0; z < c.chunk.z; ++z) {
          for (int64_t y = 0; y < c.chunk.y; ++y) {
            for (int64_t x = 0; x < c.chunk.x; ++x) {
              const int64_t vx = gx * c.chunk.x + x, vy = gy * c.chunk.y + y,
                            vz = gz * c.chunk.z + z;
              if (vx >= dims.x || vy >= dims.y || vz >= dims.z) continue;  // padding
              const int64_t at = c.fortran ? (x * c.chunk.y + y) * c.chunk.z + z
                                           : (z * c.chunk.y + y) * c.chunk.x + x;
              std::memcpy(chunk.data() + at * esize,
                          volume.data() + ((vz * dims.y + vy) * dims.x + vx) * esize, esize);
            }
          }
        }
        chunk = test::in_order(chunk, esize, c.order);
        if (c.codec == Codec::kZlib) chunk = test::zlib(chunk);
        if (c.codec == Codec::kGzip) chunk = test::gzip(chunk);
        if (c.codec == Codec::kBlosc) {
          Bytes out(chunk.size() + BLOSC_MAX_OVERHEAD);
          const int n = blosc_compress_ctx(5, BLOSC_SHUFFLE, esize, chunk.size(), chunk.data(),
                                           out.data(), out.size(), "lz4", 0, 1);
          ASSERT_GT(n, 0);
          out.resize(static_cast<std::size_t>(n));
          chunk = out;
        }
        const fs::path file = fs::path(dir) / key;
        fs::create_directories(file.parent_path());
        test::write_file(file.string(), chunk);
      }
    }
  }
}

class ZarrRoundTrip : public ::testing::TestWithParam<std::tuple<VoxelType, int>> {};

ZarrCase case_of(VoxelType type, int i) {
  ZarrCase c;
  c.type = type;
  switch (i) {
    case 0:
      break;  // raw, C, '.'
    case 1:
      c.codec = Codec::kZlib;
      c.fortran = true;
      break;  // zlib, F
    case 2:
      c.codec = Codec::kGzip;
      c.separator = '/';
      c.order = ByteOrder::kBig;
      break;
    case 3:
      c.codec = Codec::kBlosc;
      c.five_d = true;
      break;  // blosc, t c z y x
    case 4:
      c.codec = Codec::kBlosc;
      c.fortran = true;
      c.separator = '/';
      c.chunk = {64, 64, 64};
      break;  // one chunk larger than the volume
  }
  return c;
}

TEST_P(ZarrRoundTrip, EveryVoxelMatches) {
  const auto [type, i] = GetParam();
  const ZarrCase c = case_of(type, i);
  test::TempDir dir;
  const Bytes volume = volume_for(type, kDims);
  write_zarr(dir.file("a.zarr"), volume, kDims, c);
  const auto reader = open_volume(dir.file("a.zarr"));
  EXPECT_EQ(reader->info().format, "zarr");
  EXPECT_EQ(reader->info().dims, kDims);
  EXPECT_EQ(reader->info().type, type);
  test::expect_reads_match(*reader, volume);
}

INSTANTIATE_TEST_SUITE_P(TypesAndLayouts, ZarrRoundTrip,
                         ::testing::Combine(::testing::Values(VoxelType::kU8, VoxelType::kU16,
                                                              VoxelType::kI16, VoxelType::kF32),
                                            ::testing::Range(0, 5)));

TEST(ZarrReader, MissingChunksReadAsFillValue) {
  test::TempDir dir;
  ZarrCase c;
  c.codec = Codec::kZlib;
  c.missing = {"0.0.0", "2.1.4"};
  c.fill = "4242";
  Bytes volume = volume_for(VoxelType::kU16, kDims);
  write_zarr(dir.file("a"), volume, kDims, c);
  // The expected volume: fill value wherever a missing chunk lies.
  for (int64_t z = 0; z < kDims.z; ++z) {
    for (int64_t y = 0; y < kDims.y; ++y) {
      for (int64_t x = 0; x < kDims.x; ++x) {
        const std::string key =
            fmt::format("{}.{}.{}", z / c.chunk.z, y / c.chunk.y, x / c.chunk.x);
        if (!c.missing.count(key)) continue;
        const uint16_t fill = 4242;
        std::memcpy(volume.data() + ((z * kDims.y + y) * kDims.x + x) * 2, &fill, 2);
      }
    }
  }
  test::expect_reads_match(*open_volume(dir.file("a")), volume);
}

TEST(ZarrReader, NanFillValueForFloats) {
  test::TempDir dir;
  ZarrCase c;
  c.type = VoxelType::kF32;
  c.missing = {"1.0.0"};
  c.fill = R"("NaN")";
  const Bytes volume = volume_for(VoxelType::kF32, kDims);
  write_zarr(dir.file("a"), volume, kDims, c);
  const auto reader = open_volume(dir.file("a"));
  const Bytes box = test::read_box(*reader, {{0, 0, 5}, {1, 1, 6}});
  float v;
  std::memcpy(&v, box.data(), 4);
  EXPECT_TRUE(std::isnan(v));
  const Bytes other = test::read_box(*reader, {{0, 0, 0}, {1, 1, 1}});
  EXPECT_EQ(other, test::extract_box(volume, kDims, 4, {{0, 0, 0}, {1, 1, 1}}));
}

TEST(ZarrReader, OmeNgffMultiscalesUseLevelZeroAndItsScale) {
  test::TempDir dir;
  const std::string root = dir.file("image.ome.zarr");
  ZarrCase c;
  c.codec = Codec::kBlosc;
  c.five_d = true;
  const Bytes volume = volume_for(VoxelType::kU8, kDims);
  c.type = VoxelType::kU8;
  write_zarr(root + "/0", volume, kDims, c);
  // A coarser level that must not be used.
  const Index3 half{19, 15, 6};
  write_zarr(root + "/1", volume_for(VoxelType::kU8, half), half, c);
  test::write_file(root + "/.zgroup", std::string(R"({"zarr_format": 2})"));
  test::write_file(root + "/.zattrs", std::string(R"({"multiscales": [{
    "version": "0.4", "name": "test",
    "axes": [{"name": "t", "type": "time"}, {"name": "c", "type": "channel"},
             {"name": "z", "type": "space", "unit": "micrometer"},
             {"name": "y", "type": "space"}, {"name": "x", "type": "space"}],
    "datasets": [
      {"path": "0", "coordinateTransformations": [{"type": "scale", "scale": [1, 1, 2.5, 0.5, 0.25]}]},
      {"path": "1", "coordinateTransformations": [{"type": "scale", "scale": [1, 1, 5, 1, 0.5]}]}],
    "coordinateTransformations": [{"type": "scale", "scale": [1, 1, 2, 2, 2]}]}]})"));
  const auto reader = open_volume(root);
  EXPECT_EQ(reader->info().dims, kDims);
  EXPECT_EQ(reader->info().spacing, (std::array<double, 3>{0.5, 1.0, 5.0}));
  bool named = false;
  for (const auto& [k, v] : reader->info().details) named |= k == "ome-ngff";
  EXPECT_TRUE(named);
  test::expect_reads_match(*reader, volume);
}

TEST(ZarrReader, BoxReadsOnlyTheChunksItTouches) {
  test::TempDir dir;
  ZarrCase c;
  c.codec = Codec::kGzip;
  const Bytes volume = volume_for(VoxelType::kU16, kDims);
  write_zarr(dir.file("a"), volume, kDims, c);
  test::write_file(dir.file("a/2.1.4"), std::string("garbage, not gzip"));
  const auto reader = open_volume(dir.file("a"));
  const Box3 away{{0, 0, 0}, {16, 16, 10}};  // chunks x 0-1, y 0, z 0-1
  EXPECT_EQ(test::read_box(*reader, away), test::extract_box(volume, kDims, 2, away));
  SVX_EXPECT_THROW_WITH(test::read_box(*reader, {{kDims.x - 1, 20, 11}, kDims}), InputError,
                        "2.1.4", "corrupt or truncated gzip");
}

TEST(ZarrReader, TruncatedAndWrongSizeChunksAreNamed) {
  for (Codec codec : {Codec::kNone, Codec::kZlib, Codec::kBlosc}) {
    test::TempDir dir;
    ZarrCase c;
    c.codec = codec;
    write_zarr(dir.file("a"), volume_for(VoxelType::kU16, kDims), kDims, c);
    Bytes bytes = test::read_file(dir.file("a/0.1.0"));
    bytes.resize(bytes.size() / 2);
    test::write_file(dir.file("a/0.1.0"), bytes);
    const auto reader = open_volume(dir.file("a"));
    EXPECT_NO_THROW(test::read_box(*reader, {{0, 0, 0}, {1, 1, 1}}));
    SVX_EXPECT_THROW_WITH(test::read_box(*reader, {{0, 16, 0}, {1, 17, 1}}), InputError, "0.1.0");
  }
}

TEST(ZarrReader, UnsupportedMetadataIsAnInputError) {
  test::TempDir dir;
  ZarrCase c;
  c.type = VoxelType::kU8;
  write_zarr(dir.file("a"), volume_for(VoxelType::kU8, kDims), kDims, c);
  const std::string zarray = dir.file("a/.zarray");
  const std::string good = [&] {
    Bytes b = test::read_file(zarray);
    return std::string(reinterpret_cast<const char*>(b.data()), b.size());
  }();
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    test::write_file(zarray, s);
  };
  with("\"|u1\"", "\"<i8\"");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, ".zarray", "dtype '<i8'");
  with("\"compressor\": null", R"("compressor": {"id": "zstd"})");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "zstd", "not supported");
  with("\"filters\": null", R"("filters": [{"id": "delta"}])");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "filters");
  with("\"zarr_format\": 2", R"("zarr_format": 3)");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "zarr_format 3");
  with("\"shape\": [", "\"shape\": [2, ");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "one chunk length per dimension");
  // A key of another JSON type (fuzz/fuzz_zarr's first finding: nlohmann's type_error escaped
  // as an internal error).
  with("\"zarr_format\": 2", R"("zarr_format": [2])");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "not as the spec says",
                        "type must be number");
  with("\"order\": \"C\"", R"("order": 1)");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "not as the spec says");
  // A fill value the type cannot hold (fuzz/fuzz_zarr: -1 converted to uint8_t, undefined).
  with("\"fill_value\": 0", R"("fill_value": -1)");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "fill_value -1 is not a u8 value");
  with("\"fill_value\": 0", R"("fill_value": 2.5)");
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "fill_value 2.5 is not a u8 value");
  test::write_file(zarray, std::string("{ not json"));
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "invalid JSON");
  std::filesystem::remove(zarray);
  test::write_file(dir.file("a/.zattrs"), std::string("{}"));
  SVX_EXPECT_THROW_WITH(open_volume(dir.file("a")), InputError, "multiscales");
}

}  // namespace
}  // namespace svx
