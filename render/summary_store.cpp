#include "render/summary_store.h"

#include <algorithm>

namespace svx::render {

SummaryStore::SummaryStore(const DatabaseReader& reader) : reader_(reader) {
  entries_.push_back(read(NodeKey{0, 0, 0, 0}));
}

SummaryStore::Entry SummaryStore::read(const NodeKey& key) {
  Entry e;
  // Nodes outside the volume (the octree is a cube) have no record: not looked up.
  const DatabaseHeader& h = reader_.header();
  const int64_t w = h.node_width(key.depth);
  if (int64_t(key.x) * w >= h.dims.x || int64_t(key.y) * w >= h.dims.y ||
      int64_t(key.z) * w >= h.dims.z)
    return e;
  if (int(key.depth) <= prefetched_depth_) {
    const auto it =
        std::lower_bound(prefetched_.begin(), prefetched_.end(), key,
                         [](const auto& entry, const NodeKey& k) { return entry.first < k; });
    if (it != prefetched_.end() && it->first == key) {
      e.summary = it->second;
      e.present = true;
    }
    return e;
  }
  ++reads_;
  if (std::optional<NodeSummary> s = reader_.node(key)) {
    e.summary = *s;
    e.present = true;
  }
  return e;
}

int SummaryStore::prefetch(uint64_t max_nodes) {
  const DatabaseHeader& h = reader_.header();
  int depth = -1;
  uint64_t nodes = 0;
  for (uint32_t d = 0; d < h.depth_count; ++d) {
    const int64_t w = h.node_width(d);
    nodes += uint64_t((h.dims.x + w - 1) / w) * uint64_t((h.dims.y + w - 1) / w) *
             uint64_t((h.dims.z + w - 1) / w);
    if (nodes > max_nodes) break;
    depth = int(d);
  }
  if (depth <= prefetched_depth_) return prefetched_depth_;
  prefetched_.clear();
  reader_.visit_nodes([&](const NodeKey& key, const NodeSummary& s) {
    if (int(key.depth) > depth) return false;
    prefetched_.emplace_back(key, s);
    return true;
  });
  reads_ += prefetched_.size();
  prefetched_depth_ = depth;
  return depth;
}

SummaryStore::Ref SummaryStore::children(Ref node, const NodeKey& key) {
  if (entries_[node].first_child == kUnread) {
    const Ref first = Ref(entries_.size());
    for (unsigned c = 0; c < 8; ++c) entries_.push_back(read(key.child(c)));
    entries_[node].first_child = first;
  }
  return entries_[node].first_child;
}

}  // namespace svx::render
