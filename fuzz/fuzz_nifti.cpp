// NIfTI-1 single file: the first byte chooses .nii (even) or .nii.gz (odd), the rest is the
// file.
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const char* name = (data[0] & 1) ? "v.nii.gz" : "v.nii";
  svx::fuzz::fuzz_volume_file(svx::fuzz::write_scratch(name, data + 1, size - 1));
  return 0;
}
