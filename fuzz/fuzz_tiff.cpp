// A TIFF file (multi-page or BigTIFF; strips or tiles, any compression libtiff reads) from the
// fuzzer's bytes, read as a volume of its pages.
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  svx::fuzz::fuzz_volume_file(svx::fuzz::write_scratch("v.tif", data, size));
  return 0;
}
