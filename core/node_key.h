#pragma once
// Octree node keys: depth 0 is the root, depth D−1 holds the leaf bricks. A node (d, x, y, z)
// has the eight children (d+1, 2x+i, 2y+j, 2z+k), i, j, k ∈ {0, 1} (Entwine's D-X-Y-Z rule).

#include <compare>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/host_device.h"

namespace svx {

struct NodeKey {
  uint32_t depth = 0;
  uint32_t x = 0, y = 0, z = 0;

  SVX_HOST_DEVICE constexpr NodeKey parent() const { return {depth - 1, x >> 1, y >> 1, z >> 1}; }
  // child index bit 0 = x, bit 1 = y, bit 2 = z
  SVX_HOST_DEVICE constexpr NodeKey child(unsigned index) const {
    return {depth + 1, 2 * x + (index & 1u), 2 * y + ((index >> 1) & 1u),
            2 * z + ((index >> 2) & 1u)};
  }
  friend constexpr bool operator==(const NodeKey&, const NodeKey&) = default;
  // Orders by depth, then z, y, x: the order of records in the database.
  friend constexpr auto operator<=>(const NodeKey& a, const NodeKey& b) {
    if (auto c = a.depth <=> b.depth; c != 0) return c;
    if (auto c = a.z <=> b.z; c != 0) return c;
    if (auto c = a.y <=> b.y; c != 0) return c;
    return a.x <=> b.x;
  }
};

// "d-x-y-z", the form used in messages and by `svx info`.
std::string to_string(const NodeKey& key);

// For unordered containers of keys (the renderer's cache, loader and reports).
struct NodeKeyHash {
  std::size_t operator()(const NodeKey& k) const {
    uint64_t h = uint64_t(k.depth) * 0x9E3779B97F4A7C15ull;
    h ^= uint64_t(k.x) + 0x7F4A7C15ull + (h << 6) + (h >> 2);
    h ^= uint64_t(k.y) + 0x85EBCA6Bull + (h << 6) + (h >> 2);
    h ^= uint64_t(k.z) + 0xC2B2AE35ull + (h << 6) + (h >> 2);
    return std::size_t(h);
  }
};

}  // namespace svx
