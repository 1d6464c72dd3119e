#pragma once
// Small databases for the renderer tests, built from synth scenes through the real
// single-process build, or written directly for grid pyramids and huge sparse volumes; the
// scenes they share. The exact reference render is accuracy/analytic_render.h.

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "accuracy/analytic_render.h"
#include "accuracy/image_metrics.h"
#include "core/node_summary.h"
#include "db/database_writer.h"
#include "io/volume_reader.h"
#include "merge/octree_builder.h"
#include "partition/octree_layout.h"
#include "render/camera.h"
#include "render/vec_math.h"
#include "synth/scene.h"
#include "synth/volume_generator.h"
#include "tests/support/temp_dir.h"

namespace svx::render::testing {

using svx::testing::fresh_temp_dir;

namespace fs = std::filesystem;

// A label transfer function from (value, colour, extinction) entries, all visible.
inline TransferFunction labels_tf(
    std::vector<std::tuple<uint32_t, std::array<float, 3>, float>> entries) {
  TransferFunction tf;
  tf.kind = ValueKind::kLabel;
  for (const auto& [v, c, e] : entries) tf.labels.push_back({v, c, e, true});
  return tf;
}

using accuracy::analytic_render;
using accuracy::compare_to_reference;
using accuracy::ReferenceError;
using accuracy::ReferencePixel;

inline fs::path temp_dir(const std::string& name) {
  return fresh_temp_dir("render-" + name);
}

// 64³ voxels, one label sphere off the voxel grid: the ray-caster and stability tests' scene.
inline synth::Scene sphere_scene() {
  synth::Scene s;
  s.dims = {64, 64, 64};
  s.kind = ValueKind::kLabel;
  s.shapes.push_back({synth::Sphere{{31.3, 32.6, 30.9}, 20.2}, 1});
  return s;
}

// Scene → NRRD → svx::build_octree, as svx-build builds it: split voxels (N, M) or a nearest
// or linear grid pyramid (`reconstruction`; n and m unused), S-cell bricks, into DIR (made if
// absent) as v.nhdr + v.svxdb.
inline fs::path build_db(const synth::Scene& scene, const fs::path& dir, Reconstruction r, int n,
                         int m, int s) {
  fs::create_directories(dir);
  synth::GenerateOptions go;
  go.sync = false;
  go.threads = 2;
  const auto gen = synth::generate_volume(scene, (dir / "v.nhdr").string(), go);
  const auto reader = open_volume(gen.nhdr_path);
  BuildConfig c;
  c.value_kind = scene.kind;
  c.reconstruction = r;
  c.split.block_width = n;
  c.split.overlap = m;
  c.brick_size = s;
  const fs::path out = dir / "v.svxdb";
  DatabaseWriter w(out, make_database_header(reader->info(), c), true);
  build_octree(*reader, c, w);
  w.commit();
  return out;
}

inline fs::path build_split_db(const synth::Scene& scene, const fs::path& dir, int n, int m,
                               int s) {
  return build_db(scene, dir, Reconstruction::kSplit, n, m, s);
}

// The nearest or linear grid pyramid of `scene` with G-cell bricks, by the same builder.
inline fs::path build_grid_db(const synth::Scene& scene, const fs::path& dir, int g,
                              Reconstruction r) {
  const BuildConfig defaults;  // N and M do not apply to a grid pyramid
  return build_db(scene, dir, r, defaults.split.block_width, defaults.split.overlap, g);
}

// 64³ voxels, two labels: a box (1) and a sphere (2) that overlap it, both off the voxel grid.
// The streaming and interop tests' scene.
inline synth::Scene two_label_scene() {
  synth::Scene s;
  s.dims = {64, 64, 64};
  s.kind = ValueKind::kLabel;
  s.shapes.push_back({synth::Box{{4.5, 6.2, 5.1}, {40.4, 30.3, 58.6}}, 1});
  s.shapes.push_back({synth::Sphere{{40.1, 40.7, 30.2}, 18.3}, 2});
  return s;
}

// A huge, sparse split database written directly: one cube of label 1, `box_lo` + box_width³
// voxels, that is exactly one node of the depth whose node width is box_width (stored as a
// constant summary) and is aligned with the cells of every coarser level, so every level
// renders it exactly. Only the path from the root to that node is stored (one brick and
// summary per depth, constant-0 summaries for the path's siblings inside the volume);
// everything else is absent. `h` gives dims, N = block_width, S = brick_size and depth_count.
inline void write_sparse_box_db(const fs::path& out, const DatabaseHeader& h,
                                const std::array<uint32_t, 3>& box_lo, uint32_t box_width) {
  DatabaseWriter w(out, h, true);
  NodeSummary zero;
  zero.add(0, 8);
  zero.flags = NodeSummary::kConstant;
  NodeSummary one;
  one.add(1, 8);
  one.flags = NodeSummary::kConstant;
  auto inside = [&](int64_t x, int64_t y, int64_t z) {
    return x < h.dims.x && y < h.dims.y && z < h.dims.z;
  };
  const int s = h.brick_size;
  for (uint32_t d = 0; d < h.depth_count; ++d) {
    const uint32_t nw = uint32_t(h.node_width(d));
    const NodeKey key{d, box_lo[0] / nw, box_lo[1] / nw, box_lo[2] / nw};
    const bool box_node = nw == box_width;
    if (box_node) {
      w.put_node(key, one);
    } else {
      SplitBrick b(s);
      NodeSummary sum;
      const uint32_t cw = nw / uint32_t(s);
      for (int z = 0; z < s; ++z)
        for (int y = 0; y < s; ++y)
          for (int x = 0; x < s; ++x) {
            const uint32_t p[3] = {key.x * nw + uint32_t(x) * cw, key.y * nw + uint32_t(y) * cw,
                                   key.z * nw + uint32_t(z) * cw};
            bool in = true;
            for (int a = 0; a < 3; ++a)
              in =
                  in && p[a] >= box_lo[std::size_t(a)] && p[a] < box_lo[std::size_t(a)] + box_width;
            const uint16_t v = in ? 1 : 0;
            b.set(b.index(x, y, z), 0, v, v);
            if (inside(p[0], p[1], p[2])) sum.add(v, 8);
          }
      w.put_split_brick(key, b);
      w.put_node(key, sum);
    }
    if (d > 0) {
      const NodeKey parent = key.parent();
      for (unsigned i = 0; i < 8; ++i) {
        const NodeKey sib = parent.child(i);
        if (!(sib == key) && inside(int64_t(sib.x) * nw, int64_t(sib.y) * nw, int64_t(sib.z) * nw))
          w.put_node(sib, zero);
      }
    }
    if (box_node) break;
  }
  w.commit();
}

}  // namespace svx::render::testing
