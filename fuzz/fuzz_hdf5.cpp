// An HDF5 file from the fuzzer's bytes, read as the dataset "/v" (written to a scratch file:
// the reader opens files by name, as svx-build does).
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = svx::fuzz::write_scratch("v.h5", data, size);
  svx::fuzz::fuzz_volume_file(path + ":/v");
  return 0;
}
