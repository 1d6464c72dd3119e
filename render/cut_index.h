#pragma once
// The compact per-frame index of the octree cut that the traversal walks (ARCHITECTURE §4): a
// flattened octree, POD, rebuilt on the CPU each frame and uploaded as one array.
//
// Node 0 is the root. An inner node's eight children are contiguous at first_child + i, child
// index bit 0 = x, bit 1 = y, bit 2 = z (core/node_key.h), and a child the octree does not have
// (outside the volume) is an kEmpty leaf. A leaf is
//   kEmpty     — nothing to draw: outside the volume, outside the view frustum, or every value
//                it holds is transparent under the current transfer function;
//   kConstant  — one value over the whole node (constant node, no brick): one segment;
//   kBrick     — cells of a resident brick in cache slot `slot`. The brick is the node's own or,
//                while that one is still loading, its nearest resident ancestor's
//                (brick_depth/bx/by/bz say which node's cells the slot holds); the traversal
//                clips to the leaf's box either way, so a coarse stand-in covers exactly the
//                region it replaces.

#include <cstdint>
#include <type_traits>

#include "core/host_device.h"

namespace svx::render {

enum CutNodeKind : uint32_t {
  kInner = 0,
  kEmpty = 1,
  kConstant = 2,
  kBrick = 3,
};

// 32 bytes, no padding, copied byte for byte to the device:
struct CutNode {
  uint32_t kind = kEmpty;    // 4B (0)  CutNodeKind
  uint32_t first_child = 0;  // 4B (4)  kInner: index of the first of 8 contiguous children
  uint32_t value = 0;        // 4B (8)  kConstant: the node's value
  uint32_t slot = 0;         // 4B (12) kBrick: the brick pool slot
  uint32_t brick_depth = 0;  // 4B (16) kBrick: the node whose cells the slot holds (an
  uint32_t bx = 0;           // 4B (20)   ancestor's when a resident stand-in is drawn)
  uint32_t by = 0;           // 4B (24)
  uint32_t bz = 0;           // 4B (28)
};
static_assert(sizeof(CutNode) == 32 && alignof(CutNode) == 4);
static_assert(std::is_trivially_copyable_v<CutNode> && std::is_standard_layout_v<CutNode>);

}  // namespace svx::render
