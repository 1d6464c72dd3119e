#pragma once
// One interface for every input format: dimensions, voxel type, spacing, and reading any box
// (a z-slab plus halo) without loading the whole volume. open_volume() picks the reader from
// the file name.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/index3.h"
#include "core/voxel_type.h"
#include "io/process_io.h"

namespace svx {

struct VolumeInfo {
  std::string path;    // the file the user named
  std::string format;  // "raw", "nrrd", "nifti", "metaimage", "hdf5", "tiff", "zarr", "dicom"
  Index3 dims;
  VoxelType type = VoxelType::kU8;
  ByteOrder byte_order = ByteOrder::kLittle;  // of the data in the file
  std::array<double, 3> spacing{1.0, 1.0, 1.0};
  bool compressed = false;  // gzip / zlib data, read through io/inflate_index.h
  // Every file the voxels are read from: `path` itself, or the data file a detached header
  // (NRRD "data file", MetaImage ElementDataFile) names. A resumed build checks these.
  std::vector<std::string> data_files;
  // NIfTI-1 intent_code (1002 label, 1003 NeuroNames: io/value_kind_guess.h); 0 otherwise.
  int nifti_intent = 0;
  // What the reader found, for `svx info`: ("slices", "120 from 120 files"), ("chunk grid",
  // "4 x 4 x 2 chunks of 64^3"), ("series", UID), ... in the order to show them.
  std::vector<std::pair<std::string, std::string>> details;
  // What the header said that svx does not take as written (a spacing of 0 replaced by 1, ...):
  // the programs print each as a warning.
  std::vector<std::string> warnings;
};

class VolumeReader {
 public:
  virtual ~VolumeReader() = default;

  const VolumeInfo& info() const { return info_; }

  // Reads `box` (which must lie inside the volume) into dst: x fastest, then y, then z, voxels
  // of info().type in host byte order. dst.size() == box.volume() * voxel_type_size(type).
  // Safe to call from several threads. Throws InputError for a box outside the volume or data
  // missing from the file, IoError when the system fails to read.
  virtual void read_box(const Box3& box, std::span<std::byte> dst) const = 0;

  // Reads every check value the file holds (gzip CRC-32 and ISIZE, zlib Adler-32) by decoding
  // all its compressed data once, and that the data hold the whole volume. Throws InputError
  // naming the file on a mismatch or truncation. A no-op for uncompressed inputs. svx-build
  // calls it once per build, since box reads decode only what they need.
  virtual void verify() const {}
  // What other processes have read for this reader since they started (svx-read-worker's
  // /proc/self/io, io/isolated_reader.h); zeros for a reader that reads in this process. A
  // process's own counters plus these are all the reading its boxes cost.
  virtual ProcessIo worker_io() const { return {}; }

 protected:
  VolumeInfo info_;
};

// What the file itself cannot say, for raw inputs without a sidecar, and the HDF5 dataset path.
struct VolumeOpenOptions {
  std::optional<Index3> dims;
  std::optional<VoxelType> type;
  ByteOrder byte_order = ByteOrder::kLittle;
  uint64_t header_bytes = 0;  // raw: bytes to skip before the data
  std::optional<std::array<double, 3>> spacing;
  std::string hdf5_dataset;  // HDF5: path inside the file (or "file.h5:/path")
};

// Chooses by extension: .raw/.bin/.dat (raw, dims/type from options or "<file>.toml" sidecar),
// .nrrd/.nhdr, .nii/.nii.gz, .mhd/.mha, .h5/.hdf5 ("file.h5:/dataset" also accepted).
// Throws InputError naming the file and what was wrong or missing.
// DICOM series and HDF5 datasets are read in a process of their own (io/isolated_reader.h).
std::unique_ptr<VolumeReader> open_volume(const std::string& spec,
                                          const VolumeOpenOptions& options = {});

// As open_volume, every format in this process: svx-read-worker's own reader (and the fallback
// where there is no worker). Everything else calls open_volume.
std::unique_ptr<VolumeReader> open_volume_in_process(const std::string& spec,
                                                     const VolumeOpenOptions& options = {});

}  // namespace svx
