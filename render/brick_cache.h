#pragma once
// The LRU brick cache (ARCHITECTURE §4): which node's brick sits in which slot of the backend's
// brick pool (device memory for CUDA, host memory for the CPU backend). The pool itself belongs to
// the backend; this class only decides slots, so one policy serves both.
//
// Every slot a frame uses is touched with the frame number; eviction takes the least recently
// used slot not touched by the current frame, so nothing the frame draws is ever evicted under
// it. insert() reports failure instead when every slot is in use by this frame (the cut is
// limited to the slot count, so that only happens to progressive stand-ins).

#include <cstdint>
#include <list>
#include <optional>
#include <unordered_map>
#include <vector>

#include "core/node_key.h"

namespace svx::render {

class BrickCache {
 public:
  explicit BrickCache(uint32_t slots);

  uint32_t slots() const { return uint32_t(entries_.size()); }
  uint32_t resident() const { return uint32_t(map_.size()); }
  uint64_t evictions() const { return evictions_; }
  // Bricks inserted so far: equal counts, the same keys in the same slots.
  uint64_t changes() const { return inserts_; }

  // The slot holding `key`'s brick, or nullopt. Does not touch.
  std::optional<uint32_t> find(const NodeKey& key) const;
  // Marks the slot used by `frame` (most recently used).
  void touch(uint32_t slot, uint64_t frame);
  // A slot for `key` (evicting the least recently used one not used by `frame`), touched by
  // `frame`; nullopt when every slot is used by `frame`. `key` must not be resident.
  std::optional<uint32_t> insert(const NodeKey& key, uint64_t frame);

 private:
  struct Entry {
    NodeKey key;
    bool used = false;
    uint64_t frame = 0;
    std::list<uint32_t>::iterator position;
  };
  std::vector<Entry> entries_;
  std::list<uint32_t> order_;  // most recently used first
  std::unordered_map<NodeKey, uint32_t, NodeKeyHash> map_;
  uint64_t evictions_ = 0;
  uint64_t inserts_ = 0;
};

}  // namespace svx::render
