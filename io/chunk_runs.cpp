#include "io/chunk_runs.h"

#include <stdexcept>

namespace svx {

std::vector<ByteRun> chunk_byte_runs(const Index3& chunk, const Box3& part,
                                     uint64_t element_bytes) {
  std::vector<ByteRun> runs;
  if (part.empty()) return runs;
  for (int a = 0; a < 3; ++a) {
    if (part.lo[a] < 0 || part.hi[a] > chunk[a]) {
      throw std::invalid_argument("chunk_byte_runs: the part is not inside the chunk");
    }
  }
  const uint64_t row_bytes = uint64_t(part.hi.x - part.lo.x) * element_bytes;
  for (int64_t z = part.lo.z; z < part.hi.z; ++z) {
    for (int64_t y = part.lo.y; y < part.hi.y; ++y) {
      const uint64_t offset =
          (uint64_t(z * chunk.y + y) * uint64_t(chunk.x) + uint64_t(part.lo.x)) * element_bytes;
      if (!runs.empty() && runs.back().offset + runs.back().bytes == offset) {
        runs.back().bytes += row_bytes;
      } else {
        runs.push_back({offset, row_bytes});
      }
    }
  }
  return runs;
}

}  // namespace svx
