#include "pipeline/brick_summary.h"

namespace svx {

NodeSummary summarize_brick(const SplitBrick& brick, const Box3& cells, int value_bits) {
  NodeSummary s;
  for (int64_t z = cells.lo.z; z < cells.hi.z; ++z) {
    for (int64_t y = cells.lo.y; y < cells.hi.y; ++y) {
      for (int64_t x = cells.lo.x; x < cells.hi.x; ++x) {
        const std::size_t i = brick.index(int(x), int(y), int(z));
        const uint16_t f = brick.front()[i], b = brick.back()[i];
        s.add(f, value_bits);
        if (f != b) {
          s.add(b, value_bits);
          ++s.split_count;
        }
      }
    }
  }
  if (s.split_count == 0 && s.min_value == s.max_value) s.flags |= NodeSummary::kConstant;
  return s;
}

NodeSummary summarize_brick(const GridBrick& brick, const Box3& cells, int value_bits) {
  NodeSummary s;
  for (int64_t z = cells.lo.z; z < cells.hi.z; ++z) {
    for (int64_t y = cells.lo.y; y < cells.hi.y; ++y) {
      for (int64_t x = cells.lo.x; x < cells.hi.x; ++x) {
        s.add(brick.values()[brick.index(int(x), int(y), int(z))], value_bits);
      }
    }
  }
  if (s.min_value == s.max_value) s.flags |= NodeSummary::kConstant;
  return s;
}

}  // namespace svx
