// The LRU slot policy of render/brick_cache.h: lookups, least-recently-used eviction, and the
// rule that a slot the current frame uses is never handed out again in that frame.

#include "render/brick_cache.h"

#include <gtest/gtest.h>

#include <set>

namespace svx::render {
namespace {

NodeKey key(uint32_t i) {
  return NodeKey{3, i, 0, 0};
}

TEST(BrickCache, FillsEverySlotOnceBeforeEvicting) {
  BrickCache cache(4);
  std::set<uint32_t> slots;
  for (uint32_t i = 0; i < 4; ++i) {
    const auto s = cache.insert(key(i), 1);
    ASSERT_TRUE(s.has_value());
    slots.insert(*s);
  }
  EXPECT_EQ(slots.size(), 4u);
  EXPECT_EQ(cache.resident(), 4u);
  EXPECT_EQ(cache.evictions(), 0u);
  for (uint32_t i = 0; i < 4; ++i) EXPECT_TRUE(cache.find(key(i)).has_value());
  EXPECT_FALSE(cache.find(key(9)).has_value());
}

TEST(BrickCache, EvictsTheLeastRecentlyUsedSlot) {
  BrickCache cache(3);
  const uint32_t a = *cache.insert(key(0), 1);
  const uint32_t b = *cache.insert(key(1), 1);
  const uint32_t c = *cache.insert(key(2), 1);
  // Frame 2 uses 0 and 2, so 1 is the least recently used.
  cache.touch(a, 2);
  cache.touch(c, 2);
  const auto s = cache.insert(key(3), 2);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(*s, b);
  EXPECT_FALSE(cache.find(key(1)).has_value());
  EXPECT_EQ(cache.find(key(3)), b);
  EXPECT_EQ(cache.evictions(), 1u);
  EXPECT_EQ(cache.resident(), 3u);
}

TEST(BrickCache, NeverEvictsASlotTheCurrentFrameUses) {
  BrickCache cache(2);
  ASSERT_TRUE(cache.insert(key(0), 5));
  ASSERT_TRUE(cache.insert(key(1), 5));
  EXPECT_FALSE(cache.insert(key(2), 5).has_value());  // both slots drawn by frame 5
  EXPECT_EQ(cache.evictions(), 0u);
  EXPECT_TRUE(cache.find(key(0)) && cache.find(key(1)));
  // The next frame may reuse them.
  EXPECT_TRUE(cache.insert(key(2), 6).has_value());
  EXPECT_EQ(cache.evictions(), 1u);
}

TEST(BrickCache, FindDoesNotChangeTheOrder) {
  BrickCache cache(2);
  const uint32_t a = *cache.insert(key(0), 1);
  ASSERT_TRUE(cache.insert(key(1), 2));
  for (int i = 0; i < 10; ++i) EXPECT_EQ(cache.find(key(0)), a);
  EXPECT_EQ(cache.insert(key(2), 3), a);  // key 0 is still the least recently touched
}

TEST(BrickCache, NoSlotsMeansNoInsert) {
  BrickCache cache(0);
  EXPECT_FALSE(cache.insert(key(0), 1).has_value());
  EXPECT_EQ(cache.slots(), 0u);
}

}  // namespace
}  // namespace svx::render
