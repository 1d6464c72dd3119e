#include "render/summary_store.h"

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
  ++reads_;
  if (std::optional<NodeSummary> s = reader_.node(key)) {
    e.summary = *s;
    e.present = true;
  }
  return e;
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
