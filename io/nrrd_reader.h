#pragma once
// NRRD (teem's "nearly raw raster data"): attached headers (.nrrd: header, a blank line, then
// the data) and detached headers (.nhdr naming its data with "data file:", relative to the
// header's directory). Supported, for 3-D volumes only:
//   type       uchar/unsigned char/uint8/uint8_t, ushort/unsigned short/uint16/uint16_t,
//              short/signed short/int16/int16_t (and the "... int" spellings), float
//   encoding   raw, gzip (gz) -- gzip read through io/inflate_index.h
//   endian     little | big (required for multi-byte types, as the format says)
//   sizes      required; spacings, or space directions (spacing = length of each vector)
//   byte skip  raw: bytes skipped at the start of the data file (-1: data end at the file end);
//              gzip: bytes skipped in the decompressed stream (teem's semantics)
//   line skip  lines skipped at the start of the data file, before decompression
// Anything else that changes where or how data lie (other encodings, multi-file "data file"
// lists, dimension != 3) is an InputError saying what is unsupported.

#include <memory>
#include <string>

#include "io/volume_reader.h"

namespace svx {

std::unique_ptr<VolumeReader> open_nrrd_volume(const std::string& path);

}  // namespace svx
