// NRRD header (and attached raw or gzip data) from the fuzzer's bytes.
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  svx::fuzz::fuzz_volume_file(svx::fuzz::write_scratch("v.nrrd", data, size));
  return 0;
}
