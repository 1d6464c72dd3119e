#include "partition/build_plan.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"

namespace svx {

std::string to_string(const WorkUnit& u) {
  return fmt::format("d{}-z{}-y{}-x{}-{}", u.depth, u.z, u.y, u.x_begin, u.x_end);
}

BuildPlan::BuildPlan(const PlanInputs& inputs)
    : inputs_(inputs), layout_(inputs.dims, inputs.block_width, inputs.brick_size) {
  // Sizes svx cannot address are refused before any work: voxel coordinates are kept below 2^31
  // (node keys store 32-bit node coordinates, docs/FORMAT.md §2, and the plan indexes voxels
  // with 64-bit products of them), and the voxel count must fit 63 bits.
  constexpr int64_t kMaxEdge = int64_t(1) << 31;
  for (int64_t e : {inputs.dims.x, inputs.dims.y, inputs.dims.z}) {
    if (e < 1 || e >= kMaxEdge) {
      throw InputError(
          fmt::format("volume {}×{}×{}: every dimension must lie in 1..{} (svx's "
                      "31-bit limit on voxel coordinates)",
                      inputs.dims.x, inputs.dims.y, inputs.dims.z, kMaxEdge - 1));
    }
  }
  if (double(inputs.dims.x) * double(inputs.dims.y) * double(inputs.dims.z) > 9.2e18) {
    throw InputError(fmt::format("volume {}×{}×{}: more than 2^63 voxels, the plan's limit",
                                 inputs.dims.x, inputs.dims.y, inputs.dims.z));
  }
  halo_cells_ =
      inputs.inner_overlap == 0 ? 0 : ceil_div(2 * inputs.inner_overlap, inputs.block_width);

  // Widest tile (in nodes) whose every unit fits the limit.
  int64_t widest = 1;
  for (int d = 0; d <= layout_.leaf_depth(); ++d)
    widest = std::max(widest, layout_.node_counts(d).x);
  tile_width_ = widest;
  if (inputs.memory_limit > 0) {
    auto fits = [&](int64_t tile) {
      for (int d = 0; d <= layout_.leaf_depth(); ++d) {
        if (unit_memory(d, std::min(tile, layout_.node_counts(d).x)) > inputs.memory_limit) {
          return false;
        }
      }
      return true;
    };
    if (!fits(1)) {
      uint64_t need = 0;
      for (int d = 0; d <= layout_.leaf_depth(); ++d) need = std::max(need, unit_memory(d, 1));
      throw InputError(fmt::format(
          "memory limit {:.1f} MiB is too small: one work unit needs {:.1f} MiB (brick size {}, "
          "volume {}×{}×{}); raise --memory-limit or lower --brick-size",
          double(inputs.memory_limit) / 1048576.0, double(need) / 1048576.0, inputs.brick_size,
          inputs.dims.x, inputs.dims.y, inputs.dims.z));
    }
    int64_t lo = 1, hi = widest;
    while (lo < hi) {
      const int64_t mid = (lo + hi + 1) / 2;
      if (fits(mid)) {
        lo = mid;
      } else {
        hi = mid - 1;
      }
    }
    tile_width_ = lo;
  }
}

std::vector<WorkUnit> BuildPlan::units(int depth, int64_t z_begin, int64_t z_end) const {
  const Index3 n = layout_.node_counts(depth);
  std::vector<WorkUnit> out;
  for (int64_t z = z_begin; z < z_end; ++z) {
    for (int64_t y = 0; y < n.y; ++y) {
      for (int64_t x = 0; x < n.x; x += tile_width_) {
        out.push_back({depth, z, y, x, std::min(n.x, x + tile_width_)});
      }
    }
  }
  return out;
}

std::vector<WorkUnit> BuildPlan::units(int depth) const {
  return units(depth, 0, layout_.node_counts(depth).z);
}

uint64_t BuildPlan::unit_memory(int depth, int64_t tile) const {
  const uint64_t s = uint64_t(inputs_.brick_size);
  const bool leaf = depth == layout_.leaf_depth();
  const uint64_t n = uint64_t(inputs_.block_width);
  const uint64_t m = uint64_t(leaf ? inputs_.overlap : inputs_.inner_overlap);
  const uint64_t span = s * n;                                   // grid samples per node edge
  const uint64_t cell_bytes = inputs_.block_width == 1 ? 2 : 8;  // decoded value / split voxel
  const uint64_t brick_bytes = s * s * s * cell_bytes;
  const uint64_t built = uint64_t(tile) * brick_bytes * 2;  // decoded + encoded record
  const uint64_t samples_per_thread = (span + 2 * m) * (span + 2 * m) * (span + 2 * m) * 2;
  constexpr uint64_t kThreads = 4;  // bounded by TBB's arena; scratch per worker
  if (leaf) {
    const uint64_t box = (uint64_t(tile) * span + 2 * m) * (span + 2 * m) * (span + 2 * m);
    // Plus the input of two rows read as one box (pipeline/box_cache_reader.h).
    const uint64_t pair = (uint64_t(tile) * span + 2 * m) * (2 * span + 2 * m) * (span + 2 * m);
    return box * (2 + uint64_t(inputs_.value_bytes)) + pair * uint64_t(inputs_.value_bytes) +
           built + kThreads * samples_per_thread;
  }
  // Child window: (2·tile + 2) × 4 × 4 child bricks around the unit, decoded.
  const uint64_t window = (2 * uint64_t(tile) + 2) * 4 * 4 * brick_bytes;
  return window + built + kThreads * samples_per_thread;
}

uint64_t BuildPlan::unit_work(const WorkUnit& u) const {
  const int64_t s = inputs_.brick_size;
  const Box3 cells = intersect(
      Box3{{u.x_begin * s, u.y * s, u.z * s}, {u.x_end * s, (u.y + 1) * s, (u.z + 1) * s}},
      Box3{{0, 0, 0}, layout_.cell_counts(u.depth)});
  const uint64_t n = uint64_t(inputs_.block_width);
  return uint64_t(cells.volume()) * n * n * n;
}

uint64_t BuildPlan::total_work() const {
  uint64_t total = 0;
  for (int d = 0; d <= layout_.leaf_depth(); ++d) {
    const uint64_t n = uint64_t(inputs_.block_width);
    total += uint64_t(layout_.cell_counts(d).product()) * n * n * n;
  }
  return total;
}

}  // namespace svx
