#include "io/hdf5_reader.h"

#include <fmt/format.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "core/error.h"
#include "io/byte_order.h"
#include "io/chunk_runs.h"
#include "io/dense_volume_reader.h"
#include "io/hdf5_chunk_locator.h"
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
      locator_.reset();
      dataset_.reset();
      file_.reset();
      throw;
    }
  }

  ~Hdf5Reader() override {
    std::lock_guard lock(hdf5_mutex());
    locator_.reset();
    dataset_.reset();
    file_.reset();
  }

  void read_box(const Box3& box, std::span<std::byte> dst) const override {
    check_box(info_, box, dst.size());
    if (box.empty()) return;
    std::lock_guard lock(hdf5_mutex());
    if (direct_) {
      read_direct(box, dst);
      return;
    }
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
    if (chunk_.x > 0 && !info_.compressed) prepare_direct(file, plist, type);
    if (chunk_.x > 0) {
      info_.details.emplace_back(
          "chunk reads", direct_ ? "direct (the bytes each box needs)" : "libhdf5 (whole chunks)");
    }
  }

  // An uncompressed chunked dataset is read without H5Dread: for every chunk a box touches,
  // libhdf5 locates it (io/hdf5_chunk_locator.h) and svx reads only the byte runs the box needs
  // (io/chunk_runs.h) — H5Dread reads whole chunks (or, with its chunk cache off, every run
  // through a slow path), which made a rank read up to 5 times its slab. Only where the stored
  // bytes are the voxels: a standard integer or IEEE float type. Anything else, a libhdf5 without
  // the locator, and SVX_HDF5_DIRECT=0 read through H5Dread.
  void prepare_direct(const std::string& file, const Handle& plist, const Handle& type) {
    if (const char* env = std::getenv("SVX_HDF5_DIRECT"); env && std::string_view(env) == "0") {
      return;
    }
    const hid_t standard[] = {H5T_STD_U8LE,  H5T_STD_U8BE,  H5T_STD_U16LE,  H5T_STD_U16BE,
                              H5T_STD_I16LE, H5T_STD_I16BE, H5T_IEEE_F32LE, H5T_IEEE_F32BE};
    if (!Hdf5ChunkLocator::available() ||
        std::none_of(std::begin(standard), std::end(standard),
                     [&](hid_t t) { return H5Tequal(type.get(), t) > 0; })) {
      return;
    }
    // The fill value of chunks never written, as H5Dread gives it (0 unless the file defines
    // another), in the file's byte order like the stored voxels.
    const std::size_t esize = voxel_type_size(info_.type);
    std::vector<std::byte> fill(esize);
    H5D_fill_value_t fill_status = H5D_FILL_VALUE_UNDEFINED;
    if (H5Pfill_value_defined(plist.get(), &fill_status) < 0) return;
    if (fill_status != H5D_FILL_VALUE_UNDEFINED &&
        H5Pget_fill_value(plist.get(), native_type(info_.type), fill.data()) < 0) {
      return;
    }
    to_host_order(fill, esize, info_.byte_order);  // a swap both ways
    locator_ = Hdf5ChunkLocator::open(file, dataset_path_, uint64_t(chunk_.product()) * esize);
    struct stat st {};
    if (!locator_ || ::fstat(locator_->fd(), &st) != 0) {
      locator_.reset();
      return;
    }
    file_bytes_ = uint64_t(st.st_size);
    fill_ = std::move(fill);
    direct_ = true;
  }

  // read_box for the direct path (prepare_direct): chunk by chunk, its needed runs pread into a
  // staging buffer, rows copied into dst, dst swapped to host order once at the end.
  void read_direct(const Box3& box, std::span<std::byte> dst) const {
    const std::string where = fmt::format("{}:{}", info_.path, dataset_path_);
    const uint64_t esize = voxel_type_size(info_.type);
    const uint64_t chunk_bytes = uint64_t(chunk_.product()) * esize;
    const Index3 size = box.size();
    const Index3 first{box.lo.x / chunk_.x, box.lo.y / chunk_.y, box.lo.z / chunk_.z};
    const Index3 last{(box.hi.x - 1) / chunk_.x, (box.hi.y - 1) / chunk_.y,
                      (box.hi.z - 1) / chunk_.z};
    for (int64_t cz = first.z; cz <= last.z; ++cz) {
      for (int64_t cy = first.y; cy <= last.y; ++cy) {
        for (int64_t cx = first.x; cx <= last.x; ++cx) {
          const Index3 origin{cx * chunk_.x, cy * chunk_.y, cz * chunk_.z};
          const Box3 in_box = intersect(box, Box3{origin, origin + chunk_});
          const Box3 part{in_box.lo - origin, in_box.hi - origin};  // in the chunk's coordinates
          const Index3 n = part.size();
          const uint64_t row_bytes = uint64_t(n.x) * esize;
          // dst's byte of the voxel `in_box.lo + (0, y, z)`.
          auto dst_row = [&](int64_t y, int64_t z) {
            const Index3 at = in_box.lo - box.lo;
            return dst.data() +
                   (uint64_t((at.z + z) * size.y + at.y + y) * uint64_t(size.x) + uint64_t(at.x)) *
                       esize;
          };
          const std::array<hsize_t, 3> offset{hsize_t(origin.z), hsize_t(origin.y),
                                              hsize_t(origin.x)};
          const std::optional<Hdf5ChunkLocator::Chunk> chunk = locator_->locate(offset);
          if (!chunk) {
            throw InputError(describe(where, fmt::format("HDF5 cannot locate the chunk at ({}, {}, "
                                                         "{}) (corrupt or truncated file?)",
                                                         origin.x, origin.y, origin.z)));
          }
          if (!chunk->allocated) {  // never written: the fill value
            for (int64_t z = 0; z < n.z; ++z) {
              for (int64_t y = 0; y < n.y; ++y) {
                std::byte* row = dst_row(y, z);
                for (uint64_t b = 0; b < row_bytes; b += esize)
                  std::memcpy(row + b, fill_.data(), esize);
              }
            }
            continue;
          }
          const uint64_t address = chunk->address;
          if (chunk->bytes != chunk_bytes || chunk->filter_mask != 0 || address > file_bytes_ ||
              file_bytes_ - address < chunk_bytes) {
            throw InputError(describe(
                where, fmt::format("the chunk at ({}, {}, {}) claims {} bytes at byte {} with "
                                   "filter mask {:#x}; an unfiltered chunk holds {} bytes inside "
                                   "the file of {} bytes (the file is damaged)",
                                   origin.x, origin.y, origin.z, chunk->bytes, address,
                                   chunk->filter_mask, chunk_bytes, file_bytes_)));
          }
          const std::vector<ByteRun> runs = chunk_byte_runs(chunk_, part, esize);
          const uint64_t span_lo = runs.front().offset;
          const uint64_t span = runs.back().offset + runs.back().bytes - span_lo;
          if (staging_.size() < span) staging_.resize(span);
          for (const ByteRun& run : runs) {
            pread_all(where, origin, staging_.data() + (run.offset - span_lo), run.bytes,
                      address + run.offset);
          }
          for (int64_t z = 0; z < n.z; ++z) {
            for (int64_t y = 0; y < n.y; ++y) {
              const uint64_t at =
                  (uint64_t((part.lo.z + z) * chunk_.y + part.lo.y + y) * uint64_t(chunk_.x) +
                   uint64_t(part.lo.x)) *
                  esize;
              std::memcpy(dst_row(y, z), staging_.data() + (at - span_lo), row_bytes);
            }
          }
        }
      }
    }
    to_host_order(dst, esize, info_.byte_order);
  }

  void pread_all(const std::string& where, const Index3& origin, std::byte* out, uint64_t bytes,
                 uint64_t at) const {
    while (bytes > 0) {
      const ssize_t n = ::pread(locator_->fd(), out, std::size_t(bytes), off_t(at));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        throw IoError(describe_errno(
            where,
            fmt::format("cannot read the chunk at ({}, {}, {})", origin.x, origin.y, origin.z),
            errno));
      }
      if (n == 0) {
        throw InputError(describe(where, fmt::format("the file ends inside the chunk at ({}, {}, "
                                                     "{}) (truncated since it was opened?)",
                                                     origin.x, origin.y, origin.z)));
      }
      out += n;
      at += uint64_t(n);
      bytes -= uint64_t(n);
    }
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
  // The direct path (prepare_direct): the chunk locator (whose descriptor of the file the runs
  // are read from), the file's size at opening, one fill element in the file's byte order, and
  // the runs' staging buffer (read_box holds the HDF5 lock).
  bool direct_ = false;
  std::unique_ptr<Hdf5ChunkLocator> locator_;
  uint64_t file_bytes_ = 0;
  std::vector<std::byte> fill_;
  mutable std::vector<std::byte> staging_;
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
