#pragma once
// Zarr v2 arrays and OME-Zarr (OME-NGFF 0.4 multiscales), read with nlohmann-json for the
// metadata, zlib and libblosc for the chunks. The spec is a folder:
//   * holding ".zarray": that array;
//   * holding ".zattrs" with "multiscales": the first multiscale's first dataset (level 0, the
//     full resolution), spacing from its "scale" coordinate transformation (times the
//     multiscale's own scale, if any), in the order of the spatial axes named in "axes".
// The three spatial axes are the ones "axes" marks as type "space" (else the last three), read
// as z, y, x in array order; every other axis (t, c) must have length 1.
// Supported: dtype |u1, <u2/>u2, <i2/>i2, <f4/>f4; compressor null, zlib, gzip, blosc (any
// internal codec libblosc decodes, with or without shuffle); filters null; order "C" or "F";
// dimension_separator "." (default) or "/". Edge chunks are full-size, as zarr writes them; a
// chunk file that is absent holds fill_value everywhere (null reads as 0; "NaN", "Infinity",
// "-Infinity" for f4). A chunk that decompresses to the wrong size is an InputError naming it.
// read_box reads and decompresses only the chunks the box touches.

#include <memory>
#include <string>

#include "io/volume_reader.h"

namespace svx {

// Whether path is a folder with a .zarray or .zattrs file.
bool is_zarr_folder(const std::string& path);

std::unique_ptr<VolumeReader> open_zarr_volume(const std::string& path);

}  // namespace svx
