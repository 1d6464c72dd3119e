#include "io/hdf5_reader.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "io/dense_volume_reader.h"
#include "io/volume_limits.h"

namespace svx {
namespace {

// Owns one HDF5 identifier; closes it (under the lock, which the owner holds) when done.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      closer_ = o.closer_;
    }
    return *this;
  }
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = H5I_INVALID_HID;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

void silence_hdf5_errors() {
  // Once per process: errors are reported through exceptions, not printed by the library.
  static const bool silenced = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)silenced;
}

hid_t native_type(VoxelType type) {
  switch (type) {
    case VoxelType::kU8:
      return H5T_NATIVE_UINT8;
    case VoxelType::kU16:
      return H5T_NATIVE_UINT16;
    case VoxelType::kI16:
      return H5T_NATIVE_INT16;
    case VoxelType::kF32:
      return H5T_NATIVE_FLOAT;
  }
  return H5T_NATIVE_UINT8;
}

// libhdf5 keeps a record per chunk a read's selection touches (1.10.8: hundreds of bytes each, so
// a box over millions of small chunks costs gigabytes: found by fuzz/fuzz_hdf5, 1.5 GB in 3.1 M
// allocations for a 4.8 KB file). Boxes are read in pieces of at most this many chunks.
constexpr uint64_t kMaxChunksPerRead = 4096;

}  // namespace

std::vector<Box3> chunk_bounded_pieces(const Box3& box, const Index3& chunk, uint64_t max_chunks) {
  std::vector<Box3> pieces;
  if (box.empty()) return pieces;
  auto touched = [&](const Box3& b, int a) {
    return uint64_t((b.hi[a] - 1) / chunk[a] - b.lo[a] / chunk[a] + 1);
  };
  // Splits b along `axis` (2 = z, the outermost) into runs of whole chunk layers; a layer that
  // alone touches too many chunks is split along the next axis in.
  auto split = [&](auto& self, const Box3& b, int axis) -> void {
    uint64_t layer = 1;  // chunks one chunk layer of b along `axis` touches
    for (int a = 0; a < axis; ++a) layer *= touched(b, a);
    const uint64_t layers = touched(b, axis);
    if (layer <= max_chunks / layers) {
      pieces.push_back(b);
      return;
    }
    const int64_t group = int64_t(std::max<uint64_t>(1, max_chunks / layer));
    for (int64_t lo = b.lo[axis]; lo < b.hi[axis];) {
      Box3 piece = b;
      piece.lo[axis] = lo;
      piece.hi[axis] = std::min(b.hi[axis], (lo / chunk[axis] + group) * chunk[axis]);
      lo = piece.hi[axis];
      if (layer > max_chunks) {
        self(self, piece, axis - 1);
      } else {
        pieces.push_back(piece);
      }
    }
  };
  split(split, box, 2);
  return pieces;
}

namespace {

class Hdf5Reader final : public VolumeReader {
 public:
  Hdf5Reader(const std::string& file, const std::string& dataset) : dataset_path_(dataset) {
    std::lock_guard lock(hdf5_mutex());
    silence_hdf5_errors();
    try {
      open(file, dataset);
    } catch (...) {
      // Close while still holding the lock (members would otherwise close after it is released).
      dataset_.reset();
      file_.reset();
      throw;
    }
  }

  ~Hdf5Reader() override {
    std::lock_guard lock(hdf5_mutex());
    dataset_.reset();
    file_.reset();
  }

  void read_box(const Box3& box, std::span<std::byte> dst) const override {
    check_box(info_, box, dst.size());
    if (box.empty()) return;
    std::lock_guard lock(hdf5_mutex());
    auto zyx = [](const Index3& i) {
      return std::array<hsize_t, 3>{static_cast<hsize_t>(i.z), static_cast<hsize_t>(i.y),
                                    static_cast<hsize_t>(i.x)};
    };
    const std::array<hsize_t, 3> box_count = zyx(box.size());
    Handle file_space(H5Dget_space(dataset_.get()), H5Sclose);
    Handle memory_space(H5Screate_simple(3, box_count.data(), nullptr), H5Sclose);
    const std::vector<Box3> pieces =
        chunk_.x > 0 ? chunk_bounded_pieces(box, chunk_, kMaxChunksPerRead) : std::vector{box};
    for (const Box3& piece : pieces) {
      const std::array<hsize_t, 3> start = zyx(piece.lo);
      const std::array<hsize_t, 3> at = zyx(piece.lo - box.lo);
      const std::array<hsize_t, 3> count = zyx(piece.size());
      if (!file_space.valid() || !memory_space.valid() ||
          H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                              nullptr) < 0 ||
          H5Sselect_hyperslab(memory_space.get(), H5S_SELECT_SET, at.data(), nullptr, count.data(),
                              nullptr) < 0 ||
          H5Dread(dataset_.get(), native_type(info_.type), memory_space.get(), file_space.get(),
                  H5P_DEFAULT, dst.data()) < 0) {
        throw InputError(describe(
            fmt::format("{}:{}", info_.path, dataset_path_),
            fmt::format("HDF5 failed to read the box [{}, {}) x [{}, {}) x [{}, {}) (corrupt or "
                        "truncated file?)",
                        piece.lo.x, piece.hi.x, piece.lo.y, piece.hi.y, piece.lo.z, piece.hi.z)));
      }
    }
  }

 private:
  void open(const std::string& file, const std::string& dataset) {
    info_.path = file;
    info_.format = "hdf5";
    const std::string where = fmt::format("{}:{}", file, dataset);
    if (H5Fis_hdf5(file.c_str()) <= 0) {
      throw InputError(describe(file, "is not an HDF5 file (or cannot be opened)"));
    }
    file_ = Handle(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file_.valid()) throw InputError(describe(file, "HDF5 cannot open the file"));
    if (dataset.empty()) {
      throw InputError(describe(file, "no dataset given: name it as file.h5:/path/to/dataset"));
    }
    // H5Lexists checks one link at a time, so walk the path: a missing group gives a clear
    // message instead of an HDF5 stack.
    std::size_t pos = 0;
    while (pos != std::string::npos) {
      pos = dataset.find('/', pos + 1);
      const std::string prefix = dataset.substr(0, pos);
      if (prefix.empty() || prefix == "/") continue;
      if (H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) {
        throw InputError(describe(file, fmt::format("no dataset '{}' in the file ('{}' does not "
                                                    "exist)",
                                                    dataset, prefix)));
      }
    }
    dataset_ = Handle(H5Dopen2(file_.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
    if (!dataset_.valid()) {
      throw InputError(describe(where, "cannot open as a dataset (is it a group?)"));
    }
    Handle space(H5Dget_space(dataset_.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank != 3) {
      throw InputError(describe(where, fmt::format("dataset has {} dimensions, expected 3 "
                                                   "([z][y][x])",
                                                   rank)));
    }
    std::array<hsize_t, 3> extent{};
    H5Sget_simple_extent_dims(space.get(), extent.data(), nullptr);
    info_.dims = {static_cast<int64_t>(extent[2]), static_cast<int64_t>(extent[1]),
                  static_cast<int64_t>(extent[0])};

    Handle type(H5Dget_type(dataset_.get()), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type.get());
    const std::size_t size = H5Tget_size(type.get());
    if (cls == H5T_INTEGER && size == 1 && H5Tget_sign(type.get()) == H5T_SGN_NONE) {
      info_.type = VoxelType::kU8;
    } else if (cls == H5T_INTEGER && size == 2) {
      info_.type = H5Tget_sign(type.get()) == H5T_SGN_NONE ? VoxelType::kU16 : VoxelType::kI16;
    } else if (cls == H5T_FLOAT && size == 4) {
      info_.type = VoxelType::kF32;
    } else {
      const char* kind =
          cls == H5T_INTEGER
              ? (H5Tget_sign(type.get()) == H5T_SGN_NONE ? "unsigned integer" : "signed integer")
          : cls == H5T_FLOAT ? "float"
                             : "non-numeric";
      throw InputError(describe(where, fmt::format("element type {} of {} bytes is not supported "
                                                   "(supported: uint8, uint16, int16, float32)",
                                                   kind, size)));
    }
    info_.byte_order =
        H5Tget_order(type.get()) == H5T_ORDER_BE ? ByteOrder::kBig : ByteOrder::kLittle;
    Handle plist(H5Dget_create_plist(dataset_.get()), H5Pclose);
    info_.compressed = plist.valid() && H5Pget_nfilters(plist.get()) > 0;
    const uint64_t data_bytes = checked_volume_bytes(where, info_.dims, info_.type);
    check_storage(where, plist, data_bytes);
    read_spacing(where);
  }

  // What the file really holds for the dataset: contiguous data must all be stored inside the
  // file; chunked data must have storage allocated, and no more voxels than its stored bytes
  // can expand to (a ratio only a filter can reach).
  void check_storage(const std::string& where, const Handle& plist, uint64_t data_bytes) {
    const H5D_layout_t layout = plist.valid() ? H5Pget_layout(plist.get()) : H5D_LAYOUT_ERROR;
    const uint64_t stored = H5Dget_storage_size(dataset_.get());
    hsize_t file_size = 0;
    if (H5Fget_filesize(file_.get(), &file_size) < 0) file_size = 0;
    if (layout == H5D_CONTIGUOUS) {
      const haddr_t address = H5Dget_offset(dataset_.get());
      if (address == HADDR_UNDEF || stored < data_bytes) {
        throw InputError(describe(
            where, fmt::format("the contiguous dataset stores {} bytes, expected {}: no data were "
                               "written (or the file is damaged)",
                               stored, data_bytes)));
      }
      check_bytes_available(where, address, data_bytes, file_size, "the file has");
    } else if (layout == H5D_COMPACT) {
      // The data live in the object header; libhdf5 reads past a short one (found by
      // fuzz/fuzz_hdf5: a heap overflow in H5Dread), so the size is checked here.
      if (stored < data_bytes) {
        throw InputError(describe(
            where,
            fmt::format("the compact dataset stores {} bytes, expected {}", stored, data_bytes)));
      }
    } else if (layout == H5D_CHUNKED) {
      check_chunk_shape(where, plist);
      if (stored == 0) {
        throw InputError(describe(where, "the chunked dataset stores no data (no chunk written)"));
      }
      if (stored > file_size) {
        throw InputError(
            describe(where, fmt::format("the dataset claims {} stored bytes in a file of {} bytes",
                                        stored, file_size)));
      }
      if (!info_.compressed && stored < data_bytes) {
        throw InputError(describe(
            where, fmt::format("the unfiltered chunked dataset stores {} bytes, expected at least "
                               "{}: chunks are missing",
                               stored, data_bytes)));
      }
    }
  }

  // A chunk no larger than the dataset along a fixed-size axis (libhdf5 refuses to create any
  // other; 1.10.8 reads past its chunk buffer on one a damaged file claims: found by
  // fuzz/fuzz_hdf5, a heap overflow in H5Dread) and under HDF5's 4 GiB limit per chunk.
  void check_chunk_shape(const std::string& where, const Handle& plist) {
    std::array<hsize_t, 3> chunk{};
    std::array<hsize_t, 3> max_extent{};
    Handle space(H5Dget_space(dataset_.get()), H5Sclose);
    if (H5Pget_chunk(plist.get(), 3, chunk.data()) != 3 ||
        H5Sget_simple_extent_dims(space.get(), nullptr, max_extent.data()) != 3) {
      throw InputError(describe(where, "the chunked dataset's chunk shape cannot be read"));
    }
    constexpr const char* kAxis[3] = {"z", "y", "x"};
    uint64_t chunk_bytes = voxel_type_size(info_.type);
    for (int a = 0; a < 3; ++a) {
      const bool fixed = max_extent[a] != H5S_UNLIMITED;
      if (chunk[a] == 0 || (fixed && chunk[a] > std::max<hsize_t>(max_extent[a], 1))) {
        throw InputError(describe(
            where, fmt::format("the chunk shape [{}, {}, {}] ([z][y][x]) is {} voxels along {}, "
                               "outside 1..{} (the dataset's extent there)",
                               chunk[0], chunk[1], chunk[2], chunk[a], kAxis[a],
                               std::max<hsize_t>(max_extent[a], 1))));
      }
      chunk_bytes *= chunk[a];
      if (chunk_bytes >= (uint64_t{1} << 32)) {
        throw InputError(describe(
            where, fmt::format("the chunk shape [{}, {}, {}] ([z][y][x]) needs 4 GiB or more per "
                               "chunk (HDF5 allows less)",
                               chunk[0], chunk[1], chunk[2])));
      }
    }
    chunk_ = {int64_t(chunk[2]), int64_t(chunk[1]), int64_t(chunk[0])};
  }

  void read_spacing(const std::string& where) {
    for (const char* name : {"spacing", "element_size_um"}) {
      if (H5Aexists(dataset_.get(), name) <= 0) continue;
      Handle attr(H5Aopen(dataset_.get(), name, H5P_DEFAULT), H5Aclose);
      Handle space(H5Aget_space(attr.get()), H5Sclose);
      if (H5Sget_simple_extent_npoints(space.get()) != 3) {
        throw InputError(describe(where, fmt::format("attribute '{}' must hold 3 numbers", name)));
      }
      std::array<double, 3> v{};
      if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, v.data()) < 0) {
        throw InputError(describe(where, fmt::format("attribute '{}' is not numeric", name)));
      }
      if (std::string_view(name) == "element_size_um") std::swap(v[0], v[2]);  // z,y,x -> x,y,z
      info_.spacing =
          checked_spacing(where, fmt::format("attribute '{}'", name), v, info_.warnings);
      return;
    }
  }

  std::string dataset_path_;
  Index3 chunk_;  // the chunk shape (x, y, z) of a chunked dataset; 0 otherwise
  Handle file_;
  Handle dataset_;
};

}  // namespace

std::recursive_mutex& hdf5_mutex() {
  static std::recursive_mutex mutex;
  return mutex;
}

std::pair<std::string, std::string> split_hdf5_spec(const std::string& spec) {
  for (const char* ext : {".h5:", ".hdf5:", ".H5:", ".HDF5:"}) {
    const std::size_t at = spec.rfind(ext);
    if (at != std::string::npos) {
      const std::size_t colon = at + std::string_view(ext).size() - 1;
      return {spec.substr(0, colon), spec.substr(colon + 1)};
    }
  }
  return {spec, ""};
}

std::unique_ptr<VolumeReader> open_hdf5_volume(const std::string& file,
                                               const std::string& dataset) {
  return std::make_unique<Hdf5Reader>(file, dataset);
}

}  // namespace svx
