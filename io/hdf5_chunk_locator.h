#pragma once
// Where each chunk of an HDF5 dataset lies in its file, one chunk at a time in the time of an
// index lookup. libhdf5 1.10's H5Dget_chunk_info_by_coord walks the chunk index from its start
// (≈ 12 ns per chunk before the one asked for: 0.4 ms for a 512³ volume of 16³ chunks), so
// asking it for every chunk a box touches cost more than the build. H5Dread_chunk finds a chunk
// by lookup; the locator opens the file a second time through a file driver of its own that
// reads metadata as libhdf5's default (sec2) driver does but, for that call, records the raw
// read's address and size instead of reading: the chunk is located, not read.
//
// Only for libhdf5 1.10, whose file driver interface this implements (available() is false
// otherwise, and the HDF5 reader reads through H5Dread). Every call must hold hdf5_mutex().

#include <hdf5.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace svx {

class Hdf5ChunkLocator {
 public:
  // Whether this build of svx has the locator (libhdf5 1.10).
  static bool available();

  // Opens `file` read-only through the locating driver, and `dataset` in it; nullptr where
  // libhdf5 refuses (the caller then reads through H5Dread). `chunk_bytes`: one uncompressed
  // chunk's bytes, the size of the buffer H5Dread_chunk is handed while locating.
  static std::unique_ptr<Hdf5ChunkLocator> open(const std::string& file, const std::string& dataset,
                                                uint64_t chunk_bytes);
  ~Hdf5ChunkLocator();
  Hdf5ChunkLocator(const Hdf5ChunkLocator&) = delete;
  Hdf5ChunkLocator& operator=(const Hdf5ChunkLocator&) = delete;

  struct Chunk {
    bool allocated = false;  // false: never written (no address, no bytes)
    uint64_t address = 0;    // from the file's first byte (a user block included)
    uint64_t bytes = 0;      // as the index stores it
    uint32_t filter_mask = 0;
  };
  // The chunk whose first voxel is `offset` ([z][y][x]), its address and size as the index
  // claims them (the caller checks them against the file and an uncompressed chunk's bytes);
  // nullopt where libhdf5 fails.
  std::optional<Chunk> locate(const std::array<hsize_t, 3>& offset) const;

  // The locating open's descriptor of the file (read-only; valid while the locator lives).
  int fd() const { return fd_; }

 private:
  Hdf5ChunkLocator() = default;
  hid_t file_ = H5I_INVALID_HID;
  hid_t dataset_ = H5I_INVALID_HID;
  int fd_ = -1;
  std::unique_ptr<std::byte[]> sink_;  // H5Dread_chunk's buffer: never written while locating
};

}  // namespace svx
