// Raw volume with its TOML sidecar: the bytes before the first NUL are "v.raw.toml", the rest
// "v.raw".
#include <cstring>

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const auto* nul = static_cast<const uint8_t*>(std::memchr(data, 0, size));
  const std::size_t toml = nul ? static_cast<std::size_t>(nul - data) : size;
  svx::fuzz::write_scratch("v.raw.toml", data, toml);
  const std::size_t rest = nul ? size - toml - 1 : 0;
  const std::string raw = svx::fuzz::write_scratch("v.raw", nul ? nul + 1 : data, rest);
  svx::fuzz::fuzz_volume_file(raw);
  return 0;
}
