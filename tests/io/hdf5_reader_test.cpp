#include "io/hdf5_reader.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <random>
#include <thread>

#include "core/error.h"
#include "io_test_util.h"

namespace svx {
namespace {

using test::Bytes;

constexpr Index3 kDims{11, 6, 8};

struct DatasetSpec {
  std::string path;        // inside the file, e.g. "/group/volume"
  hid_t file_type = -1;    // e.g. H5T_STD_U16BE
  hid_t memory_type = -1;  // the native type of `host_data`
  Bytes host_data;
  Index3 dims = kDims;
  bool chunked_deflate = false;
  std::array<hsize_t, 3> chunk{3, 4, 5};  // [z][y][x], when chunked
  std::string spacing_attribute;          // "", "spacing" or "element_size_um"
  std::array<double, 3> spacing_values{};
  int rank = 3;
};

DatasetSpec spec(std::string path, hid_t file_type, hid_t memory_type, Bytes data,
                 Index3 dims = kDims, bool chunked_deflate = false) {
  DatasetSpec d;
  d.path = std::move(path);
  d.file_type = file_type;
  d.memory_type = memory_type;
  d.host_data = std::move(data);
  d.dims = dims;
  d.chunked_deflate = chunked_deflate;
  return d;
}

DatasetSpec with_spacing(DatasetSpec d, std::string attribute, std::array<double, 3> values) {
  d.spacing_attribute = std::move(attribute);
  d.spacing_values = values;
  return d;
}

// Test-only writer using the C API directly, under the process-wide HDF5 lock.
void write_hdf5(const std::string& file, const std::vector<DatasetSpec>& datasets) {
  std::lock_guard lock(hdf5_mutex());
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  for (const DatasetSpec& d : datasets) {
    const std::array<hsize_t, 3> extent{static_cast<hsize_t>(d.dims.z),
                                        static_cast<hsize_t>(d.dims.y),
                                        static_cast<hsize_t>(d.dims.x)};
    const hid_t space = d.rank == 3 ? H5Screate_simple(3, extent.data(), nullptr)
                                    : H5Screate_simple(2, extent.data() + 1, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (d.chunked_deflate) {
      H5Pset_chunk(dcpl, 3, d.chunk.data());
      H5Pset_deflate(dcpl, 6);
    }
    const hid_t ds = H5Dcreate2(f, d.path.c_str(), d.file_type, space, lcpl, dcpl, H5P_DEFAULT);
    ASSERT_GE(ds, 0) << d.path;
    ASSERT_GE(H5Dwrite(ds, d.memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.host_data.data()), 0);
    if (!d.spacing_attribute.empty()) {
      const hsize_t three = 3;
      const hid_t aspace = H5Screate_simple(1, &three, nullptr);
      const hid_t attr = H5Acreate2(ds, d.spacing_attribute.c_str(), H5T_IEEE_F64LE, aspace,
                                    H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(attr, H5T_NATIVE_DOUBLE, d.spacing_values.data());
      H5Aclose(attr);
      H5Sclose(aspace);
    }
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
  }
  H5Pclose(lcpl);
  H5Fclose(f);
}

TEST(Hdf5Reader, ReadsEveryTypeLayoutAndByteOrder) {
  test::TempDir dir;
  const std::string file = dir.file("volumes.h5");
  const Bytes u8 = test::make_volume<uint8_t>(kDims);
  const Bytes u16 = test::make_volume<uint16_t>(kDims);
  const Bytes i16 = test::make_volume<int16_t>(kDims);
  const Bytes f32 = test::make_volume<float>(kDims);
  std::vector<DatasetSpec> specs;
  specs.push_back(spec("/u8", H5T_STD_U8LE, H5T_NATIVE_UINT8, u8));
  specs.push_back(spec("/deep/group/u16be", H5T_STD_U16BE, H5T_NATIVE_UINT16, u16));
  specs.push_back(spec("/i16", H5T_STD_I16LE, H5T_NATIVE_INT16, i16));
  specs.push_back(spec("/i16be_chunked", H5T_STD_I16BE, H5T_NATIVE_INT16, i16, kDims, true));
  specs.push_back(
      with_spacing(spec("/f32_chunked", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, f32, kDims, true),
                   "spacing", {0.5, 0.25, 4.0}));
  specs.push_back(with_spacing(spec("/u8_um", H5T_STD_U8LE, H5T_NATIVE_UINT8, u8),
                               "element_size_um", {4.0, 0.25, 0.5}));  // z, y, x
  write_hdf5(file, specs);

  struct Expect {
    std::string dataset;
    VoxelType type;
    ByteOrder order;
    bool compressed;
    const Bytes* data;
  };
  for (const Expect& e :
       std::vector<Expect>{{"/u8", VoxelType::kU8, ByteOrder::kLittle, false, &u8},
                           {"/deep/group/u16be", VoxelType::kU16, ByteOrder::kBig, false, &u16},
                           {"/i16", VoxelType::kI16, ByteOrder::kLittle, false, &i16},
                           {"/i16be_chunked", VoxelType::kI16, ByteOrder::kBig, true, &i16},
                           {"/f32_chunked", VoxelType::kF32, ByteOrder::kLittle, true, &f32},
                           {"/u8_um", VoxelType::kU8, ByteOrder::kLittle, false, &u8}}) {
    SCOPED_TRACE(e.dataset);
    const auto reader = open_volume(file + ":" + e.dataset);
    EXPECT_EQ(reader->info().format, "hdf5");
    EXPECT_EQ(reader->info().path, file);
    EXPECT_EQ(reader->info().dims, kDims);
    EXPECT_EQ(reader->info().type, e.type);
    EXPECT_EQ(reader->info().byte_order, e.order);
    EXPECT_EQ(reader->info().compressed, e.compressed);
    test::expect_reads_match(*reader, *e.data);
  }
  EXPECT_EQ(open_volume(file + ":/f32_chunked")->info().spacing,
            (std::array<double, 3>{0.5, 0.25, 4.0}));
  EXPECT_EQ(open_volume(file + ":/u8_um")->info().spacing, (std::array<double, 3>{0.5, 0.25, 4.0}));
  EXPECT_EQ(open_volume(file + ":/u8")->info().spacing, (std::array<double, 3>{1, 1, 1}));

  // The dataset may also come through the options.
  VolumeOpenOptions options;
  options.hdf5_dataset = "/i16";
  test::expect_reads_match(*open_volume(file, options), i16);
}

TEST(Hdf5Reader, ConcurrentReadsAreSerialisedSafely) {
  test::TempDir dir;
  const std::string file = dir.file("mt.hdf5");
  const Index3 dims{40, 30, 20};
  const Bytes f32 = test::make_volume<float>(dims);
  write_hdf5(file, {spec("/v", H5T_IEEE_F32BE, H5T_NATIVE_FLOAT, f32, dims, true)});
  const auto reader = open_volume(file + ":/v");
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      try {
        for (int z = t; z < 20; z += 4) {
          const Box3 box{{3, 2, z}, {37, 29, z + 1}};
          if (test::read_box(*reader, box) != test::extract_box(f32, dims, 4, box)) ++failures;
        }
      } catch (...) {
        ++failures;  // an exception escaping a thread would abort the whole test binary
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(failures.load(), 0);
}

TEST(Hdf5Reader, ErrorsNameTheFileAndDataset) {
  test::TempDir dir;
  const std::string file = dir.file("errors.h5");
  DatasetSpec flat =
      spec("/flat", H5T_STD_U8LE, H5T_NATIVE_UINT8, test::make_volume<uint8_t>(kDims));
  flat.rank = 2;
  write_hdf5(
      file,
      {spec("/grp/ok", H5T_STD_U8LE, H5T_NATIVE_UINT8, test::make_volume<uint8_t>(kDims)), flat,
       spec("/double", H5T_IEEE_F64LE, H5T_NATIVE_UINT8, test::make_volume<uint8_t>(kDims))});
  SVX_EXPECT_THROW_WITH(open_volume(file + ":/grp/missing"), InputError, file, "/grp/missing");
  SVX_EXPECT_THROW_WITH(open_volume(file + ":/nogroup/x"), InputError, file, "/nogroup");
  SVX_EXPECT_THROW_WITH(open_volume(file), InputError, file, "no dataset");
  SVX_EXPECT_THROW_WITH(open_volume(file + ":/grp"), InputError, file, "/grp");
  SVX_EXPECT_THROW_WITH(open_volume(file + ":/flat"), InputError, file, "/flat", "2 dimensions");
  SVX_EXPECT_THROW_WITH(open_volume(file + ":/double"), InputError, file, "float", "8 bytes");
  const std::string not_hdf5 = dir.file("fake.h5");
  test::write_file(not_hdf5, std::string("plain text"));
  SVX_EXPECT_THROW_WITH(open_volume(not_hdf5 + ":/x"), InputError, not_hdf5, "HDF5");

  const auto reader = open_volume(file + ":/grp/ok");
  Bytes dst(8);
  SVX_EXPECT_THROW_WITH(reader->read_box({{10, 0, 0}, {12, 2, 2}}, dst), InputError, file,
                        "outside");
}

// A damaged layout message claiming a chunk far larger than the dataset (fuzz/fuzz_hdf5's finding:
// libhdf5 1.10.8 then reads past its chunk buffer inside H5Dread) is refused at open, naming the
// shape. The file is a valid chunked dataset whose chunk dimensions are patched in place.
TEST(Hdf5Reader, ChunkLargerThanTheDatasetIsAnError) {
  test::TempDir dir;
  const std::string file = dir.file("chunk.h5");
  write_hdf5(file, {spec("/v", H5T_STD_U16LE, H5T_NATIVE_UINT16, test::make_volume<uint16_t>(kDims),
                         kDims, /*chunked_deflate=*/true)});
  ASSERT_NO_THROW(open_volume(file + ":/v"));
  // The layout message's chunk dimensions, 4 bytes each: z y x (the write's {3, 4, 5}), element
  // size 2.
  Bytes bytes = test::read_file(file);
  const uint32_t pattern[4] = {3, 4, 5, 2};
  std::size_t found = 0, at = 0;
  for (std::size_t i = 0; i + sizeof(pattern) <= bytes.size(); ++i) {
    if (std::memcmp(bytes.data() + i, pattern, sizeof(pattern)) == 0) {
      ++found;
      at = i;
    }
  }
  ASSERT_EQ(found, 1u) << "the layout message's chunk dimensions";
  const uint32_t huge = 16711681;  // the fuzzer's value
  std::memcpy(bytes.data() + at, &huge, sizeof(huge));
  test::write_file(file, bytes);
  SVX_EXPECT_THROW_WITH(open_volume(file + ":/v"), InputError, file, "chunk shape [16711681, 4, 5]",
                        "along z", "outside 1..8");
}

// Boxes over more chunks than libhdf5 should track in one read come in pieces that tile the box,
// each on whole chunk layers and within the bound.
TEST(Hdf5Reader, ChunkBoundedPiecesTileTheBox) {
  const Index3 chunk{5, 3, 2};
  for (const Box3& box : {Box3{{0, 0, 0}, {40, 30, 20}}, Box3{{3, 1, 1}, {38, 29, 19}},
                          Box3{{4, 2, 1}, {5, 3, 2}}, Box3{{0, 0, 0}, {1000, 1, 1}}}) {
    for (const uint64_t max_chunks : {1, 3, 7, 8, 64, 5000}) {
      SCOPED_TRACE(::testing::Message() << box.lo.x << "," << box.hi.x << " max " << max_chunks);
      const std::vector<Box3> pieces = chunk_bounded_pieces(box, chunk, max_chunks);
      uint64_t voxels = 0;
      for (const Box3& p : pieces) {
        ASSERT_FALSE(p.empty());
        for (int a = 0; a < 3; ++a) {
          EXPECT_GE(p.lo[a], box.lo[a]);
          EXPECT_LE(p.hi[a], box.hi[a]);
          // Inner piece borders lie on chunk borders.
          if (p.lo[a] != box.lo[a]) {
            EXPECT_EQ(p.lo[a] % chunk[a], 0);
          }
        }
        uint64_t touched = 1;
        for (int a = 0; a < 3; ++a)
          touched *= uint64_t((p.hi[a] - 1) / chunk[a] - p.lo[a] / chunk[a] + 1);
        EXPECT_LE(touched, std::max<uint64_t>(max_chunks, 1));
        voxels += uint64_t(p.volume());
        for (const Box3& q : pieces) {
          if (&q == &p) continue;
          bool apart = false;
          for (int a = 0; a < 3; ++a) apart = apart || p.hi[a] <= q.lo[a] || q.hi[a] <= p.lo[a];
          EXPECT_TRUE(apart) << "pieces overlap";
        }
      }
      EXPECT_EQ(voxels, uint64_t(box.volume()));  // disjoint and inside: they tile the box
    }
  }
  EXPECT_EQ(chunk_bounded_pieces(Box3{{0, 0, 0}, {10, 6, 4}}, chunk, 12).size(), 1u);
}

// A dataset of one-voxel chunks: every box, read in pieces, has the written voxels.
TEST(Hdf5Reader, ReadsBoxesOverManySmallChunks) {
  test::TempDir dir;
  const std::string file = dir.file("small_chunks.h5");
  const Index3 dims{64, 48, 4};  // 12 288 chunks
  const Bytes u8 = test::make_volume<uint8_t>(dims);
  DatasetSpec d = spec("/v", H5T_STD_U8LE, H5T_NATIVE_UINT8, u8, dims, /*chunked_deflate=*/true);
  d.chunk = {1, 1, 1};
  write_hdf5(file, {d});
  test::expect_reads_match(*open_volume(file + ":/v"), u8);
}

// ---- uncompressed chunked datasets: the direct path (chunk by chunk, only the bytes a box needs)

// One unfiltered chunked dataset written chunk by chunk with the C API, every `skip_every`-th
// chunk (in z, y, x order; 0: none) never written. `fill`: one element of a user-defined fill
// value in the memory type (empty: HDF5's default, 0).
struct ChunkedWrite {
  std::string path;
  hid_t file_type = -1, memory_type = -1;
  Index3 dims, chunk;  // x, y, z
  Bytes data;          // native voxels of dims
  Bytes fill;
  int skip_every = 0;
  bool written(const Index3& c) const {  // chunk grid position c
    const Index3 grid{(dims.x + chunk.x - 1) / chunk.x, (dims.y + chunk.y - 1) / chunk.y,
                      (dims.z + chunk.z - 1) / chunk.z};
    const int64_t index = (c.z * grid.y + c.y) * grid.x + c.x;
    return skip_every == 0 || index % skip_every != skip_every - 1;
  }
};

void write_chunked(const std::string& file, const std::vector<ChunkedWrite>& datasets) {
  std::lock_guard lock(hdf5_mutex());
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  for (const ChunkedWrite& d : datasets) {
    const std::array<hsize_t, 3> extent{hsize_t(d.dims.z), hsize_t(d.dims.y), hsize_t(d.dims.x)};
    const std::array<hsize_t, 3> chunk{hsize_t(d.chunk.z), hsize_t(d.chunk.y), hsize_t(d.chunk.x)};
    const hid_t space = H5Screate_simple(3, extent.data(), nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    ASSERT_GE(H5Pset_chunk(dcpl, 3, chunk.data()), 0);
    if (!d.fill.empty()) {
      ASSERT_GE(H5Pset_fill_value(dcpl, d.memory_type, d.fill.data()), 0);
    }
    const hid_t ds = H5Dcreate2(f, d.path.c_str(), d.file_type, space, lcpl, dcpl, H5P_DEFAULT);
    ASSERT_GE(ds, 0) << d.path;
    for (int64_t cz = 0; cz * d.chunk.z < d.dims.z; ++cz) {
      for (int64_t cy = 0; cy * d.chunk.y < d.dims.y; ++cy) {
        for (int64_t cx = 0; cx * d.chunk.x < d.dims.x; ++cx) {
          if (!d.written({cx, cy, cz})) continue;
          const std::array<hsize_t, 3> start{hsize_t(cz * d.chunk.z), hsize_t(cy * d.chunk.y),
                                             hsize_t(cx * d.chunk.x)};
          std::array<hsize_t, 3> count{};
          for (int a = 0; a < 3; ++a) count[a] = std::min(chunk[a], extent[a] - start[a]);
          const hid_t file_space = H5Scopy(space);
          const hid_t memory_space = H5Screate_simple(3, extent.data(), nullptr);
          H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr);
          H5Sselect_hyperslab(memory_space, H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr);
          ASSERT_GE(
              H5Dwrite(ds, d.memory_type, memory_space, file_space, H5P_DEFAULT, d.data.data()), 0);
          H5Sclose(memory_space);
          H5Sclose(file_space);
        }
      }
    }
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
  }
  H5Pclose(lcpl);
  H5Fclose(f);
}

// The whole dataset as libhdf5's H5Dread gives it (into zeros: H5Dread leaves the chunks never
// written untouched where the file defines no fill value).
Bytes h5dread_all(const std::string& file, const ChunkedWrite& d) {
  std::lock_guard lock(hdf5_mutex());
  Bytes out(d.data.size(), std::byte{0});
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t ds = H5Dopen2(f, d.path.c_str(), H5P_DEFAULT);
  EXPECT_GE(H5Dread(ds, d.memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), 0);
  H5Dclose(ds);
  H5Fclose(f);
  return out;
}

// Voxels of the written chunks, the fill value (or 0) in the others.
Bytes expected_voxels(const ChunkedWrite& d, std::size_t esize) {
  Bytes out = d.data;
  std::size_t i = 0;
  for (int64_t z = 0; z < d.dims.z; ++z)
    for (int64_t y = 0; y < d.dims.y; ++y)
      for (int64_t x = 0; x < d.dims.x; ++x, ++i) {
        if (d.written({x / d.chunk.x, y / d.chunk.y, z / d.chunk.z})) continue;
        for (std::size_t b = 0; b < esize; ++b)
          out[i * esize + b] = d.fill.empty() ? std::byte{0} : d.fill[b];
      }
  return out;
}

template <typename T>
Bytes one_value(T v) {
  Bytes b(sizeof(T));
  std::memcpy(b.data(), &v, sizeof(T));
  return b;
}

// Random boxes of uncompressed chunked datasets — chunks of 1³, 7×5×3 (partial edge chunks),
// 16³ and 64×64×8; u8, u16 and i16 of both byte orders, f32 big-endian; some chunks never
// written, with the default and with non-zero fill values — read through the direct path give
// exactly what H5Dread gives, and the voxels written.
TEST(Hdf5Reader, DirectChunkReadsMatchH5Dread) {
  test::TempDir dir;
  const std::string file = dir.file("direct.h5");
  struct Shape {
    Index3 chunk, dims;
    int skip_every;
  };
  const std::vector<Shape> shapes{{{1, 1, 1}, {9, 7, 5}, 0},
                                  {{7, 5, 3}, {37, 29, 23}, 7},
                                  {{16, 16, 16}, {37, 29, 23}, 5},
                                  {{64, 64, 8}, {70, 66, 20}, 4}};
  struct Type {
    const char* name;
    hid_t file_type, memory_type;
    std::size_t esize;
    Bytes (*make)(Index3);
    Bytes fill;  // non-zero fill value; the other half of the datasets use the default
  };
  const std::vector<Type> types{{"u8", H5T_STD_U8LE, H5T_NATIVE_UINT8, 1,
                                 test::make_volume<uint8_t>, one_value<uint8_t>(0xA7)},
                                {"u16le", H5T_STD_U16LE, H5T_NATIVE_UINT16, 2,
                                 test::make_volume<uint16_t>, one_value<uint16_t>(0xBEEF)},
                                {"u16be", H5T_STD_U16BE, H5T_NATIVE_UINT16, 2,
                                 test::make_volume<uint16_t>, one_value<uint16_t>(0x1234)},
                                {"i16le", H5T_STD_I16LE, H5T_NATIVE_INT16, 2,
                                 test::make_volume<int16_t>, one_value<int16_t>(-1234)},
                                {"i16be", H5T_STD_I16BE, H5T_NATIVE_INT16, 2,
                                 test::make_volume<int16_t>, one_value<int16_t>(-2)},
                                {"f32be", H5T_IEEE_F32BE, H5T_NATIVE_FLOAT, 4,
                                 test::make_volume<float>, one_value<float>(-0.75f)}};
  std::vector<ChunkedWrite> datasets;
  for (std::size_t s = 0; s < shapes.size(); ++s) {
    for (std::size_t t = 0; t < types.size(); ++t) {
      ChunkedWrite d;
      d.path = fmt::format("/c{}/{}", s, types[t].name);
      d.file_type = types[t].file_type;
      d.memory_type = types[t].memory_type;
      d.dims = shapes[s].dims;
      d.chunk = shapes[s].chunk;
      d.data = types[t].make(d.dims);
      d.skip_every = shapes[s].skip_every;
      if ((s + t) % 2 == 1) d.fill = types[t].fill;
      datasets.push_back(std::move(d));
    }
  }
  write_chunked(file, datasets);

  std::mt19937 rng(2026);
  auto pick = [&](int64_t lo, int64_t hi) {
    return std::uniform_int_distribution<int64_t>(lo, hi)(rng);
  };
  for (std::size_t i = 0; i < datasets.size(); ++i) {
    const ChunkedWrite& d = datasets[i];
    const std::size_t esize = types[i % types.size()].esize;
    SCOPED_TRACE(d.path + (d.fill.empty() ? " (default fill)" : " (fill value)"));
    const Bytes library = h5dread_all(file, d);
    ASSERT_EQ(library, expected_voxels(d, esize)) << "the test's own expectation";
    const auto reader = open_hdf5_volume(file, d.path);
    ASSERT_EQ(reader->info().dims, d.dims);
    EXPECT_EQ(reader->info().compressed, false);
    EXPECT_EQ(reader->info().details, (std::vector<std::pair<std::string, std::string>>{
                                          {"chunk reads", "direct (the bytes each box needs)"}}));
    std::vector<Box3> boxes{Box3{{0, 0, 0}, d.dims}};
    for (int b = 0; b < 60; ++b) {
      Box3 box;
      for (int a = 0; a < 3; ++a) {
        box.lo[a] = pick(0, d.dims[a] - 1);
        box.hi[a] = b % 3 == 0 ? box.lo[a] + 1 : pick(box.lo[a] + 1, d.dims[a]);
      }
      boxes.push_back(box);
    }
    for (const Box3& box : boxes) {
      // A buffer of garbage: every byte of the box must be written, fill values included.
      Bytes got(std::size_t(box.volume()) * esize, std::byte{0xCD});
      reader->read_box(box, got);
      ASSERT_EQ(got, test::extract_box(library, d.dims, esize, box))
          << "box [" << box.lo.x << ", " << box.hi.x << ") x [" << box.lo.y << ", " << box.hi.y
          << ") x [" << box.lo.z << ", " << box.hi.z << ")";
    }
  }
  // The same through svx-read-worker, and through H5Dread where the direct path is turned off.
  test::expect_reads_match(*open_volume(file + ":/c1/u16be"), expected_voxels(datasets[6 + 2], 2));
  {
    ::setenv("SVX_HDF5_DIRECT", "0", 1);
    const auto library_reader = open_hdf5_volume(file, "/c2/i16be");
    ::unsetenv("SVX_HDF5_DIRECT");
    EXPECT_EQ(library_reader->info().details, (std::vector<std::pair<std::string, std::string>>{
                                                  {"chunk reads", "libhdf5 (whole chunks)"}}));
    test::expect_reads_match(*library_reader, expected_voxels(datasets[12 + 4], 2));
  }
}

// A chunk index pointing past the end of the file (a valid file whose index entry is patched in
// place) is an error naming the file and the chunk, not a read of whatever lies there.
TEST(Hdf5Reader, ChunkPastTheEndOfTheFileIsAnError) {
  test::TempDir dir;
  const std::string file = dir.file("past_end.h5");
  ChunkedWrite d;
  d.path = "/v";
  d.file_type = H5T_STD_U16LE;
  d.memory_type = H5T_NATIVE_UINT16;
  d.dims = kDims;
  d.chunk = {5, 4, 3};
  d.data = test::make_volume<uint16_t>(kDims);
  write_chunked(file, {d});
  test::expect_reads_match(*open_volume(file + ":/v"), d.data);

  // A chunk whose address occurs exactly once in the file: that is its index entry.
  Bytes bytes = test::read_file(file);
  std::optional<std::size_t> entry;
  Index3 origin;
  {
    std::lock_guard lock(hdf5_mutex());
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(f, "/v", H5P_DEFAULT);
    for (int64_t z = 0; z < kDims.z && !entry; z += 3) {
      for (int64_t y = 0; y < kDims.y && !entry; y += 4) {
        for (int64_t x = 0; x < kDims.x && !entry; x += 5) {
          const std::array<hsize_t, 3> offset{hsize_t(z), hsize_t(y), hsize_t(x)};
          unsigned mask = 0;
          haddr_t address = 0;
          hsize_t size = 0;
          ASSERT_GE(H5Dget_chunk_info_by_coord(ds, offset.data(), &mask, &address, &size), 0);
          const uint64_t le = address;  // the file's addresses are little-endian
          std::size_t found = 0, at = 0;
          for (std::size_t i = 0; i + 8 <= bytes.size(); ++i) {
            if (std::memcmp(bytes.data() + i, &le, 8) == 0) {
              ++found;
              at = i;
            }
          }
          if (found == 1) {
            entry = at;
            origin = {x, y, z};
          }
        }
      }
    }
    H5Dclose(ds);
    H5Fclose(f);
  }
  ASSERT_TRUE(entry.has_value()) << "no chunk address occurs once in the file";
  const uint64_t past_end = bytes.size() + 4096;
  std::memcpy(bytes.data() + *entry, &past_end, 8);
  test::write_file(file, bytes);

  const Box3 box{origin, {origin.x + 1, origin.y + 1, origin.z + 1}};
  Bytes dst(2);
  const std::string chunk = fmt::format("chunk at ({}, {}, {})", origin.x, origin.y, origin.z);
  SVX_EXPECT_THROW_WITH(open_hdf5_volume(file, "/v")->read_box(box, dst), InputError, file, "/v",
                        chunk);
  SVX_EXPECT_THROW_WITH(open_volume(file + ":/v")->read_box(box, dst), InputError, file, chunk);
}

TEST(Hdf5Reader, SplitsSpecsAtTheExtension) {
  EXPECT_EQ(split_hdf5_spec("a/b.h5:/x/y"),
            (std::pair<std::string, std::string>{"a/b.h5", "/x/y"}));
  EXPECT_EQ(split_hdf5_spec("c:/d.hdf5:/v"),
            (std::pair<std::string, std::string>{"c:/d.hdf5", "/v"}));
  EXPECT_EQ(split_hdf5_spec("plain.h5"), (std::pair<std::string, std::string>{"plain.h5", ""}));
}

}  // namespace
}  // namespace svx
