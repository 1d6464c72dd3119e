#pragma once
// Every way a plane can part the eight sample centres of a 2 × 2 × 2 block (the own samples of
// an N = 2 split voxel, core/split_construction.h) into two non-empty sides: the 51 linearly
// separable two-class partitions of the cube's corners (104 linearly separable Boolean
// functions of three variables, less the two constants, halved for complements).
//
// Sample i sits at corner (i & 1, (i >> 1) & 1, (i >> 2) & 1), x fastest. Each partition holds
// the mask of its lower side (bit i set: sample i is below the plane, i.e. on the B side) and
// an integer normal with components in [−2, 2] along which every lower sample projects
// strictly below every upper one. Sample 0 is always below (complements are not listed twice).
// The order is fixed (by normal, then by cut), so a search over it is deterministic.

#include <array>
#include <cstdint>
#include <span>

namespace svx {

struct CubePartition {
  uint8_t lower_mask = 0;          // bit i: sample i is on the lower (B) side
  std::array<int8_t, 3> normal{};  // integer normal separating the two sides
  uint8_t lower_count = 0;         // samples on the lower side (the mask's set bits)
};

std::span<const CubePartition> cube_partitions();

}  // namespace svx
