#pragma once
// Node summaries (core/node_summary.h) as the cut needs them: read from the database on first
// use and kept, so a frame only touches the nodes its cut visits, and later frames (or a new
// transfer function) touch the disk not at all. Render thread only.
//
// Kept as the octree itself: an entry per node read, a node's eight children in consecutive
// entries, each entry holding the index of its first child. The cut walks down from the root by
// index (render/lod_cut.cpp), with no hashing and siblings side by side in memory.
//
// prefetch() reads the coarse depths in one pass before the first cut: looked up one by one,
// the 13 217 summaries of a 2048³ labels cut at 1920×1080 took 34 ms on an H200 host, the whole
// overrun of the first `--progressive` frame (41.99 ms against a 33 ms target; RENDERING.md).

#include <cstdint>
#include <utility>
#include <vector>

#include "core/node_key.h"
#include "core/node_summary.h"
#include "db/database_reader.h"

namespace svx::render {

class SummaryStore {
 public:
  // A node's entry; the root's is kRoot.
  using Ref = uint32_t;
  static constexpr Ref kRoot = 0;

  explicit SummaryStore(const DatabaseReader& reader);

  // nullptr when the database has no summary for the node (or it lies outside the volume).
  const NodeSummary* summary(Ref node) const {
    const Entry& e = entries_[node];
    return e.present ? &e.summary : nullptr;
  }
  // The entry of the node's first child (child c at the result + c); the eight are read from the
  // database on the first call. `key` is the node's own.
  Ref children(Ref node, const NodeKey& key);
  // Summaries read from the database so far (prefetched ones included).
  uint64_t reads() const { return reads_; }

  // Reads the summaries of depths 0, 1, … in one pass of a cursor over the node records (key
  // order: coarsest depth first), every depth whose nodes, added to those of the coarser ones,
  // number at most `max_nodes` (a full octree's count: the depth's node grid over the volume).
  // Lookups of those depths are then answered from memory, absent nodes included. Returns the
  // deepest depth read, -1 if none fits.
  int prefetch(uint64_t max_nodes);
  int prefetched_depth() const { return prefetched_depth_; }

 private:
  static constexpr Ref kUnread = 0xFFFFFFFFu;
  struct Entry {
    NodeSummary summary;
    bool present = false;
    Ref first_child = kUnread;
  };
  Entry read(const NodeKey& key);

  const DatabaseReader& reader_;
  std::vector<Entry> entries_;
  uint64_t reads_ = 0;
  // prefetch(): every stored summary of depths ≤ prefetched_depth_, in key order.
  std::vector<std::pair<NodeKey, NodeSummary>> prefetched_;
  int prefetched_depth_ = -1;
};

}  // namespace svx::render
