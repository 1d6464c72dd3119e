// A DICOM series from the fuzzer's bytes: the slices are the parts between the separators
// "SVX|", each written as a file of one folder, which is opened as the series (GDCM parses each,
// svx orders them along the slice normal and checks spacing and sizes).
#include "fuzz_support.h"

// The reader in this process, not in svx-read-worker (io/isolated_reader.h): libFuzzer's coverage
// sees only this process, and the target is the reader's own code. GDCM's known crashes are
// then findings here (label known-libgdcm); in svx they end in the worker, as an error.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("SVX_READ_WORKER", "none", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const auto slices = svx::fuzz::split_input(data, size, "SVX|");
  if (slices.size() > 16) return 0;  // a series of a few slices is enough to reach every check
  const std::filesystem::path dir = svx::fuzz::fresh_scratch_dir("series");
  for (std::size_t i = 0; i < slices.size(); ++i)
    svx::fuzz::write_scratch("series/" + std::to_string(i) + ".dcm",
                             reinterpret_cast<const uint8_t*>(slices[i].data()), slices[i].size());
  svx::fuzz::fuzz_volume_file(dir.string());
  return 0;
}
