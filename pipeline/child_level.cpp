#include "pipeline/child_level.h"

#include <algorithm>
#include <vector>

#include "core/dominant_value.h"
#include "core/error.h"

namespace svx {

ChildLevel::ChildLevel(const OctreeLayout& layout, int depth,
                       const std::map<NodeKey, NodeSummary>& summaries,
                       const DatabaseWriter& database)
    : layout_(layout), depth_(depth), summaries_(summaries), database_(database) {}

void ChildLevel::load_layers(int64_t z_begin, int64_t z_end) {
  const Index3 n = layout_.node_counts(depth_);
  z_begin = std::max<int64_t>(0, z_begin);
  z_end = std::min(n.z, z_end);
  std::erase_if(bricks_, [&](const auto& entry) { return int64_t(entry.first.z) < z_begin; });
  for (int64_t z = z_begin; z < z_end; ++z) {
    for (int64_t y = 0; y < n.y; ++y) {
      for (int64_t x = 0; x < n.x; ++x) {
        const NodeKey key{uint32_t(depth_), uint32_t(x), uint32_t(y), uint32_t(z)};
        if (bricks_.contains(key)) continue;
        const auto summary = summaries_.find(key);
        if (summary == summaries_.end()) {
          throw FormatError("internal: node " + to_string(key) + " was not built");
        }
        if (summary->second.is_constant()) {
          bricks_.emplace(key, nullptr);
          continue;
        }
        auto brick = database_.get_split_brick(key);
        if (!brick) throw FormatError("internal: brick " + to_string(key) + " missing");
        bricks_.emplace(key, std::make_shared<const SplitBrick>(std::move(*brick)));
      }
    }
  }
}

SplitVoxel ChildLevel::cell(int64_t x, int64_t y, int64_t z) const {
  const int64_t s = layout_.brick_size();
  const NodeKey key{uint32_t(depth_), uint32_t(x / s), uint32_t(y / s), uint32_t(z / s)};
  const auto it = bricks_.find(key);
  if (it == bricks_.end()) throw FormatError("internal: brick " + to_string(key) + " not resident");
  if (!it->second) return SplitVoxel::uniform(summaries_.at(key).min_value);
  const SplitBrick& b = *it->second;
  return b.voxel(b.index(int(x % s), int(y % s), int(z % s)));
}

void fill_inner_samples(const ChildLevel& children, const OctreeLayout& layout, const NodeKey& key,
                        const SplitParams& params, BrickSamples& samples) {
  const int per_cell = params.block_width / 2;  // grid samples per child cell per axis
  const Index3 child_cells = layout.cell_counts(children.depth());
  const int64_t span = int64_t(layout.brick_size()) * params.block_width;  // grid samples per node
  struct AxisSample {
    int64_t cell;
    float lo, hi;
  };
  const int e = samples.edge;
  auto axis_table = [&](uint32_t node, int64_t cells) {
    std::vector<AxisSample> t(std::size_t(e), AxisSample{0, 0.0f, 0.0f});
    for (int i = 0; i < e; ++i) {
      const int64_t g = std::clamp<int64_t>(int64_t(node) * span - params.overlap + i, 0,
                                            cells * per_cell - 1);
      const float lo = -0.5f + float(g % per_cell) / float(per_cell);
      t[std::size_t(i)] = {g / per_cell, lo, lo + 1.0f / float(per_cell)};
    }
    return t;
  };
  const auto xs = axis_table(key.x, child_cells.x);
  const auto ys = axis_table(key.y, child_cells.y);
  const auto zs = axis_table(key.z, child_cells.z);
  for (int z = 0; z < e; ++z) {
    for (int y = 0; y < e; ++y) {
      for (int x = 0; x < e; ++x) {
        const AxisSample& ax = xs[std::size_t(x)];
        const AxisSample& ay = ys[std::size_t(y)];
        const AxisSample& az = zs[std::size_t(z)];
        const SplitVoxel v = children.cell(ax.cell, ay.cell, az.cell);
        const float lo[3] = {ax.lo, ay.lo, az.lo}, hi[3] = {ax.hi, ay.hi, az.hi};
        samples.at(x, y, z) = dominant_value(v, lo, hi);
      }
    }
  }
}

}  // namespace svx
