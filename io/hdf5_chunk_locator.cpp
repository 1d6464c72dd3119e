#include "io/hdf5_chunk_locator.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>

namespace svx {

#if H5_VERS_MAJOR == 1 && H5_VERS_MINOR == 10

namespace {

// ---- the locating file driver: sec2's reads for metadata, raw reads recorded while locating

struct LocatingFile {
  H5FD_t pub;  // first: libhdf5 sees the driver's files as H5FD_t
  int fd = -1;
  dev_t device = 0;
  ino_t inode = 0;
  haddr_t eoa = 0;
  haddr_t eof = 0;
};

// The raw read H5Dread_chunk asks for while `active` (the HDF5 lock serialises every use).
struct Capture {
  bool active = false;
  int reads = 0;
  haddr_t address = HADDR_UNDEF;
  size_t size = 0;
};
Capture capture;

// sec2's largest address: a signed off_t's range.
constexpr haddr_t kMaxAddress = (haddr_t(1) << (8 * sizeof(off_t) - 1)) - 1;

H5FD_t* locating_open(const char* name, unsigned flags, hid_t, haddr_t maxaddr) {
  if ((flags & (H5F_ACC_RDWR | H5F_ACC_TRUNC | H5F_ACC_CREAT)) != 0 || maxaddr == 0 ||
      maxaddr == HADDR_UNDEF || maxaddr > kMaxAddress) {
    return nullptr;  // read-only, and addresses pread can reach
  }
  const int fd = ::open(name, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return nullptr;
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    return nullptr;
  }
  auto* f = new (std::nothrow) LocatingFile{};
  if (f == nullptr) {
    ::close(fd);
    return nullptr;
  }
  f->fd = fd;
  f->device = st.st_dev;
  f->inode = st.st_ino;
  f->eof = haddr_t(st.st_size);
  return &f->pub;
}

LocatingFile* as_locating(H5FD_t* f) {
  return reinterpret_cast<LocatingFile*>(f);
}
const LocatingFile* as_locating(const H5FD_t* f) {
  return reinterpret_cast<const LocatingFile*>(f);
}

herr_t locating_close(H5FD_t* file) {
  LocatingFile* f = as_locating(file);
  const int rc = ::close(f->fd);
  delete f;
  return rc == 0 ? 0 : -1;
}

int locating_cmp(const H5FD_t* a, const H5FD_t* b) {
  const LocatingFile *f = as_locating(a), *g = as_locating(b);
  if (f->device != g->device) return f->device < g->device ? -1 : 1;
  if (f->inode != g->inode) return f->inode < g->inode ? -1 : 1;
  return 0;
}

herr_t locating_query(const H5FD_t*, unsigned long* flags) {
  if (flags) *flags = H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_POSIX_COMPAT_HANDLE;
  return 0;
}

haddr_t locating_get_eoa(const H5FD_t* file, H5FD_mem_t) {
  return as_locating(file)->eoa;
}
herr_t locating_set_eoa(H5FD_t* file, H5FD_mem_t, haddr_t addr) {
  as_locating(file)->eoa = addr;
  return 0;
}
haddr_t locating_get_eof(const H5FD_t* file, H5FD_mem_t) {
  return as_locating(file)->eof;
}

herr_t locating_get_handle(H5FD_t* file, hid_t, void** handle) {
  if (!handle) return -1;
  *handle = &as_locating(file)->fd;
  return 0;
}

herr_t locating_read(H5FD_t* file, H5FD_mem_t type, hid_t, haddr_t addr, size_t size, void* buf) {
  if (capture.active && type == H5FD_MEM_DRAW) {
    ++capture.reads;
    capture.address = addr;
    capture.size = size;
    return 0;  // located, not read
  }
  const LocatingFile* f = as_locating(file);
  if (addr == HADDR_UNDEF || addr > kMaxAddress || size > kMaxAddress - addr) return -1;
  auto* out = static_cast<unsigned char*>(buf);
  while (size > 0) {
    const ssize_t n = ::pread(f->fd, out, size, off_t(addr));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return -1;
    if (n == 0) {  // past the end of the file: zeros, as sec2 gives
      std::memset(out, 0, size);
      break;
    }
    out += n;
    addr += haddr_t(n);
    size -= size_t(n);
  }
  return 0;
}

herr_t locating_write(H5FD_t*, H5FD_mem_t, hid_t, haddr_t, size_t, const void*) {
  return -1;
}

const H5FD_class_t kLocatingDriver = {
    "svx_chunk_locator",
    kMaxAddress,
    H5F_CLOSE_WEAK,
    nullptr,  // terminate
    nullptr,  // sb_size
    nullptr,  // sb_encode
    nullptr,  // sb_decode
    0,        // fapl_size
    nullptr,  // fapl_get
    nullptr,  // fapl_copy
    nullptr,  // fapl_free
    0,        // dxpl_size
    nullptr,  // dxpl_copy
    nullptr,  // dxpl_free
    locating_open,
    locating_close,
    locating_cmp,
    locating_query,
    nullptr,  // get_type_map
    nullptr,  // alloc
    nullptr,  // free
    locating_get_eoa,
    locating_set_eoa,
    locating_get_eof,
    locating_get_handle,
    locating_read,
    locating_write,
    nullptr,  // flush
    nullptr,  // truncate
    nullptr,  // lock (the reader's own open holds libhdf5's lock)
    nullptr,  // unlock
    H5FD_FLMAP_DICHOTOMY,
};

hid_t locating_driver() {
  static const hid_t id = H5FDregister(&kLocatingDriver);
  return id;
}

// Capture for one H5Dread_chunk call, ended also when it throws.
struct CaptureScope {
  CaptureScope() { capture = Capture{true, 0, HADDR_UNDEF, 0}; }
  ~CaptureScope() { capture.active = false; }
};

}  // namespace

bool Hdf5ChunkLocator::available() {
  return true;
}

std::unique_ptr<Hdf5ChunkLocator> Hdf5ChunkLocator::open(const std::string& file,
                                                         const std::string& dataset,
                                                         uint64_t chunk_bytes) {
  const hid_t driver = locating_driver();
  if (driver < 0 || chunk_bytes == 0) return nullptr;
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  if (fapl < 0) return nullptr;
  std::unique_ptr<Hdf5ChunkLocator> l(new Hdf5ChunkLocator);
  if (H5Pset_driver(fapl, driver, nullptr) >= 0) {
    l->file_ = H5Fopen(file.c_str(), H5F_ACC_RDONLY, fapl);
  }
  H5Pclose(fapl);
  if (l->file_ < 0) return nullptr;
  l->dataset_ = H5Dopen2(l->file_, dataset.c_str(), H5P_DEFAULT);
  void* handle = nullptr;
  if (l->dataset_ < 0 || H5Fget_vfd_handle(l->file_, H5P_DEFAULT, &handle) < 0 || !handle) {
    return nullptr;
  }
  l->fd_ = *static_cast<const int*>(handle);
  l->sink_.reset(new (std::nothrow) std::byte[chunk_bytes]);
  if (!l->sink_) return nullptr;
  return l;
}

Hdf5ChunkLocator::~Hdf5ChunkLocator() {
  if (dataset_ >= 0) H5Dclose(dataset_);
  if (file_ >= 0) H5Fclose(file_);
}

std::optional<Hdf5ChunkLocator::Chunk> Hdf5ChunkLocator::locate(
    const std::array<hsize_t, 3>& offset) const {
  // One index lookup: H5Dread_chunk finds the chunk and asks the driver for its stored bytes,
  // which the capture records instead of reading (the sink is never written, whatever size the
  // index claims; the reader checks that size against an uncompressed chunk's).
  uint32_t filters = 0;
  herr_t rc = 0;
  Capture got;
  {
    const CaptureScope scope;
    rc = H5Dread_chunk(dataset_, H5P_DEFAULT, offset.data(), &filters, sink_.get());
    got = capture;
  }
  if (rc >= 0 && got.reads == 1 && got.address != HADDR_UNDEF && got.size > 0) {
    return Chunk{true, uint64_t(got.address), uint64_t(got.size), filters};
  }
  // 1.10.8 fails H5Dread_chunk of a chunk never written; the walk of the index (slow, but only
  // for such chunks) tells one from a failure.
  unsigned mask = 0;
  haddr_t address = 0;
  hsize_t size = 0;
  if (H5Dget_chunk_info_by_coord(dataset_, offset.data(), &mask, &address, &size) >= 0 &&
      address == HADDR_UNDEF) {
    return Chunk{};  // never written
  }
  return std::nullopt;
}

#else  // another libhdf5: no locator, reads go through H5Dread

bool Hdf5ChunkLocator::available() {
  return false;
}
std::unique_ptr<Hdf5ChunkLocator> Hdf5ChunkLocator::open(const std::string&, const std::string&,
                                                         uint64_t) {
  return nullptr;
}
Hdf5ChunkLocator::~Hdf5ChunkLocator() = default;
std::optional<Hdf5ChunkLocator::Chunk> Hdf5ChunkLocator::locate(
    const std::array<hsize_t, 3>&) const {
  return std::nullopt;
}

#endif

}  // namespace svx
