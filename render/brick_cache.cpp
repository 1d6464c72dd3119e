#include "render/brick_cache.h"

namespace svx::render {

BrickCache::BrickCache(uint32_t slots) : entries_(slots) {
  for (uint32_t s = 0; s < slots; ++s) {
    order_.push_back(s);
    entries_[s].position = std::prev(order_.end());
  }
}

std::optional<uint32_t> BrickCache::find(const NodeKey& key) const {
  const auto it = map_.find(key);
  if (it == map_.end()) return std::nullopt;
  return it->second;
}

void BrickCache::touch(uint32_t slot, uint64_t frame) {
  Entry& e = entries_[slot];
  e.frame = frame;
  order_.splice(order_.begin(), order_, e.position);
}

std::optional<uint32_t> BrickCache::insert(const NodeKey& key, uint64_t frame) {
  if (order_.empty()) return std::nullopt;
  const uint32_t slot = order_.back();
  Entry& e = entries_[slot];
  if (e.used && e.frame == frame) return std::nullopt;
  if (e.used) {
    map_.erase(e.key);
    ++evictions_;
  }
  e.key = key;
  e.used = true;
  ++inserts_;
  map_[key] = slot;
  touch(slot, frame);
  return slot;
}

}  // namespace svx::render
