#include "pipeline/unit_builder.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <optional>

#include "db/record_bytes.h"
#include "pipeline/brick_samples.h"
#include "pipeline/brick_summary.h"
#include "pipeline/grid_reduce.h"

namespace svx {
namespace {

bool is_split(const BuildContext& c) {
  return c.header.reconstruction == Reconstruction::kSplit;
}

// One node's finished records.
struct BuiltNode {
  NodeKey key;
  NodeSummary summary;
  std::vector<uint8_t> brick_record;  // empty for constant nodes
};

// The node's cells inside the volume, in brick-local coordinates.
Box3 local_cells(const OctreeLayout& layout, const NodeKey& key) {
  const Box3 cells = layout.cells_in_volume(key);
  const int64_t s = layout.brick_size();
  const Index3 origin{int64_t(key.x) * s, int64_t(key.y) * s, int64_t(key.z) * s};
  return {cells.lo - origin, cells.hi - origin};
}

// Summarises the node's own cells, widened by its children's subtrees (inner nodes): a node is
// constant — and stores no brick — only when its whole subtree is.
template <typename Brick>
BuiltNode finish(const BuildContext& c, const NodeKey& key, const Brick& brick,
                 const ChildLevel* children = nullptr) {
  BuiltNode node;
  node.key = key;
  node.summary = summarize_brick(brick, local_cells(c.plan.layout(), key), c.header.value_bits);
  if (children != nullptr) {
    const OctreeLayout& layout = c.plan.layout();
    const int64_t s = layout.brick_size();
    const Index3 cells = layout.cell_counts(children->depth());
    for (unsigned k = 0; k < 8; ++k) {
      const NodeKey child = key.child(k);
      if (int64_t(child.x) * s >= cells.x || int64_t(child.y) * s >= cells.y ||
          int64_t(child.z) * s >= cells.z) {
        continue;  // outside the volume
      }
      node.summary.cover(
          children->node(int64_t(child.x) * s, int64_t(child.y) * s, int64_t(child.z) * s).summary);
    }
    if (node.summary.min_value != node.summary.max_value)
      node.summary.flags &= ~NodeSummary::kConstant;
  }
  if (!node.summary.is_constant()) {
    if constexpr (std::is_same_v<Brick, SplitBrick>) {
      node.brick_record = encode_split_brick_record(brick, c.header.value_bits);
    } else {
      node.brick_record = encode_grid_brick_record(brick, c.header.value_bits);
    }
  }
  return node;
}

UnitFile assemble(const WorkUnit& unit, std::vector<BuiltNode>& nodes) {
  UnitFile file;
  file.unit = unit;
  for (BuiltNode& n : nodes) {
    if (!n.brick_record.empty())
      file.records.push_back({n.key, RecordKind::kBrick, std::move(n.brick_record)});
    file.records.push_back({n.key, RecordKind::kNode, encode_node_record(n.summary)});
  }
  return file;
}

NodeKey unit_key(const WorkUnit& unit, int64_t x) {
  return {uint32_t(unit.depth), uint32_t(x), uint32_t(unit.y), uint32_t(unit.z)};
}

// One padded sample grid per thread, reused from node to node of a unit.
using Scratch = tbb::enumerable_thread_specific<std::optional<BrickSamples>>;

// Runs f on this thread's sample grid, in an isolated region. Filling and constructing a brick
// run nested parallel loops; a thread that waits for one of them may meanwhile run other tasks,
// and without isolation those include other nodes of the enclosing loop, which would take the
// same grid while this node still reads it. That made 16-thread builds differ from 1-thread
// builds on a 16-core host (tests/stability: StabilityRenderDatabase).
template <typename F>
void with_scratch(Scratch& scratch, int brick_size, const SplitParams& params, F&& f) {
  tbb::this_task_arena::isolate([&] {
    auto& local = scratch.local();
    if (!local) local.emplace(brick_size, params);
    f(*local);
  });
}

}  // namespace

Box3 leaf_input_box(const BuildContext& c, const WorkUnit& unit) {
  const OctreeLayout& layout = c.plan.layout();
  const int64_t w = layout.node_width(unit.depth);
  const int64_t m = is_split(c) ? c.config.split.overlap : 0;
  return intersect(Box3{{unit.x_begin * w - m, unit.y * w - m, unit.z * w - m},
                        {unit.x_end * w + m, (unit.y + 1) * w + m, (unit.z + 1) * w + m}},
                   Box3{{0, 0, 0}, layout.dims()});
}

UnitFile build_leaf_unit(const VolumeReader& reader, const BuildContext& c, const WorkUnit& unit) {
  const OctreeLayout& layout = c.plan.layout();
  const Index3 dims = layout.dims();
  const int64_t w = layout.node_width(unit.depth);
  const int64_t m = is_split(c) ? c.config.split.overlap : 0;
  const Box3 box = leaf_input_box(c, unit);
  // Reused across units: a fresh multi-megabyte buffer per unit costs page faults and zeroing.
  thread_local std::vector<uint16_t> sample_buffer;
  thread_local std::vector<std::byte> raw_buffer;
  const std::size_t count = std::size_t(box.volume());
  const std::size_t raw_bytes = count * voxel_type_size(reader.info().type);
  if (sample_buffer.size() < count) sample_buffer.resize(count);
  if (raw_buffer.size() < raw_bytes) raw_buffer.resize(raw_bytes);
  const std::span<uint16_t> samples(sample_buffer.data(), count);
  reader.read_box(box, std::span(raw_buffer.data(), raw_bytes));
  map_to_samples(c.mapping, std::span<const std::byte>(raw_buffer.data(), raw_bytes), samples);
  const Index3 extent = box.size();
  // Copies the cube of `edge` samples starting at global voxel `start` (clamped to the volume's
  // faces) into `out` (x fastest); per-axis index tables keep the clamping out of the inner loop.
  auto copy_cube = [&](Index3 start, int edge, uint16_t* out) {
    thread_local std::vector<std::size_t> xs, ys, zs;
    xs.resize(std::size_t(edge));
    ys.resize(std::size_t(edge));
    zs.resize(std::size_t(edge));
    for (int i = 0; i < edge; ++i) {
      xs[std::size_t(i)] = std::size_t(std::clamp<int64_t>(start.x + i, 0, dims.x - 1) - box.lo.x);
      ys[std::size_t(i)] = std::size_t(std::clamp<int64_t>(start.y + i, 0, dims.y - 1) - box.lo.y) *
                           std::size_t(extent.x);
      zs[std::size_t(i)] = std::size_t(std::clamp<int64_t>(start.z + i, 0, dims.z - 1) - box.lo.z) *
                           std::size_t(extent.x) * std::size_t(extent.y);
    }
    const bool inside_x = start.x >= 0 && start.x + edge <= dims.x;
    for (int z = 0; z < edge; ++z) {
      for (int y = 0; y < edge; ++y) {
        const uint16_t* row = samples.data() + zs[std::size_t(z)] + ys[std::size_t(y)];
        if (inside_x) {
          std::copy_n(row + xs[0], edge, out);
        } else {
          for (int x = 0; x < edge; ++x) out[x] = row[xs[std::size_t(x)]];
        }
        out += edge;
      }
    }
  };

  std::vector<BuiltNode> nodes(std::size_t(unit.width()));
  const int s = layout.brick_size();
  const SplitParams params = c.config.construction(true, c.header.spacing);
  Scratch scratch;
  tbb::parallel_for(int64_t(0), unit.width(), [&](int64_t i) {
    const NodeKey key = unit_key(unit, unit.x_begin + i);
    const Index3 origin{int64_t(key.x) * w, int64_t(key.y) * w, int64_t(key.z) * w};
    if (!is_split(c)) {
      GridBrick brick(s);
      copy_cube(origin, s, brick.values().data());
      nodes[std::size_t(i)] = finish(c, key, brick);
      return;
    }
    with_scratch(scratch, s, params, [&](BrickSamples& bs) {
      copy_cube(Index3{origin.x - m, origin.y - m, origin.z - m}, bs.edge, bs.values.data());
      nodes[std::size_t(i)] = finish(c, key, construct_brick(bs, s, params, c.config.value_kind));
    });
  });
  UnitFile out = assemble(unit, nodes);

  // The unit's own voxels (not the halo) in the value histogram.
  out.histogram.assign(256, 0);
  const int shift = c.header.value_bits <= 8 ? 0 : 8;
  const Box3 own = intersect(Box3{{unit.x_begin * w, unit.y * w, unit.z * w},
                                  {unit.x_end * w, (unit.y + 1) * w, (unit.z + 1) * w}},
                             Box3{{0, 0, 0}, dims});
  for (int64_t z = own.lo.z; z < own.hi.z; ++z) {
    for (int64_t y = own.lo.y; y < own.hi.y; ++y) {
      const uint16_t* row =
          samples.data() + std::size_t(own.lo.x - box.lo.x) +
          std::size_t(extent.x) *
              (std::size_t(y - box.lo.y) + std::size_t(extent.y) * std::size_t(z - box.lo.z));
      for (int64_t x = 0; x < own.hi.x - own.lo.x; ++x) ++out.histogram[row[x] >> shift];
    }
  }
  if (c.config.value_kind == ValueKind::kLabel) {
    // Exact per-value counts: the label set the metadata records (docs/FORMAT.md §7).
    thread_local std::vector<uint64_t> counts;
    counts.assign(std::size_t(1) << c.header.value_bits, 0);
    for (int64_t z = own.lo.z; z < own.hi.z; ++z) {
      for (int64_t y = own.lo.y; y < own.hi.y; ++y) {
        const uint16_t* row =
            samples.data() + std::size_t(own.lo.x - box.lo.x) +
            std::size_t(extent.x) *
                (std::size_t(y - box.lo.y) + std::size_t(extent.y) * std::size_t(z - box.lo.z));
        for (int64_t x = 0; x < own.hi.x - own.lo.x; ++x) ++counts[row[x]];
      }
    }
    for (std::size_t v = 0; v < counts.size(); ++v) {
      if (counts[v] != 0) out.label_counts.emplace_back(uint16_t(v), counts[v]);
    }
  }
  return out;
}

UnitFile build_inner_unit(const ChildLevel& children, const BuildContext& c, const WorkUnit& unit) {
  const OctreeLayout& layout = c.plan.layout();
  const int s = layout.brick_size();
  const Index3 child_cells = layout.cell_counts(unit.depth + 1);
  std::vector<BuiltNode> nodes(std::size_t(unit.width()));
  Scratch scratch;
  tbb::parallel_for(int64_t(0), unit.width(), [&](int64_t i) {
    const NodeKey key = unit_key(unit, unit.x_begin + i);
    if (!is_split(c)) {
      // A parent node covers exactly its 2×2×2 children: resolve them once, not per cell.
      GridBrick brick(s);
      const Index3 origin{int64_t(key.x) * s, int64_t(key.y) * s, int64_t(key.z) * s};
      const ChildLevel::Node* child[8] = {};
      for (int k = 0; k < 8; ++k) {
        const int64_t cx = std::min(2 * origin.x + (k & 1) * s, child_cells.x - 1);
        const int64_t cy = std::min(2 * origin.y + ((k >> 1) & 1) * s, child_cells.y - 1);
        const int64_t cz = std::min(2 * origin.z + ((k >> 2) & 1) * s, child_cells.z - 1);
        child[k] = &children.node(cx, cy, cz);
      }
      auto child_value = [&](int64_t cx, int64_t cy, int64_t cz) {  // global child cell
        const int64_t lx = cx - 2 * origin.x, ly = cy - 2 * origin.y, lz = cz - 2 * origin.z;
        const int k = int(lx >= s) | int(ly >= s) << 1 | int(lz >= s) << 2;
        return child[k]->grid_value(
            std::size_t(lx % s) +
            std::size_t(s) * (std::size_t(ly % s) + std::size_t(s) * std::size_t(lz % s)));
      };
      tbb::parallel_for(0, s, [&](int z) {
        uint16_t values[8];
        for (int y = 0; y < s; ++y) {
          for (int x = 0; x < s; ++x) {
            int count = 0;
            for (int k = 0; k < 8; ++k) {
              const int64_t cx = 2 * (origin.x + x) + (k & 1),
                            cy = 2 * (origin.y + y) + ((k >> 1) & 1),
                            cz = 2 * (origin.z + z) + ((k >> 2) & 1);
              if (cx < child_cells.x && cy < child_cells.y && cz < child_cells.z) {
                values[count++] = child_value(cx, cy, cz);
              }
            }
            // Cells past the volume clamp to the nearest cell inside, like the split build.
            brick.values()[brick.index(x, y, z)] =
                count > 0
                    ? reduce_children(values, count, c.header.reconstruction, c.config.value_kind)
                    : child_value(std::min(2 * (origin.x + x), child_cells.x - 1),
                                  std::min(2 * (origin.y + y), child_cells.y - 1),
                                  std::min(2 * (origin.z + z), child_cells.z - 1));
          }
        }
      });
      nodes[std::size_t(i)] = finish(c, key, brick, &children);
      return;
    }
    SplitParams params = c.config.construction(false, c.header.spacing);
    // Labels are never averaged: the mean of two labels is a label that is not there.
    if (c.config.value_kind == ValueKind::kLabel) params.inner_resample = InnerResample::kDominant;
    with_scratch(scratch, s, params, [&](BrickSamples& bs) {
      fill_inner_samples(children, layout, key, params, bs);
      nodes[std::size_t(i)] =
          finish(c, key, construct_brick(bs, s, params, c.config.value_kind), &children);
    });
  });
  return assemble(unit, nodes);
}

}  // namespace svx
