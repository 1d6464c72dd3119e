#pragma once
// The view-dependent octree cut (ARCHITECTURE §4, paper §5), chosen on the CPU each frame.
//
// A node of depth d is refined while the projected size of its cells exceeds the pixel
// tolerance: cell_world_width(d) · focal_px / distance(eye, nearest point of the node's box)
// (a camera inside the box: distance 0, always refined), down to the leaves. Nodes are refined
// largest projected cell first, and a refinement that would need more bricks than the brick
// budget (the cache's slot count) is refused, so the cut always fits the cache: a database far
// larger than the cache renders at the finest level the budget affords (stats say so).
//
// Nodes that cannot contribute never enter the cut as bricks: nodes outside the volume, outside
// the view frustum, or whose summary (range and occupancy bins) holds only values the *current*
// transfer function makes transparent become kEmpty leaves; constant nodes (no brick record)
// become kConstant leaves carrying their value. Summaries are read lazily from the database
// and kept for the session (render/summary_store.h), so changing the transfer function re-cuts
// without reading a brick.

#include <cstdint>
#include <vector>

#include "core/node_key.h"
#include "db/database_header.h"
#include "render/camera.h"
#include "render/cut_index.h"
#include "render/frame_view.h"
#include "render/summary_store.h"
#include "render/transfer_function.h"

namespace svx::render {

struct CutSettings {
  float pixel_tolerance = 1.0f;
  uint32_t max_bricks = 1u << 30;  // brick-bearing leaves allowed (cache slots)
  // Refine no node deeper than this (fixed-level renders for accuracy studies; with
  // pixel_tolerance 0 the cut is exactly this level wherever the level has bricks).
  uint32_t max_depth = 0xFFFFFFFFu;
  // Also refine constant nodes whose children have summaries (a constant inner node — uniform
  // at its level — can have non-constant descendants: dominant values / modes of thin
  // structures). Off by default: the cut then keeps every constant node as a leaf.
  bool refine_constant = false;
  bool frustum_cull = true;

  bool operator==(const CutSettings&) const = default;
};

// Settings that cut exactly at octree depth `depth` (0 = root, depth_count − 1 = leaves, as
// `svx info` lists the levels) wherever that depth has nodes: max_depth = depth, pixel
// tolerance 0, constant nodes refined too, so no coarser node stands in for what the level
// stores. svx-render --level / render.level and svx-view --level use it; the budget still
// applies (stats.budget_limited says when the level did not fit the cache).
void force_level(CutSettings& settings, uint32_t depth);
// InputError unless 0 ≤ level < header.depth_count, naming `what` (e.g. "--level").
uint32_t checked_level(int level, const DatabaseHeader& header, const char* what);

struct CutStats {
  uint64_t nodes = 0;  // entries of the flattened index
  uint64_t brick_leaves = 0;
  uint64_t constant_leaves = 0;
  uint64_t empty_leaves = 0;  // outside the volume, culled, or transparent
  uint64_t transparent = 0;   // of which: skipped by the transfer function
  uint64_t culled = 0;        // of which: outside the view frustum
  int max_depth = 0;
  bool budget_limited = false;  // a wanted refinement did not fit the brick budget
  double seconds = 0.0;
};

struct LodCut {
  // The flattened index; kBrick leaves name their own node (brick_depth, bx, by, bz) and have
  // no slot yet: the renderer assigns slots (or a resident ancestor) before upload.
  std::vector<CutNode> nodes;
  std::vector<uint32_t> brick_leaves;  // indices into nodes, coarse first
  CutStats stats;

  // select_cut's working memory, kept with the cut so that a cut chosen again into the same
  // LodCut (the renderer's, every frame) allocates nothing once the vectors have grown.
  struct FrontierItem {
    float size;  // projected cell size, pixels
    uint32_t index;
    bool operator<(const FrontierItem& o) const {
      return size < o.size || (size == o.size && index > o.index);
    }
  };
  struct Scratch {
    std::vector<NodeKey> keys;                 // parallel to nodes
    std::vector<SummaryStore::Ref> summaries;  // parallel to nodes: the node's summary entry
    std::vector<uint8_t> hidden;  // parallel to nodes: kEmpty only because transparent here
    std::vector<FrontierItem> frontier;
    std::vector<uint32_t> depth_starts;
    std::vector<uint32_t> by_depth;
  } scratch;
};

// World geometry of a database's octree (spacing, extent, brick layout).
VolumeGeometry volume_geometry(const DatabaseHeader& header);

// Chooses the cut into `cut` (its previous contents replaced, its memory reused).
void select_cut(SummaryStore& summaries, const DatabaseHeader& header, const CameraView& camera,
                const TransferTable& tf, const CutSettings& settings, LodCut& cut);
inline LodCut select_cut(SummaryStore& summaries, const DatabaseHeader& header,
                         const CameraView& camera, const TransferTable& tf,
                         const CutSettings& settings) {
  LodCut cut;
  select_cut(summaries, header, camera, tf, settings, cut);
  return cut;
}

}  // namespace svx::render
