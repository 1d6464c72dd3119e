// Writes any volume svx reads (raw, NRRD, NIfTI, MetaImage, TIFF, Zarr, DICOM, synth:…) as one
// chunked HDF5 dataset, for the benchmarks that need an HDF5 input of a chosen layout (the bytes
// read per rank of docs/SCALING.md). Unsigned 8/16-bit and signed 16-bit voxels, chunks of C³
// (clipped to the volume), optionally deflate-compressed.
//
//   svx_hdf5_write INPUT OUT.h5 [--dataset /volume] [--chunk 64] [--deflate 0..9]
#include <hdf5.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/build_input.h"

namespace {

// The dataset's file type and the matching native type of the voxels in memory.
struct Types {
  hid_t file, memory;
};
Types types_of(svx::VoxelType t) {
  switch (t) {
    case svx::VoxelType::kU8:
      return {H5T_STD_U8LE, H5T_NATIVE_UINT8};
    case svx::VoxelType::kU16:
      return {H5T_STD_U16LE, H5T_NATIVE_UINT16};
    case svx::VoxelType::kI16:
      return {H5T_STD_I16LE, H5T_NATIVE_INT16};
    default:
      throw std::runtime_error("svx_hdf5_write: only u8, u16 and i16 voxels");
  }
}

void check(herr_t rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string("svx_hdf5_write: ") + what + " failed");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"write a volume as a chunked HDF5 dataset (benchmark inputs)"};
  std::string input, output, dataset = "/volume";
  int chunk = 64, deflate = 0;
  app.add_option("input", input, "any volume svx reads")->required();
  app.add_option("output", output, "the HDF5 file to write")->required();
  app.add_option("--dataset", dataset, "dataset path");
  app.add_option("--chunk", chunk, "chunk edge (voxels)")->check(CLI::Range(1, 1024));
  app.add_option("--deflate", deflate, "deflate level (0: none)")->check(CLI::Range(0, 9));
  CLI11_PARSE(app, argc, argv);
  try {
    const auto reader = svx::open_build_input(input);
    const svx::VolumeInfo& info = reader->info();
    const svx::Index3 d = info.dims;
    const std::size_t esize = svx::voxel_type_size(info.type);
    const Types types = types_of(info.type);
    // HDF5 order is slowest first: (z, y, x).
    const hsize_t dims[3] = {hsize_t(d.z), hsize_t(d.y), hsize_t(d.x)};
    const hsize_t c[3] = {std::min<hsize_t>(hsize_t(chunk), dims[0]),
                          std::min<hsize_t>(hsize_t(chunk), dims[1]),
                          std::min<hsize_t>(hsize_t(chunk), dims[2])};
    const hid_t f = H5Fcreate(output.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (f < 0) throw std::runtime_error("svx_hdf5_write: cannot create " + output);
    const hid_t space = H5Screate_simple(3, dims, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    check(H5Pset_chunk(dcpl, 3, c), "H5Pset_chunk");
    if (deflate > 0) check(H5Pset_deflate(dcpl, unsigned(deflate)), "H5Pset_deflate");
    const hid_t ds =
        H5Dcreate2(f, dataset.c_str(), types.file, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (ds < 0) throw std::runtime_error("svx_hdf5_write: cannot create dataset " + dataset);
    // One slab of chunk layers at a time: memory is edge² × chunk voxels.
    std::vector<std::byte> slab;
    for (int64_t z0 = 0; z0 < d.z; z0 += int64_t(c[0])) {
      const int64_t z1 = std::min<int64_t>(d.z, z0 + int64_t(c[0]));
      const svx::Box3 box{{0, 0, z0}, {d.x, d.y, z1}};
      slab.resize(std::size_t(box.volume()) * esize);
      reader->read_box(box, slab);
      const hsize_t start[3] = {hsize_t(z0), 0, 0}, count[3] = {hsize_t(z1 - z0), dims[1], dims[2]};
      const hid_t file_space = H5Dget_space(ds);
      check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr),
            "H5Sselect_hyperslab");
      const hid_t mem_space = H5Screate_simple(3, count, nullptr);
      check(H5Dwrite(ds, types.memory, mem_space, file_space, H5P_DEFAULT, slab.data()),
            "H5Dwrite");
      H5Sclose(mem_space);
      H5Sclose(file_space);
    }
    H5Dclose(ds);
    H5Pclose(dcpl);
    H5Sclose(space);
    check(H5Fclose(f), "H5Fclose");
    std::printf("%s: %s, %lldx%lldx%lld, chunks %llux%llux%llu%s\n", output.c_str(),
                dataset.c_str(), (long long)d.x, (long long)d.y, (long long)d.z,
                (unsigned long long)c[2], (unsigned long long)c[1], (unsigned long long)c[0],
                deflate > 0 ? ", deflate" : "");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
