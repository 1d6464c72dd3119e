// An HDF5 file from the fuzzer's bytes, read as the dataset "/v" (written to a scratch file:
// the reader opens files by name, as svx-build does).
#include "fuzz_support.h"

// The reader in this process, not in svx-read-worker (io/isolated_reader.h): libFuzzer's coverage
// sees only this process, and the target is the reader's own code. libhdf5's known crashes are
// then findings here (label known-libhdf5); in svx they end in the worker, as an error.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("SVX_READ_WORKER", "none", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = svx::fuzz::write_scratch("v.h5", data, size);
  svx::fuzz::fuzz_volume_file(path + ":/v");
  return 0;
}
