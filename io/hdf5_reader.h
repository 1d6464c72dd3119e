#pragma once
// 3-D HDF5 datasets ("file.h5:/group/dataset", or the path in VolumeOpenOptions::hdf5_dataset),
// read with the HDF5 C API. The dataset is in C order, HDF5 dims [z][y][x], so x is fastest
// as everywhere in svx. Supported element types: 8-bit unsigned, 16-bit signed/unsigned
// integers, 32-bit floats, in either byte order (HDF5 converts to H5T_NATIVE_* on read). Any
// layout works (contiguous, chunked, deflate-compressed). An uncompressed chunked dataset is
// read chunk by chunk without H5Dread: libhdf5 locates each chunk the box touches and svx reads
// only the byte runs of it the box needs (io/chunk_runs.h), so a box costs its own bytes, not
// its chunks' (up to 5× more for a unit's box: docs/SCALING.md); chunks never written give the
// fill value. Everything else (compressed chunks, contiguous and compact data, unusual types or
// file drivers, SVX_HDF5_DIRECT=0) selects exactly the box as a hyperslab and lets HDF5 fetch
// the chunks it touches, in pieces of at most a few thousand chunks (chunk_bounded_pieces:
// libhdf5's memory per read grows with the chunks it touches).
//
// Spacing, if the dataset carries one of these attributes (3 numbers each):
//   "spacing"          in x, y, z order (svx's own convention);
//   "element_size_um"  in dataset axis order z, y, x (the Vigra/ilastik convention), reversed.
// Otherwise spacing is 1, 1, 1.
//
// The serial HDF5 library is not thread-safe, so every HDF5 call in svx goes through
// hdf5_mutex(). HDF5's automatic error printing is turned off; failures become InputError
// naming the file and dataset.

#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "io/volume_reader.h"

namespace svx {

// The one lock around all HDF5 calls of the process (readers, test writers, tools).
std::recursive_mutex& hdf5_mutex();

// Splits "file.h5:/path" at the ':' that follows a .h5/.hdf5 extension; {spec, ""} otherwise.
std::pair<std::string, std::string> split_hdf5_spec(const std::string& spec);

// `box` cut into boxes, in order, that each touch at most `max_chunks` chunks of shape `chunk`
// (x, y, z; each ≥ 1): runs of whole chunk layers along z, a layer that alone touches more split
// along y, then x. One box when it touches few enough.
std::vector<Box3> chunk_bounded_pieces(const Box3& box, const Index3& chunk, uint64_t max_chunks);

std::unique_ptr<VolumeReader> open_hdf5_volume(const std::string& file, const std::string& dataset);

}  // namespace svx
