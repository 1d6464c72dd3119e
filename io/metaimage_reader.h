#pragma once
// MetaImage (ITK/VTK): .mhd text header with a separate data file, or .mha with the data
// following the header ("ElementDataFile = LOCAL", which must be the last header line, as in
// MetaIO). Fields, matched case-insensitively:
//   NDims (must be 3), DimSize, ElementType (MET_UCHAR, MET_USHORT, MET_SHORT, MET_FLOAT),
//   ElementSpacing (or ElementSize), BinaryDataByteOrderMSB / ElementByteOrderMSB,
//   CompressedData (True: one zlib stream, e.g. a .zraw, via io/inflate_index.h),
//   HeaderSize (bytes skipped at the start of the data file; -1: the data end at the end of the
//   file; raw data only), ElementDataFile (LOCAL or a file name relative to the header).
// CompressedDataSize is deliberately not trusted: writers leave stale values (VTK's shipped
// frogtissue.mhd says 260020 for a 262087-byte stream), and a zlib stream knows its own end, so
// the compressed range simply runs to the end of the data file.
// Multi-file data (LIST, file patterns), ASCII data and multi-channel images are rejected.

#include <memory>
#include <string>

#include "io/volume_reader.h"

namespace svx {

std::unique_ptr<VolumeReader> open_metaimage_volume(const std::string& path);

}  // namespace svx
