#include "core/cube_partitions.h"

#include <algorithm>
#include <bit>
#include <vector>

namespace svx {
namespace {

std::vector<CubePartition> enumerate_partitions() {
  std::vector<CubePartition> parts;
  std::array<bool, 256> seen{};
  // Normals with components in [−2, 2], shortest first (then in loop order), so each partition
  // keeps the simplest normal that realises it: the axes, the face and body diagonals, then
  // the (2, 1, 1) family, which alone cuts off a corner with two of its neighbours.
  std::vector<std::array<int8_t, 3>> normals;
  for (int z = -2; z <= 2; ++z)
    for (int y = -2; y <= 2; ++y)
      for (int x = -2; x <= 2; ++x)
        if (x != 0 || y != 0 || z != 0) normals.push_back({int8_t(x), int8_t(y), int8_t(z)});
  std::stable_sort(normals.begin(), normals.end(), [](const auto& a, const auto& b) {
    return a[0] * a[0] + a[1] * a[1] + a[2] * a[2] < b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
  });
  for (const auto& n : normals) {
    std::array<int, 8> proj;
    for (int i = 0; i < 8; ++i)
      proj[i] = n[0] * (i & 1) + n[1] * ((i >> 1) & 1) + n[2] * ((i >> 2) & 1);
    std::array<int, 8> levels = proj;
    std::sort(levels.begin(), levels.end());
    for (int c = 1; c < 8; ++c) {
      if (levels[c - 1] == levels[c]) continue;  // no plane between equal projections
      uint8_t mask = 0;
      for (int i = 0; i < 8; ++i) mask |= uint8_t(proj[i] < levels[c] ? 1u << i : 0u);
      // Sample 0 below: the complement of a partition is the same partition.
      if ((mask & 1u) == 0) continue;
      if (seen[mask]) continue;
      seen[mask] = true;
      parts.push_back({mask, n, uint8_t(std::popcount(unsigned(mask)))});
    }
  }
  return parts;
}

}  // namespace

std::span<const CubePartition> cube_partitions() {
  static const std::vector<CubePartition> parts = enumerate_partitions();
  return parts;
}

}  // namespace svx
