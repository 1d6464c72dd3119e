// Empty-space skipping (render/macro_ranges.h, render/ray_caster.h): the macro-cell ranges hold
// every value a lookup can read, and skipping transparent macro cells changes no bit of any
// pixel, in the trilinear march and in the cell walk of split and nearest bricks. The reference
// walk is the same code with a visible-entry count that never reports a transparent range
// (every entry counted visible), so nothing is skipped.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <utility>
#include <vector>

#include "core/plane_codec.h"
#include "render/macro_ranges.h"
#include "render/ray_caster.h"

namespace svx::render {
namespace {

TEST(GridRanges, EachMacroCellHoldsTheCellsItsLookupsRead) {
  for (int s : {1, 3, 4, 5, 8, 13}) {
    std::mt19937 rng{uint32_t(s)};
    std::vector<uint16_t> values(std::size_t(s) * s * s);
    for (auto& v : values) v = uint16_t(rng() % 65536u);
    const int e = range_edge(s);
    EXPECT_EQ(e, (s + 3) / 4);
    std::vector<uint16_t> ranges(std::size_t(2) * e * e * e);
    grid_ranges(values.data(), s, ranges.data());
    for (int mz = 0; mz < e; ++mz)
      for (int my = 0; my < e; ++my)
        for (int mx = 0; mx < e; ++mx) {
          uint16_t lo = 0xffff, hi = 0;
          for (int z = 4 * mz; z <= std::min(4 * mz + 4, s - 1); ++z)
            for (int y = 4 * my; y <= std::min(4 * my + 4, s - 1); ++y)
              for (int x = 4 * mx; x <= std::min(4 * mx + 4, s - 1); ++x) {
                const uint16_t v = values[(std::size_t(z) * s + y) * s + x];
                lo = std::min(lo, v);
                hi = std::max(hi, v);
              }
          const std::size_t m = (std::size_t(mz) * e + my) * e + mx;
          EXPECT_EQ(ranges[2 * m], lo) << "s " << s << " macro " << m;
          EXPECT_EQ(ranges[2 * m + 1], hi) << "s " << s << " macro " << m;
        }
  }
}

// One grid brick of S = 13 (the last macro cell is partial) with a dim noise floor, two bright
// blobs and single bright cells; the transfer function hides the floor and 0 but not 1 (a
// constant macro cell of zeros is transparent, one reaching 1 is not), so most macro cells are
// skipped.
struct Scene {
  static constexpr std::array<std::array<float, 3>, 2> kBlobs{{{3, 4, 9}, {10, 10, 2}}};
  static constexpr std::array<std::array<int, 3>, 6> kSparks{
      {{4, 6, 6}, {6, 4, 6}, {6, 6, 4}, {8, 2, 10}, {12, 12, 12}, {0, 12, 5}}};
  int s = 13;
  std::vector<uint16_t> grid, ranges;
  // The split brick: F the grid's value, B its +x neighbour's, split by one tilted plane.
  std::vector<uint16_t> back, split_ranges_;
  std::vector<uint32_t> codes;
  std::vector<Rgba> table;
  std::vector<uint32_t> visible_below, all_visible;
  CutNode leaf;

  Scene() {
    std::mt19937 rng(7);
    grid.resize(std::size_t(s) * s * s);
    for (int z = 0; z < s; ++z)
      for (int y = 0; y < s; ++y)
        for (int x = 0; x < s; ++x) {
          // The floor (3..39) in the lower half, exact zeros above: both kinds of macro cell.
          float v = z < 6 ? float(3u + rng() % 37u) : 0.0f;
          for (const auto& c : kBlobs) {
            const float dx = float(x) - c[0], dy = float(y) - c[1], dz = float(z) - c[2];
            v += 220.0f * std::exp(-(dx * dx + dy * dy + dz * dz) / 3.0f);
          }
          grid[(std::size_t(z) * s + y) * s + x] = uint16_t(std::min(v, 255.0f));
        }
    // Single bright cells on macro-cell borders (index 4m + 4 is read from two macro cells) and
    // at the brick's last cells: a range one cell short along any axis misses them.
    for (const auto& c : kSparks)
      grid[(std::size_t(c[2]) * s + std::size_t(c[1])) * s + std::size_t(c[0])] = 250;
    const std::size_t e3 = std::size_t(range_edge(s)) * range_edge(s) * range_edge(s);
    ranges.resize(2 * e3);
    grid_ranges(grid.data(), s, ranges.data());
    back.resize(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i)
      back[i] = grid[i % std::size_t(s) + 1 < std::size_t(s) ? i + 1 : i];
    codes.assign(grid.size(), encode_plane(Plane{0.48f, -0.6f, 0.64f, 0.1f}));
    split_ranges_.resize(2 * e3);
    split_ranges(grid.data(), back.data(), s, split_ranges_.data());
    table.resize(256);
    for (int v = 0; v < 256; ++v)
      table[v] = v == 1 || v >= 90 ? Rgba{1.0f, 0.6f, 0.2f, 0.02f * float(v > 89 ? v - 89 : 3)}
                                   : Rgba{0.3f, 0.3f, 0.3f, 0.0f};
    visible_below.assign(257, 0);
    all_visible.assign(257, 0);
    for (int v = 0; v < 256; ++v) {
      visible_below[v + 1] = visible_below[v] + (table[v].a > 0.0f ? 1u : 0u);
      all_visible[v + 1] = uint32_t(v + 1);
    }
    leaf.kind = kBrick;
  }

  FrameView view(const CameraView& cam, Mode mode, bool skipping) const {
    FrameView v;
    v.camera = cam;
    v.geometry.spacing = {1.0f, 1.0f, 1.0f};
    v.geometry.extent = {float(s), float(s), float(s)};
    v.geometry.brick_size = s;
    v.geometry.depth_count = 1;
    v.geometry.block_width = 1;
    v.params.mode = mode;
    v.params.step_cells = 0.37f;
    v.nodes = &leaf;
    v.node_count = 1;
    if (mode == Mode::kSplit) {
      v.pool.plane_codes = codes.data();
      v.pool.front = grid.data();
      v.pool.back = back.data();
      v.pool.macro_ranges = split_ranges_.data();
    } else {
      v.pool.grid = grid.data();
      v.pool.macro_ranges = ranges.data();
    }
    v.pool.cells_per_slot = grid.size();
    v.pool.ranges_per_slot = ranges.size() / 2;
    v.pool.range_edge = uint32_t(range_edge(s));
    v.tf = {table.data(), skipping ? visible_below.data() : all_visible.data(), 256u};
    return v;
  }
};

// Renders the view with and without skipping; returns the samples or cells read by each.
template <uint32_t E>
std::pair<uint64_t, uint64_t> expect_identical(const Scene& scene, const CameraView& cam,
                                               Mode mode) {
  const FrameView skip = scene.view(cam, mode, true), walk = scene.view(cam, mode, false);
  int lit = 0;
  uint64_t read_skip = 0, read_walk = 0;
  for (int py = 0; py < cam.height; ++py)
    for (int px = 0; px < cam.width; ++px) {
      RayCounters cs, cw;
      const Rgba a = trace_ray<E>(skip, skip.camera.ray(px, py), cs);
      const Rgba b = trace_ray<E>(walk, walk.camera.ray(px, py), cw);
      EXPECT_EQ(std::memcmp(&a, &b, sizeof(Rgba)), 0)
          << "mode " << int(mode) << " pixel " << px << "," << py;
      if (std::memcmp(&a, &b, sizeof(Rgba)) != 0) return {0, 0};
      EXPECT_LE(cs.dda_steps, cw.dda_steps);
      EXPECT_EQ(cs.leaves, cw.leaves);
      read_skip += cs.dda_steps;
      read_walk += cw.dda_steps;
      lit += a.a > 0.0f ? 1 : 0;
    }
  // The scene is not empty from this view (the comparison would be vacuous).
  EXPECT_GT(lit, 25) << "eye " << cam.eye.x << "," << cam.eye.y << "," << cam.eye.z;
  return {read_skip, read_walk};
}

TEST(EmptySpaceSkipping, ChangesNoBitOfAnyPixelInEveryMode) {
  const Scene scene;
  const float c = 6.5f;
  const CameraView views[] = {
      make_camera({-20, -14, 25}, {c, c, c}, {0, 0, 1}, 40, 48, 40),
      make_camera({c, c, -30}, {c, c, c}, {0, 1, 0}, 30, 33, 33),                 // along +z
      make_camera({40, c + 0.25f, c}, {c, c + 0.25f, c}, {0, 0, 1}, 30, 33, 33),  // along −x
      make_camera({4, 4, 4}, {12, 9, 11}, {0, 0, 1}, 70, 40, 40),        // inside the brick
      make_camera({c, -30, 4.5f}, {c, c, 4.5f}, {0, 0, 1}, 20, 32, 32),  // on a macro face
  };
  for (Mode mode : {Mode::kTrilinear, Mode::kNearest, Mode::kSplit}) {
    uint64_t read_skip = 0, read_walk = 0;
    for (const CameraView& cam : views) {
      for (auto [a, b] : {expect_identical<0>(scene, cam, mode),
                          expect_identical<kShading | kSpecular>(scene, cam, mode),
                          expect_identical<kShading | kFog | kBoundary>(scene, cam, mode)}) {
        read_skip += a;
        read_walk += b;
      }
    }
    // Skipping happened: well under the walk's reads (most of the brick is transparent).
    EXPECT_LT(double(read_skip), 0.8 * double(read_walk)) << "mode " << int(mode);
    std::printf("[measured] mode %d: %llu of %llu reads with skipping\n", int(mode),
                (unsigned long long)read_skip, (unsigned long long)read_walk);
  }
}

// Rays along the diagonals of the macro-cell grid cross two or three macro-cell borders at the
// same exit time (the cell walk's ties: the lower axis first): exact ties, since the borders'
// distances are small integers plus one half and the direction's components are equal.
TEST(EmptySpaceSkipping, RaysCrossingMacroBordersTogetherAreUnchanged) {
  const Scene scene;
  const CameraView cam = make_camera({-20, -14, 25}, {6.5f, 6.5f, 6.5f}, {0, 0, 1}, 40, 8, 8);
  int checked = 0;
  for (Mode mode : {Mode::kTrilinear, Mode::kNearest, Mode::kSplit}) {
    const FrameView skip = scene.view(cam, mode, true), walk = scene.view(cam, mode, false);
    for (float sx : {1.0f, -1.0f})
      for (float sy : {1.0f, -1.0f})
        for (float sz : {0.0f, 1.0f, -1.0f})
          for (float o = -5.5f; o <= 5.5f; o += 1.0f) {
            const float n = 1.0f / std::sqrt(sx * sx + sy * sy + sz * sz);
            const Float3 dir{sx * n, sy * n, sz * n};
            // Start outside, on the line through (6.5 + o, 6.5, 6.5 ∓ o): the borders x = 4i,
            // y = 4j (and z = 4k) are met at equal t for many (i, j, k).
            const Float3 through{6.5f + o, 6.5f, sz == 0.0f ? 4.0f + 0.5f * o : 6.5f - o};
            const Ray ray{through - dir * 30.0f, dir};
            RayCounters cs, cw;
            const Rgba a = trace_ray<kShading>(skip, ray, cs);
            const Rgba b = trace_ray<kShading>(walk, ray, cw);
            EXPECT_EQ(std::memcmp(&a, &b, sizeof(Rgba)), 0)
                << "mode " << int(mode) << " dir " << sx << "," << sy << "," << sz << " o " << o;
            checked += a.a > 0.0f ? 1 : 0;
          }
  }
  EXPECT_GT(checked, 20);  // rays that met visible values
}

}  // namespace
}  // namespace svx::render
