#pragma once
// Node summaries (core/node_summary.h) as the cut needs them: read from the database on first
// use and kept, so a frame only touches the nodes its cut visits, and later frames (or a new
// transfer function) touch the disk not at all. Render thread only.

#include <cstdint>
#include <optional>
#include <unordered_map>

#include "core/node_key.h"
#include "core/node_summary.h"
#include "db/database_reader.h"

namespace svx::render {

struct NodeKeyHash {
  std::size_t operator()(const NodeKey& k) const {
    uint64_t h = uint64_t(k.depth) * 0x9E3779B97F4A7C15ull;
    h ^= uint64_t(k.x) + 0x7F4A7C15ull + (h << 6) + (h >> 2);
    h ^= uint64_t(k.y) + 0x85EBCA6Bull + (h << 6) + (h >> 2);
    h ^= uint64_t(k.z) + 0xC2B2AE35ull + (h << 6) + (h >> 2);
    return std::size_t(h);
  }
};

class SummaryStore {
 public:
  explicit SummaryStore(const DatabaseReader& reader) : reader_(reader) {}
  // nullptr when the database has no summary for the node (outside the volume).
  const NodeSummary* find(const NodeKey& key) {
    auto it = cache_.find(key);
    if (it == cache_.end()) it = cache_.emplace(key, reader_.node(key)).first;
    return it->second ? &*it->second : nullptr;
  }
  uint64_t reads() const { return cache_.size(); }

 private:
  const DatabaseReader& reader_;
  std::unordered_map<NodeKey, std::optional<NodeSummary>, NodeKeyHash> cache_;
};

}  // namespace svx::render
