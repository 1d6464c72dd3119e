#pragma once
// Everything one frame's rays read, as POD with raw pointers into the backend's memory (host
// memory for the CPU backend, device memory for CUDA). No virtual functions, no owning types:
// the same struct is passed by value to the CUDA kernel and to the TBB loop.

#include <cstdint>
#include <type_traits>

#include "render/camera.h"
#include "render/cut_index.h"
#include "render/effects.h"
#include "render/vec_math.h"

namespace svx::render {

enum class Mode : uint32_t {
  kSplit = 0,      // split-voxel bricks, DDA over cells, plane-split segments
  kNearest = 1,    // grid bricks, DDA over cells, constant values
  kTrilinear = 2,  // grid bricks, fixed-step trilinear sampling
};

// The octree's geometry in world units (voxels × spacing).
struct VolumeGeometry {
  Float3 spacing{1.0f, 1.0f, 1.0f};
  Float3 extent{1.0f, 1.0f, 1.0f};  // dims × spacing: rays are clipped to [0, extent]
  int brick_size = 32;              // S (split) or G (grid): cells per brick edge
  int depth_count = 1;
  int block_width = 2;  // voxels per leaf cell edge (1 for grids)

  // Voxels per cell edge at `depth`, as float (exact: powers of two times N).
  SVX_INLINE float cell_voxels(uint32_t depth) const {
    return float(block_width) * float(1u << (uint32_t(depth_count - 1) - depth));
  }
  SVX_INLINE float node_voxels(uint32_t depth) const {
    return cell_voxels(depth) * float(brick_size);
  }
};

// The brick pool: `slots` bricks of S³ cells, slot-major. Split bricks keep the on-disk
// structure of arrays (plane code u32, F u16, B u16: 8 bytes a cell, planes decoded per visit);
// grid bricks one u16 a cell. Both keep the (min, max) of each 4³ macro cell
// (render/macro_ranges.h: range_edge³ pairs a slot) for empty-space skipping.
struct BrickPoolView {
  const uint32_t* plane_codes = nullptr;
  const uint16_t* front = nullptr;
  const uint16_t* back = nullptr;
  const uint16_t* grid = nullptr;
  const uint16_t* macro_ranges = nullptr;
  uint64_t cells_per_slot = 0;
  uint64_t ranges_per_slot = 0;  // range_edge³
  uint32_t range_edge = 0;       // macro cells per brick edge, ⌈S / 4⌉
};

// Transfer function as a table over sample values: colour (r, g, b) and extinction (a) per
// world unit. 256 entries for 8-bit data, 65536 for 16-bit. visible_below[v] (size + 1 entries)
// counts the entries below v whose extinction is > 0, so [lo, hi] is wholly transparent when
// visible_below[hi + 1] == visible_below[lo].
struct TransferView {
  const Rgba* table = nullptr;
  const uint32_t* visible_below = nullptr;
  uint32_t size = 0;
};

struct RenderParams {
  Mode mode = Mode::kSplit;
  float opacity_cutoff = 0.99f;  // early ray termination
  float step_cells = 0.5f;       // trilinear step, in cells of the leaf's depth
  Lighting lighting;
};

// Per-ray counters, written per pixel when the pointer is set.
struct RayCounters {
  uint32_t dda_steps = 0;  // cells (split/nearest) or samples (trilinear) read: those in
                           // transparent macro cells are stepped over, not counted
  uint32_t leaves = 0;     // cut leaves entered
};

// A frame's counters summed over its rays (what the stats report), reduced where the rays ran:
// the per-ray counters never leave the device.
struct RayTotals {
  uint64_t dda_steps = 0;
  uint64_t leaves = 0;
};

struct FrameView {
  CameraView camera;
  VolumeGeometry geometry;
  RenderParams params;
  const CutNode* nodes = nullptr;
  uint32_t node_count = 0;
  BrickPoolView pool;
  TransferView tf;
  Rgba* image = nullptr;            // width × height, row 0 at the top
  RayCounters* counters = nullptr;  // optional, width × height
};

// Pixels are enumerated tile by tile (8 × 8) so neighbouring work items trace neighbouring
// rays on both backends (cache lines on the CPU, warp coherence on the GPU).
inline constexpr int kTile = 8;
SVX_INLINE uint64_t work_items(int width, int height) {
  const uint64_t tx = uint64_t((width + kTile - 1) / kTile);
  const uint64_t ty = uint64_t((height + kTile - 1) / kTile);
  return tx * ty * uint64_t(kTile * kTile);
}
SVX_INLINE bool pixel_of(uint64_t item, int width, int height, int& px, int& py) {
  const uint64_t tiles_x = uint64_t((width + kTile - 1) / kTile);
  const uint64_t tile = item / uint64_t(kTile * kTile);
  const int within = int(item % uint64_t(kTile * kTile));
  px = int(tile % tiles_x) * kTile + within % kTile;
  py = int(tile / tiles_x) * kTile + within / kTile;
  return px < width && py < height;
}

// The device reads every struct above by value or through raw pointers: plain bytes, no
// vtables, no owning members, the same layout in host and device code (device_layout_test).
static_assert(std::is_trivially_copyable_v<VolumeGeometry> &&
              std::is_standard_layout_v<VolumeGeometry>);
static_assert(std::is_trivially_copyable_v<BrickPoolView> &&
              std::is_standard_layout_v<BrickPoolView>);
static_assert(std::is_trivially_copyable_v<TransferView> &&
              std::is_standard_layout_v<TransferView>);
static_assert(std::is_trivially_copyable_v<RenderParams> &&
              std::is_standard_layout_v<RenderParams>);
static_assert(std::is_trivially_copyable_v<RayCounters> && sizeof(RayCounters) == 8);
static_assert(std::is_trivially_copyable_v<RayTotals> && sizeof(RayTotals) == 16);
static_assert(std::is_trivially_copyable_v<FrameView> && std::is_standard_layout_v<FrameView>);
static_assert(sizeof(Rgba) == 16 && sizeof(Float3) == 12);

}  // namespace svx::render
