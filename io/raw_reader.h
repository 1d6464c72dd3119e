#pragma once
// Raw voxel files: a dense x-fastest array after an optional header of `header_bytes` bytes.
// The layout comes from VolumeOpenOptions (dims and type set) or from a TOML sidecar next to
// the file, "<file>.toml":
//
//   dims = [512, 512, 300]         # required
//   type = "u16"                   # required: "u8" | "u16" | "i16" | "f32"
//   byte_order = "little"          # "little" (default) | "big"
//   header_bytes = 0               # bytes to skip before the data (default 0)
//   spacing = [0.5, 0.5, 1.0]      # voxel size, x y z (default 1 1 1)
//
// When the sidecar exists it is the description of the file: options.dims/type, if also given,
// must agree with it (a disagreement is an InputError rather than a silent choice). Without a
// sidecar, options.dims and options.type are required and byte_order, header_bytes and spacing
// come from the options. Unknown sidecar keys are errors, so a typo is not silently ignored.
// The file size must be exactly header_bytes + dims.product() * voxel size.

#include <memory>
#include <string>

#include "io/volume_reader.h"

namespace svx {

// Path of the sidecar describing a raw file.
std::string raw_sidecar_path(const std::string& raw_path);

std::unique_ptr<VolumeReader> open_raw_volume(const std::string& path,
                                              const VolumeOpenOptions& options);

}  // namespace svx
