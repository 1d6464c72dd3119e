#pragma once
// Small raw volumes written to a temporary directory for build tests.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/index3.h"
#include "tests/support/temp_dir.h"

namespace svx::testing {

// Writes a u8 raw volume, value f(x, y, z) at voxel (x, y, z), x fastest.
inline void write_u8_volume(const std::filesystem::path& path, Index3 dims,
                            const std::function<uint8_t(int64_t, int64_t, int64_t)>& f) {
  std::vector<uint8_t> data;
  data.reserve(std::size_t(dims.product()));
  for (int64_t z = 0; z < dims.z; ++z)
    for (int64_t y = 0; y < dims.y; ++y)
      for (int64_t x = 0; x < dims.x; ++x) data.push_back(f(x, y, z));
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
}

}  // namespace svx::testing
