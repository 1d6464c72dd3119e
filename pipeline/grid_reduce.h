#pragma once
// The baseline pyramids' parent rule (ARCHITECTURE §2): a parent value from up to 8 child values
// (children outside the volume are left out). nearest: the mode for labels (ties → smaller
// label), the lower median for intensities; linear: the average, rounded half up.

#include <algorithm>
#include <cstdint>

#include "core/voxel_type.h"
#include "db/database_header.h"

namespace svx {

inline uint16_t reduce_children(const uint16_t* values, int count, Reconstruction rule,
                                ValueKind kind) {
  if (rule == Reconstruction::kLinear) {
    uint32_t sum = 0;
    for (int i = 0; i < count; ++i) sum += values[i];
    return uint16_t((2 * sum + uint32_t(count)) / (2 * uint32_t(count)));
  }
  // Insertion sort: at most 8 values.
  uint16_t sorted[8];
  for (int i = 0; i < count; ++i) {
    int j = i;
    for (; j > 0 && sorted[j - 1] > values[i]; --j) sorted[j] = sorted[j - 1];
    sorted[j] = values[i];
  }
  if (kind == ValueKind::kIntensity) return sorted[(count - 1) / 2];
  uint16_t best = sorted[0];
  int best_run = 0;
  for (int i = 0; i < count;) {
    int j = i;
    while (j < count && sorted[j] == sorted[i]) ++j;
    if (j - i > best_run) {  // strictly greater: the first (smallest) label wins ties
      best_run = j - i;
      best = sorted[i];
    }
    i = j;
  }
  return best;
}

}  // namespace svx
