#pragma once
// What the renderer needs to know about a node without loading its brick (ARCHITECTURE §2): the
// value range and a 256-bin occupancy mask of the node's whole subtree, so it can skip a node — and
// everything below it — that the *current* transfer function makes transparent, and whether the
// subtree is constant (then no brick record is stored and nothing below needs visiting). A
// coarse node whose own cells lost a thin structure still covers it in its summary.

#include <array>
#include <cstdint>

namespace svx {

struct NodeSummary {
  static constexpr uint32_t kConstant = 1u << 0;  // every voxel uniform with value min == max

  uint16_t min_value = 0xFFFF;  // over F and B of the node's split voxels inside the volume
  uint16_t max_value = 0;
  uint32_t flags = 0;
  uint32_t split_count = 0;             // non-uniform split voxels inside the volume
  std::array<uint64_t, 4> occupancy{};  // bit b: a value with occupancy_bin(v) == b occurs

  // 8-bit data: the value itself; 16-bit data: the high byte.
  static constexpr unsigned occupancy_bin(uint16_t value, int value_bits) {
    return value_bits <= 8 ? value : unsigned(value >> 8);
  }
  void add(uint16_t value, int value_bits) {
    if (value < min_value) min_value = value;
    if (value > max_value) max_value = value;
    const unsigned bin = occupancy_bin(value, value_bits);
    occupancy[bin >> 6] |= uint64_t(1) << (bin & 63u);
  }
  bool is_constant() const { return (flags & kConstant) != 0; }

  // Widens the value range and occupancy to cover `other` too (a child's subtree).
  void cover(const NodeSummary& other) {
    if (other.min_value < min_value) min_value = other.min_value;
    if (other.max_value > max_value) max_value = other.max_value;
    for (std::size_t w = 0; w < occupancy.size(); ++w) occupancy[w] |= other.occupancy[w];
  }

  friend bool operator==(const NodeSummary&, const NodeSummary&) = default;
};

}  // namespace svx
