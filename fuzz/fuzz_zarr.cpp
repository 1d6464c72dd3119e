// A Zarr v2 array from the fuzzer's bytes: up to the first NUL its .zarray (JSON), the rest its
// chunk 0.0.0 (written under both dimension-separator spellings, 0.0.0 and 0/0/0); the other
// chunks are missing (fill values).
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  const auto parts = svx::fuzz::split_input(data, size, std::string_view("\0", 1));
  const std::filesystem::path dir = svx::fuzz::fresh_scratch_dir("v.zarr");
  auto put = [&](const std::filesystem::path& name, std::string_view bytes) {
    std::filesystem::create_directories((dir / name).parent_path());
    svx::fuzz::write_scratch((std::filesystem::path("v.zarr") / name).string(),
                             reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  };
  put(".zarray", parts[0]);
  if (parts.size() > 1) {
    // The chunk is everything after the first NUL (it may hold NULs of its own).
    const std::size_t skip = parts[0].size() + 1;
    const std::string_view chunk(reinterpret_cast<const char*>(data) + skip, size - skip);
    put("0.0.0", chunk);
    put("0/0/0", chunk);
  }
  svx::fuzz::fuzz_volume_file(dir.string());
  return 0;
}
