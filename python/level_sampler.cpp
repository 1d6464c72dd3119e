#include "python/level_sampler.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

#include "core/error.h"

namespace svx::python {
namespace {

std::string box_text(const Box3& b) {
  return fmt::format("[{}, {}) x [{}, {}) x [{}, {})", b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z,
                     b.hi.z);
}

// The value of a node without a brick: its own summary's if constant, else the nearest
// constant ancestor's.
uint16_t constant_value(const DatabaseReader& db, const NodeKey& key) {
  for (uint32_t up = 0; up <= key.depth; ++up) {
    const NodeKey k{key.depth - up, key.x >> up, key.y >> up, key.z >> up};
    const std::optional<NodeSummary> s = db.node(k);
    if (!s) continue;
    if (s->is_constant()) return s->min_value;
    if (up > 0) break;  // a non-constant ancestor must have stored the node
    throw FormatError(describe(db.path().string(),
                               fmt::format("node ({}, {}, {}, {}) is not constant but has no brick",
                                           k.depth, k.x, k.y, k.z)));
  }
  throw FormatError(describe(db.path().string(),
                             fmt::format("node ({}, {}, {}, {}) has no record and no constant "
                                         "ancestor",
                                         key.depth, key.x, key.y, key.z)));
}

}  // namespace

Index3 level_dims(const DatabaseHeader& h, int level) {
  const int64_t w = int64_t(1) << level;
  return ceil_div(h.dims, w);
}

template <typename T>
void read_level_box(const DatabaseReader& db, int level, const Box3& box, std::span<T> dst) {
  const DatabaseHeader& h = db.header();
  if (level < 0 || level >= int(h.depth_count)) {
    throw InputError(describe(
        db.path().string(),
        fmt::format("level {} does not exist (levels 0 to {})", level, int(h.depth_count) - 1)));
  }
  const Index3 dims = level_dims(h, level);
  const Index3 s = box.size();
  if (s.x < 0 || s.y < 0 || s.z < 0 || !Box3{{0, 0, 0}, dims}.contains(box)) {
    throw InputError(
        describe(db.path().string(), fmt::format("box {} is outside level {} ({} x {} x {} voxels)",
                                                 box_text(box), level, dims.x, dims.y, dims.z)));
  }
  if (dst.size() != uint64_t(box.volume())) {
    throw std::invalid_argument("read_level_box: destination size differs from the box");
  }
  if (box.empty()) return;
  const OctreeLayout layout(h.dims, h.block_width, h.brick_size);
  const uint32_t depth = uint32_t(layout.leaf_depth() - level);
  const bool split = h.reconstruction == Reconstruction::kSplit;
  const int64_t n = split ? h.block_width : 1;  // level voxels per cell edge
  const int64_t S = h.brick_size;
  const int64_t w = n * S;  // level voxels per node edge
  std::vector<NodeKey> keys;
  for (int64_t z = box.lo.z / w; z * w < box.hi.z; ++z)
    for (int64_t y = box.lo.y / w; y * w < box.hi.y; ++y)
      for (int64_t x = box.lo.x / w; x * w < box.hi.x; ++x)
        keys.push_back({depth, uint32_t(x), uint32_t(y), uint32_t(z)});

  // Block-local centre coordinate of voxel j of a cell.
  std::vector<float> q(static_cast<std::size_t>(n));
  for (int64_t j = 0; j < n; ++j) q[std::size_t(j)] = (float(j) + 0.5f) / float(n) - 0.5f;

  tbb::parallel_for(std::size_t(0), keys.size(), [&](std::size_t k) {
    const NodeKey& key = keys[k];
    const Index3 origin{int64_t(key.x) * w, int64_t(key.y) * w, int64_t(key.z) * w};
    const Box3 part{
        {std::max(box.lo.x, origin.x), std::max(box.lo.y, origin.y), std::max(box.lo.z, origin.z)},
        {std::min(box.hi.x, origin.x + w), std::min(box.hi.y, origin.y + w),
         std::min(box.hi.z, origin.z + w)}};
    auto out = [&](int64_t x, int64_t y, int64_t z) -> T& {
      return dst[std::size_t(((z - box.lo.z) * s.y + (y - box.lo.y)) * s.x + (x - box.lo.x))];
    };
    std::optional<SplitBrick> sb;
    std::optional<GridBrick> gb;
    if (split) {
      sb = db.split_brick(key);
    } else {
      gb = db.grid_brick(key);
    }
    if (!sb && !gb) {
      const uint16_t v = constant_value(db, key);
      for (int64_t z = part.lo.z; z < part.hi.z; ++z)
        for (int64_t y = part.lo.y; y < part.hi.y; ++y)
          std::fill_n(&out(part.lo.x, y, z), part.hi.x - part.lo.x, T(v));
      return;
    }
    if (gb) {
      for (int64_t z = part.lo.z; z < part.hi.z; ++z)
        for (int64_t y = part.lo.y; y < part.hi.y; ++y)
          for (int64_t x = part.lo.x; x < part.hi.x; ++x)
            out(x, y, z) =
                T(gb->values()[gb->index(int(x - origin.x), int(y - origin.y), int(z - origin.z))]);
      return;
    }
    // Split: decode each cell the part touches once, then evaluate its voxels.
    const Box3 cells{
        {(part.lo.x - origin.x) / n, (part.lo.y - origin.y) / n, (part.lo.z - origin.z) / n},
        {(part.hi.x - origin.x + n - 1) / n, (part.hi.y - origin.y + n - 1) / n,
         (part.hi.z - origin.z + n - 1) / n}};
    for (int64_t cz = cells.lo.z; cz < cells.hi.z; ++cz)
      for (int64_t cy = cells.lo.y; cy < cells.hi.y; ++cy)
        for (int64_t cx = cells.lo.x; cx < cells.hi.x; ++cx) {
          const SplitVoxel v = sb->voxel(sb->index(int(cx), int(cy), int(cz)));
          const Index3 c0{origin.x + cx * n, origin.y + cy * n, origin.z + cz * n};
          const int64_t x0 = std::max(part.lo.x, c0.x), x1 = std::min(part.hi.x, c0.x + n);
          const int64_t y0 = std::max(part.lo.y, c0.y), y1 = std::min(part.hi.y, c0.y + n);
          const int64_t z0 = std::max(part.lo.z, c0.z), z1 = std::min(part.hi.z, c0.z + n);
          for (int64_t z = z0; z < z1; ++z)
            for (int64_t y = y0; y < y1; ++y) {
              T* row = &out(x0, y, z);
              if (v.is_uniform()) {
                std::fill_n(row, x1 - x0, T(v.front));
                continue;
              }
              const float qz = q[std::size_t(z - c0.z)], qy = q[std::size_t(y - c0.y)];
              for (int64_t x = x0; x < x1; ++x) {
                *row++ = T(v.sharp_value(q[std::size_t(x - c0.x)], qy, qz));
              }
            }
        }
  });
}

template void read_level_box<uint8_t>(const DatabaseReader&, int, const Box3&, std::span<uint8_t>);
template void read_level_box<uint16_t>(const DatabaseReader&, int, const Box3&,
                                       std::span<uint16_t>);

}  // namespace svx::python
