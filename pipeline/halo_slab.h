#pragma once
// The overlap that crosses a slab boundary (ARCHITECTURE §3): `halo_cells` cell layers of one depth,
// over the whole x-y extent, taken from a neighbour rank's committed units and sent over MPI.
// Cells are packed as the split-voxel encoding (plane code, F, B), 8 bytes per cell.

#include <cstdint>
#include <vector>

#include "core/index3.h"
#include "core/split_voxel.h"
#include "io/database_header.h"
#include "partition/build_plan.h"

namespace svx {

class WorkDirectory;

struct HaloSlab {
  int depth = -1;
  int64_t z_begin = 0, z_end = 0;  // cell layers held
  int64_t nx = 0, ny = 0;          // cells per layer
  std::vector<uint32_t> planes;
  std::vector<uint16_t> front, back;

  bool holds(int64_t z) const { return z >= z_begin && z < z_end; }
  std::size_t index(int64_t x, int64_t y, int64_t z) const {
    return std::size_t(x) + std::size_t(nx) * (std::size_t(y) + std::size_t(ny) * std::size_t(z - z_begin));
  }
  SplitVoxel cell(int64_t x, int64_t y, int64_t z) const;

  std::vector<uint8_t> serialize() const;
  static HaloSlab parse(const std::vector<uint8_t>& bytes);  // empty bytes → empty slab
};

// Cell layers [z_begin, z_end) of `depth`, read from the committed units of the node layer that
// holds them.
HaloSlab extract_halo(const WorkDirectory& work, const BuildPlan& plan, const DatabaseHeader& header,
                      int depth, int64_t z_begin, int64_t z_end);

}  // namespace svx
