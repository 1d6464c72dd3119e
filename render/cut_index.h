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

#include "core/host_device.h"

namespace svx::render {

enum CutNodeKind : uint32_t {
  kInner = 0,
  kEmpty = 1,
  kConstant = 2,
  kBrick = 3,
};

struct CutNode {
  uint32_t kind = kEmpty;
  uint32_t first_child = 0;  // kInner
  uint32_t value = 0;        // kConstant: the value; kBrick: the cache slot
  uint32_t brick_depth = 0;  // kBrick: the node whose cells the slot holds
  uint32_t bx = 0, by = 0, bz = 0;
};

}  // namespace svx::render
