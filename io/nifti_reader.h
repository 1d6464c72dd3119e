#pragma once
// NIfTI-1 single-file volumes, .nii and .nii.gz (magic "n+1"; the two-file "ni1" .hdr/.img
// form is rejected). The 348-byte header is decoded by explicit byte offsets, not by
// overlaying a struct, so neither padding nor host byte order matter:
//   0 sizeof_hdr (int32, == 348; read in both byte orders to detect the file's endianness)
//   40 dim[8] (int16)   70 datatype (int16)   72 bitpix (int16)   76 pixdim[8] (float32)
//   108 vox_offset (float32)   112 scl_slope   116 scl_inter   344 magic "n+1\0"
// dim[0] must be 3, or more with the extra dimensions all 1. Datatypes: 2 (u8), 4 (i16),
// 512 (u16), 16 (f32). Spacing is |pixdim[1..3]| (0 or non-finite -> 1). scl_slope/scl_inter
// are decoded (see NiftiHeader) but not applied: svx keeps the stored values.
// .nii.gz is read through io/inflate_index.h (random access into the gzip stream).

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "io/volume_reader.h"

namespace svx {

struct NiftiHeader {
  ByteOrder byte_order = ByteOrder::kLittle;
  std::array<int16_t, 8> dim{};
  int16_t intent_code = 0;  // offset 68: 1002 NIFTI_INTENT_LABEL, 1003 NIFTI_INTENT_NEURONAME
  int16_t datatype = 0;
  int16_t bitpix = 0;
  std::array<float, 8> pixdim{};
  float vox_offset = 0;
  float scl_slope = 0;
  float scl_inter = 0;
};

// Decodes the first 348 bytes of a NIfTI-1 file; path is for messages. Throws InputError for a
// wrong sizeof_hdr or magic.
NiftiHeader parse_nifti_header(std::span<const std::byte> bytes, const std::string& path);

std::unique_ptr<VolumeReader> open_nifti_volume(const std::string& path);

}  // namespace svx
