#include "pipeline/child_level.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

#include "core/dominant_value.h"
#include "core/error.h"
#include "db/record_bytes.h"
#include "pipeline/brick_samples.h"

namespace svx {

ChildLevel::ChildLevel(const BuildPlan& plan, const DatabaseHeader& header,
                       const WorkDirectory& work, int depth)
    : plan_(plan), header_(header), work_(work), depth_(depth) {}

void ChildLevel::load_unit(const WorkUnit& unit, int64_t x_lo, int64_t x_hi) {
  const UnitFile file = work_.load_unit(unit);
  for (std::size_t i = 0; i < file.records.size(); ++i) {
    const UnitRecord& rec = file.records[i];
    if (rec.kind != RecordKind::kNode) continue;
    if (int64_t(rec.key.x) < x_lo || int64_t(rec.key.x) > x_hi || nodes_.contains(rec.key))
      continue;
    Node n;
    const bool has_brick = i > 0 && file.records[i - 1].kind == RecordKind::kBrick &&
                           file.records[i - 1].key == rec.key;
    n.summary = decode_node_record(rec.bytes);
    if (!has_brick) {
      n.constant = n.summary.min_value;
    } else if (header_.reconstruction == Reconstruction::kSplit) {
      n.split = std::make_shared<const SplitBrick>(
          decode_split_brick_record(file.records[i - 1].bytes, header_));
    } else {
      n.grid = std::make_shared<const GridBrick>(
          decode_grid_brick_record(file.records[i - 1].bytes, header_));
    }
    nodes_.emplace(rec.key, std::move(n));
  }
}

ChildLevel::Reach ChildLevel::reach_of(const WorkUnit& parent) const {
  const Index3 n = plan_.layout().node_counts(depth_);
  // Children 2·(parent) and 2·(parent)+1, plus one node either side for the overlap.
  const int64_t reach = header_.inner_overlap > 0 ? 1 : 0;
  return Reach{std::max<int64_t>(0, 2 * parent.x_begin - reach),
               std::min(n.x - 1, 2 * parent.x_end - 1 + reach),
               std::max<int64_t>(0, 2 * parent.y - reach),
               std::min(n.y - 1, 2 * parent.y + 1 + reach),
               std::max<int64_t>(0, 2 * parent.z - reach),
               std::min(n.z - 1, 2 * parent.z + 1 + reach)};
}

std::vector<WorkUnit> ChildLevel::units_for(const WorkUnit& parent) const {
  const Index3 n = plan_.layout().node_counts(depth_);
  const Reach r = reach_of(parent);
  const int64_t tile = plan_.tile_width();
  std::vector<WorkUnit> units;
  for (int64_t z = r.z_lo; z <= r.z_hi; ++z) {
    for (int64_t y = r.y_lo; y <= r.y_hi; ++y) {
      for (int64_t x0 = (r.x_lo / tile) * tile; x0 <= r.x_hi; x0 += tile)
        units.push_back(WorkUnit{depth_, z, y, x0, std::min(n.x, x0 + tile)});
    }
  }
  return units;
}

void ChildLevel::prepare_for(const WorkUnit& parent) {
  const Index3 n = plan_.layout().node_counts(depth_);
  // Named copies, not a structured binding: clang before 16 cannot capture one in a lambda.
  const Reach r = reach_of(parent);
  const int64_t x_lo = r.x_lo, x_hi = r.x_hi, y_lo = r.y_lo, y_hi = r.y_hi, z_lo = r.z_lo,
                z_hi = r.z_hi;
  std::erase_if(nodes_, [&](const auto& e) {
    const NodeKey& k = e.first;
    return int64_t(k.x) < x_lo || int64_t(k.x) > x_hi || int64_t(k.y) < y_lo ||
           int64_t(k.y) > y_hi || int64_t(k.z) < z_lo || int64_t(k.z) > z_hi;
  });
  const int64_t tile = plan_.tile_width();
  for (int64_t z = z_lo; z <= z_hi; ++z) {
    for (int64_t y = y_lo; y <= y_hi; ++y) {
      for (int64_t x0 = (x_lo / tile) * tile; x0 <= x_hi; x0 += tile) {
        bool complete = true;
        for (int64_t x = std::max(x0, x_lo); x <= std::min(x_hi, x0 + tile - 1); ++x) {
          complete &=
              nodes_.contains(NodeKey{uint32_t(depth_), uint32_t(x), uint32_t(y), uint32_t(z)});
        }
        if (complete) continue;
        load_unit(WorkUnit{depth_, z, y, x0, std::min(n.x, x0 + tile)}, x_lo, x_hi);
      }
    }
  }
}

const ChildLevel::Node& ChildLevel::node(int64_t x, int64_t y, int64_t z) const {
  const int64_t s = plan_.layout().brick_size();
  const NodeKey key{uint32_t(depth_), uint32_t(x / s), uint32_t(y / s), uint32_t(z / s)};
  const auto it = nodes_.find(key);
  if (it == nodes_.end()) throw Error("internal: node " + to_string(key) + " not resident");
  return it->second;
}

SplitVoxel ChildLevel::split_cell(int64_t x, int64_t y, int64_t z) const {
  const int64_t s = plan_.layout().brick_size();
  const Node& n = node(x, y, z);
  if (!n.split) return SplitVoxel::uniform(n.constant);
  return n.split->voxel(n.split->index(int(x % s), int(y % s), int(z % s)));
}

uint16_t ChildLevel::grid_value(int64_t x, int64_t y, int64_t z) const {
  const int64_t s = plan_.layout().brick_size();
  const Node& n = node(x, y, z);
  if (!n.grid) return n.constant;
  return n.grid->values()[n.grid->index(int(x % s), int(y % s), int(z % s))];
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
      const int64_t g =
          std::clamp<int64_t>(int64_t(node) * span - params.overlap + i, 0, cells * per_cell - 1);
      const float lo = -0.5f + float(g % per_cell) / float(per_cell);
      t[std::size_t(i)] = {g / per_cell, lo, lo + 1.0f / float(per_cell)};
    }
    return t;
  };
  const auto xs = axis_table(key.x, child_cells.x);
  const auto ys = axis_table(key.y, child_cells.y);
  const auto zs = axis_table(key.z, child_cells.z);
  const int64_t s = layout.brick_size();
  tbb::parallel_for(0, e, [&](int z) {
    const AxisSample& az = zs[std::size_t(z)];
    for (int y = 0; y < e; ++y) {
      const AxisSample& ay = ys[std::size_t(y)];
      // Consecutive samples along x mostly share a child node and often a child cell.
      int64_t cached_cell = -1;
      SplitVoxel v;
      for (int x = 0; x < e; ++x) {
        const AxisSample& ax = xs[std::size_t(x)];
        if (ax.cell != cached_cell) {
          cached_cell = ax.cell;
          const ChildLevel::Node& n = children.node(ax.cell, ay.cell, az.cell);
          v = n.split ? n.split->voxel(
                            n.split->index(int(ax.cell % s), int(ay.cell % s), int(az.cell % s)))
                      : SplitVoxel::uniform(n.constant);
        }
        const float lo[3] = {ax.lo, ay.lo, az.lo}, hi[3] = {ax.hi, ay.hi, az.hi};
        samples.at(x, y, z) = params.inner_resample == InnerResample::kMean
                                  ? covered_mean_value(v, lo, hi)
                                  : dominant_value(v, lo, hi);
      }
    }
  });
}

}  // namespace svx
