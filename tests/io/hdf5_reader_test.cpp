#include "io/hdf5_reader.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <array>
#include <atomic>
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
  std::string spacing_attribute;  // "", "spacing" or "element_size_um"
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
      const std::array<hsize_t, 3> chunk{3, 4, 5};
      H5Pset_chunk(dcpl, 3, chunk.data());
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

TEST(Hdf5Reader, SplitsSpecsAtTheExtension) {
  EXPECT_EQ(split_hdf5_spec("a/b.h5:/x/y"),
            (std::pair<std::string, std::string>{"a/b.h5", "/x/y"}));
  EXPECT_EQ(split_hdf5_spec("c:/d.hdf5:/v"),
            (std::pair<std::string, std::string>{"c:/d.hdf5", "/v"}));
  EXPECT_EQ(split_hdf5_spec("plain.h5"), (std::pair<std::string, std::string>{"plain.h5", ""}));
}

}  // namespace
}  // namespace svx
