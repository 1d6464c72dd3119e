#include "io/volume_reader.h"

#include <fmt/format.h>

#include <filesystem>

#include "core/error.h"
#include "io/dicom_reader.h"
#include "io/hdf5_reader.h"
#include "io/header_text.h"
#include "io/isolated_reader.h"
#include "io/metaimage_reader.h"
#include "io/nifti_reader.h"
#include "io/nrrd_reader.h"
#include "io/raw_reader.h"
#include "io/tiff_reader.h"
#include "io/volume_limits.h"
#include "io/zarr_reader.h"

namespace svx {
namespace {

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// `isolate`: DICOM and HDF5 through svx-read-worker (io/isolated_reader.h).
std::unique_ptr<VolumeReader> open_by_format(const std::string& spec,
                                             const VolumeOpenOptions& options, bool isolate);

std::unique_ptr<VolumeReader> open_checked(const std::string& spec,
                                           const VolumeOpenOptions& options, bool isolate) {
  std::unique_ptr<VolumeReader> reader = open_by_format(spec, options, isolate);
  // The limits of io/volume_limits.h for every format, the TIFF, Zarr and DICOM readers too (a
  // 4 KiB TIFF claiming 3 422 552 072 × 8 pixels made a read ask for a 6.8 GB strip; found by
  // fuzz/fuzz_tiff).
  const VolumeInfo& info = reader->info();
  checked_volume_bytes(info.path, info.dims, info.type);
  return reader;
}

}  // namespace

std::unique_ptr<VolumeReader> open_volume(const std::string& spec,
                                          const VolumeOpenOptions& options) {
  return open_checked(spec, options, true);
}

std::unique_ptr<VolumeReader> open_volume_in_process(const std::string& spec,
                                                     const VolumeOpenOptions& options) {
  return open_checked(spec, options, false);
}

namespace {

std::unique_ptr<VolumeReader> open_by_format(const std::string& spec,
                                             const VolumeOpenOptions& options, bool isolate) {
  // GDCM aborts and libhdf5 overruns a heap buffer on some damaged files: those two formats
  // are read by svx-read-worker (io/isolated_reader.h), which opens them here with isolate off.
  // "file.h5:/dataset" counts as HDF5 whatever its extension.
  const std::string name = header_text::lower(spec);
  const auto [h5_file, h5_dataset] = split_hdf5_spec(spec);
  if (!h5_dataset.empty() || ends_with(name, ".h5") || ends_with(name, ".hdf5")) {
    if (isolate) return open_isolated_volume(spec, options, "libhdf5");
    return h5_dataset.empty() ? open_hdf5_volume(spec, options.hdf5_dataset)
                              : open_hdf5_volume(h5_file, h5_dataset);
  }
  if (ends_with(name, ".raw") || ends_with(name, ".bin") || ends_with(name, ".dat")) {
    return open_raw_volume(spec, options);
  }
  if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) return open_nrrd_volume(spec);
  if (ends_with(name, ".nii") || ends_with(name, ".nii.gz")) return open_nifti_volume(spec);
  if (ends_with(name, ".mhd") || ends_with(name, ".mha")) return open_metaimage_volume(spec);
  // Folders: a Zarr array or OME-Zarr group, TIFF slices, else a DICOM series ("DIR:UID" too);
  // a TIFF file, glob or list.
  if (is_zarr_folder(spec)) return open_zarr_volume(spec);
  std::error_code ec;
  const bool folder = std::filesystem::is_directory(spec, ec);
  if ((folder && folder_has_tiff(spec)) || (!folder && looks_like_tiff_spec(spec))) {
    return open_tiff_volume(spec, options);
  }
  if (folder || !split_dicom_spec(spec).second.empty()) {
    return isolate ? open_isolated_volume(spec, options, "GDCM") : open_dicom_volume(spec);
  }
  throw InputError(describe(
      spec,
      "unknown volume format: supported are .raw/.bin/.dat (with a .toml sidecar or "
      "dims/type options), .nrrd/.nhdr, .nii/.nii.gz, .mhd/.mha, .h5/.hdf5 "
      "(\"file.h5:/dataset\"), .tif/.tiff/.btf, a glob or .txt/.lst list of TIFF slices, a "
      "folder of TIFF slices, a Zarr v2 / OME-Zarr folder, a folder of a DICOM series "
      "(\"DIR:SERIES_UID\")"));
}

}  // namespace

}  // namespace svx
