// svx-build's TOML job file (pipeline/build_job.h).
#include "fuzz_support.h"
#include "pipeline/build_job.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const std::string path = svx::fuzz::write_scratch("job.toml", data, size);
  svx::fuzz::expect_clean([&] { svx::load_build_job(path); });
  return 0;
}
