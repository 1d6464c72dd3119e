#include "pipeline/octree_builder.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <map>
#include <optional>

#include "core/error.h"
#include "pipeline/brick_samples.h"
#include "pipeline/brick_summary.h"
#include "pipeline/child_level.h"
#include "pipeline/sample_slab.h"

namespace svx {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct BuiltNode {
  NodeKey key;
  NodeSummary summary;
  std::optional<SplitBrick> brick;  // empty for constant nodes
};

// Keys of one brick layer of `depth`, in database order (y, then x).
std::vector<NodeKey> layer_keys(const OctreeLayout& layout, int depth, int64_t z) {
  const Index3 n = layout.node_counts(depth);
  std::vector<NodeKey> keys;
  keys.reserve(std::size_t(n.x * n.y));
  for (int64_t y = 0; y < n.y; ++y) {
    for (int64_t x = 0; x < n.x; ++x) {
      keys.push_back({uint32_t(depth), uint32_t(x), uint32_t(y), uint32_t(z)});
    }
  }
  return keys;
}

// Builds every node of a layer in parallel; `fill` writes a node's padded sample grid.
template <typename Fill>
std::vector<BuiltNode> build_layer(const std::vector<NodeKey>& keys, const OctreeLayout& layout,
                                   const BuildConfig& config, int value_bits, Fill fill) {
  std::vector<BuiltNode> built(keys.size());
  tbb::enumerable_thread_specific<BrickSamples> scratch(config.brick_size, config.split);
  tbb::parallel_for(std::size_t(0), keys.size(), [&](std::size_t i) {
    BrickSamples& samples = scratch.local();
    const NodeKey& key = keys[i];
    fill(key, samples);
    SplitBrick brick = construct_brick(samples, config.brick_size, config.split, config.value_kind);
    const Box3 cells = layout.cells_in_volume(key);
    const int64_t s = config.brick_size;
    const Index3 origin{key.x * s, key.y * s, key.z * s};
    built[i].key = key;
    built[i].summary = summarize_brick(brick, Box3{cells.lo - origin, cells.hi - origin}, value_bits);
    if (!built[i].summary.is_constant()) built[i].brick = std::move(brick);
  });
  return built;
}

void store_layer(std::vector<BuiltNode>& built, DatabaseWriter& database,
                 std::map<NodeKey, NodeSummary>& summaries, const OctreeLayout& layout,
                 LevelReport& level) {
  for (BuiltNode& node : built) {
    if (node.brick) {
      database.put_split_brick(node.key, *node.brick);
      ++level.stored_bricks;
    }
    database.put_node(node.key, node.summary);
    summaries.emplace(node.key, node.summary);
    ++level.nodes;
    level.cells += uint64_t(layout.cells_in_volume(node.key).volume());
    level.split_cells += node.summary.split_count;
  }
}

}  // namespace

DatabaseHeader make_database_header(const VolumeInfo& info, const BuildConfig& config) {
  config.validate();
  const ValueMapping mapping = ValueMapping::for_type(info.type, config.f32_range, config.f32_bits);
  const OctreeLayout layout(info.dims, config.split.block_width, config.brick_size);
  DatabaseHeader h;
  h.dims = info.dims;
  h.spacing = info.spacing;
  h.source_type = info.type;
  h.value_kind = config.value_kind;
  h.value_bits = uint8_t(mapping.value_bits);
  h.reconstruction = config.reconstruction;
  h.block_width = uint8_t(config.split.block_width);
  h.overlap = uint8_t(config.split.overlap);
  h.brick_size = uint16_t(config.brick_size);
  h.depth_count = uint8_t(layout.depth_count());
  h.value_offset = mapping.offset;
  h.value_scale = mapping.scale;
  return h;
}

BuildReport build_octree(const VolumeReader& reader, const BuildConfig& config,
                         DatabaseWriter& database, const ProgressCallback& progress) {
  config.validate();
  const auto start = Clock::now();
  const VolumeInfo& info = reader.info();
  const ValueMapping mapping = ValueMapping::for_type(info.type, config.f32_range, config.f32_bits);
  const OctreeLayout layout(info.dims, config.split.block_width, config.brick_size);
  const int value_bits = mapping.value_bits;

  BuildReport report;
  report.layout = layout;
  report.header = database.header();
  report.levels.resize(std::size_t(layout.depth_count()));
  report.histogram.assign(256, 0);
  report.voxels = uint64_t(info.dims.product());
  report.input_bytes = report.voxels * voxel_type_size(info.type);
  std::vector<std::map<NodeKey, NodeSummary>> summaries(std::size_t(layout.depth_count()));

  // Leaves: one input slab (the layer plus the overlap halo) per brick layer.
  const int leaf = layout.leaf_depth();
  const int64_t width = layout.node_width(leaf);
  const int64_t layers = layout.node_counts(leaf).z;
  LevelReport& leaves = report.levels[std::size_t(leaf)];
  leaves.depth = leaf;
  auto level_start = Clock::now();
  for (int64_t z = 0; z < layers; ++z) {
    const SampleSlab slab(reader, mapping, z * width - config.split.overlap,
                          (z + 1) * width + config.split.overlap);
    slab.add_to_histogram(z * width, (z + 1) * width, value_bits, report.histogram);
    auto built = build_layer(layer_keys(layout, leaf, z), layout, config, value_bits,
                             [&](const NodeKey& key, BrickSamples& samples) {
                               fill_leaf_samples(slab, layout, key, config.split, samples);
                             });
    store_layer(built, database, summaries[std::size_t(leaf)], layout, leaves);
    if (progress) progress(leaf, z + 1, layers);
  }
  leaves.seconds = seconds_since(level_start);

  // Inner levels, bottom-up. A parent layer z reads child layers 2z and 2z + 1 plus the
  // overlap, which reaches at most one child layer to either side (2M/N ≤ 2 ≤ S cells).
  for (int depth = leaf - 1; depth >= 0; --depth) {
    level_start = Clock::now();
    LevelReport& level = report.levels[std::size_t(depth)];
    level.depth = depth;
    ChildLevel children(layout, depth + 1, summaries[std::size_t(depth + 1)], database);
    const int64_t parent_layers = layout.node_counts(depth).z;
    for (int64_t z = 0; z < parent_layers; ++z) {
      children.load_layers(2 * z - 1, 2 * z + 3);
      auto built = build_layer(layer_keys(layout, depth, z), layout, config, value_bits,
                               [&](const NodeKey& key, BrickSamples& samples) {
                                 fill_inner_samples(children, layout, key, config.split, samples);
                               });
      store_layer(built, database, summaries[std::size_t(depth)], layout, level);
      if (progress) progress(depth, z + 1, parent_layers);
    }
    level.seconds = seconds_since(level_start);
    summaries[std::size_t(depth + 1)].clear();
  }
  report.seconds = seconds_since(start);
  return report;
}

}  // namespace svx
