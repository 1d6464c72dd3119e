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
  if (inputs.ranks < 1) throw InputError(fmt::format("{} ranks: expected at least 1", inputs.ranks));
  halo_cells_ = inputs.inner_overlap == 0 ? 0 : ceil_div(2 * inputs.inner_overlap, inputs.block_width);

  // Slab depth: the coarsest depth whose layers can be shared out with every rank's load
  // (leaf layers, clipped to the volume) within 5 % of the mean; failing that the most balanced
  // depth. Coarse slabs leave few levels to the merge (which has fewer ranks busy at each level
  // up); balanced ones keep ranks busy.
  const int leaf = layout_.leaf_depth();
  const int64_t leaf_layers = layout_.node_counts(leaf).z;
  double best_imbalance = 1e300;
  int64_t best_idle = int64_t(inputs.ranks);
  for (int d = 0; d <= leaf; ++d) {
    const int64_t layers = layout_.node_counts(d).z;
    const int64_t span = int64_t(1) << (leaf - d);  // leaf layers per layer of depth d
    auto load_before = [&](int64_t layer) { return std::min(leaf_layers, layer * span); };
    std::vector<int64_t> begin(std::size_t(inputs.ranks) + 1, 0);
    if (layers < inputs.ranks) {
      // More ranks than layers: one layer each for the first ranks, the rest idle.
      for (int r = 0; r <= inputs.ranks; ++r) begin[std::size_t(r)] = std::min<int64_t>(r, layers);
    } else {
      // Cut where the cumulative load crosses r/P of the total, keeping every slab non-empty.
      for (int r = 1; r < inputs.ranks; ++r) {
        const double target = double(leaf_layers) * r / inputs.ranks;
        int64_t cut = begin[std::size_t(r) - 1] + 1;
        while (cut < layers - (inputs.ranks - r) && double(load_before(cut)) + 0.5 * double(span) < target) ++cut;
        begin[std::size_t(r)] = cut;
      }
      begin[std::size_t(inputs.ranks)] = layers;
    }
    int64_t heaviest = 0;
    for (int r = 0; r < inputs.ranks; ++r) {
      heaviest = std::max(heaviest, load_before(begin[std::size_t(r) + 1]) - load_before(begin[std::size_t(r)]));
    }
    // Heaviest slab against a perfect share; ties go to fewer idle ranks, then to the coarser
    // depth (fewer levels left to the merge).
    const double imbalance = double(heaviest) * double(inputs.ranks) / double(leaf_layers);
    const int64_t idle = std::max<int64_t>(0, inputs.ranks - layers);
    if (imbalance < best_imbalance - 1e-9 || (imbalance < best_imbalance + 1e-9 && idle < best_idle)) {
      best_imbalance = imbalance;
      best_idle = idle;
      slab_depth_ = d;
      slab_begin_ = begin;
    }
    if (idle == 0 && imbalance <= 1.05) break;
  }

  // Widest tile (in nodes) whose every unit fits the limit.
  int64_t widest = 1;
  for (int d = 0; d <= layout_.leaf_depth(); ++d) widest = std::max(widest, layout_.node_counts(d).x);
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

std::pair<int64_t, int64_t> BuildPlan::rank_layers(int rank, int depth) const {
  const int64_t scale = int64_t(1) << (depth - slab_depth_);
  const int64_t layers = layout_.node_counts(depth).z;
  const int64_t begin = std::min(layers, slab_begin_[std::size_t(rank)] * scale);
  const int64_t end = std::min(layers, slab_begin_[std::size_t(rank) + 1] * scale);
  return {begin, end};
}

bool BuildPlan::rank_is_idle(int rank) const {
  return slab_begin_[std::size_t(rank)] == slab_begin_[std::size_t(rank) + 1];
}

int BuildPlan::layer_owner(int depth, int64_t z) const {
  const int64_t zk = z >> (depth - slab_depth_);
  const auto it = std::upper_bound(slab_begin_.begin(), slab_begin_.end(), zk);
  return int(it - slab_begin_.begin()) - 1;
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

std::vector<WorkUnit> BuildPlan::rank_units(int rank, int depth) const {
  const auto [begin, end] = rank_layers(rank, depth);
  return units(depth, begin, end);
}

std::pair<int64_t, int64_t> BuildPlan::merge_layers(int rank, int depth) const {
  // Layer z's first depth-k layer is z·2^(k−depth): rank r's are those with
  // slab_begin[r] ≤ z·2^(k−depth) < slab_begin[r + 1].
  const int64_t scale = int64_t(1) << (slab_depth_ - depth);
  const int64_t layers = layout_.node_counts(depth).z;
  const int64_t begin = std::min(layers, ceil_div(slab_begin_[std::size_t(rank)], scale));
  const int64_t end = std::min(layers, ceil_div(slab_begin_[std::size_t(rank) + 1], scale));
  return {begin, end};
}

std::vector<WorkUnit> BuildPlan::merge_units(int depth) const {
  return units(depth, 0, layout_.node_counts(depth).z);
}

uint64_t BuildPlan::unit_memory(int depth, int64_t tile) const {
  const uint64_t s = uint64_t(inputs_.brick_size);
  const bool leaf = depth == layout_.leaf_depth();
  const uint64_t n = uint64_t(inputs_.block_width);
  const uint64_t m = uint64_t(leaf ? inputs_.overlap : inputs_.inner_overlap);
  const uint64_t span = s * n;                      // grid samples per node edge
  const uint64_t cell_bytes = inputs_.block_width == 1 ? 2 : 8;  // decoded value / split voxel
  const uint64_t brick_bytes = s * s * s * cell_bytes;
  const uint64_t built = uint64_t(tile) * brick_bytes * 2;  // decoded + encoded record
  const uint64_t samples_per_thread = (span + 2 * m) * (span + 2 * m) * (span + 2 * m) * 2;
  constexpr uint64_t kThreads = 4;  // bounded by TBB's arena; scratch per worker
  if (leaf) {
    const uint64_t box = (uint64_t(tile) * span + 2 * m) * (span + 2 * m) * (span + 2 * m);
    return box * (2 + uint64_t(inputs_.value_bytes)) + built + kThreads * samples_per_thread;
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
