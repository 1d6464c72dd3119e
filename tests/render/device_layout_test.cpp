// The structs the device reads (render/cut_index.h, render/frame_view.h, render/vec_math.h):
// sizes and field offsets pinned, so host and device code, and the per-frame uploads, agree on
// every byte. The headers static_assert the properties; this test names the offsets.

#include <gtest/gtest.h>

#include <cstddef>

#include "render/frame_view.h"

namespace svx::render {
namespace {

TEST(DeviceLayout, CutNodeIsEightPackedWords) {
  EXPECT_EQ(sizeof(CutNode), 32u);
  EXPECT_EQ(offsetof(CutNode, kind), 0u);
  EXPECT_EQ(offsetof(CutNode, first_child), 4u);
  EXPECT_EQ(offsetof(CutNode, value), 8u);
  EXPECT_EQ(offsetof(CutNode, slot), 12u);
  EXPECT_EQ(offsetof(CutNode, brick_depth), 16u);
  EXPECT_EQ(offsetof(CutNode, bx), 20u);
  EXPECT_EQ(offsetof(CutNode, by), 24u);
  EXPECT_EQ(offsetof(CutNode, bz), 28u);
}

TEST(DeviceLayout, VectorsAndPixels) {
  EXPECT_EQ(sizeof(Float3), 12u);
  EXPECT_EQ(offsetof(Float3, z), 8u);
  EXPECT_EQ(sizeof(Rgba), 16u);
  EXPECT_EQ(offsetof(Rgba, a), 12u);
  EXPECT_EQ(sizeof(Ray), 24u);
}

TEST(DeviceLayout, FrameViewIsPlainData) {
  EXPECT_TRUE(std::is_trivially_copyable_v<FrameView>);
  EXPECT_TRUE(std::is_trivially_copyable_v<CameraView>);
  // Five pool pointers, the per-slot cell and macro-cell counts, the macro cells per edge.
  EXPECT_EQ(offsetof(BrickPoolView, cells_per_slot), 5 * sizeof(void*));
  EXPECT_EQ(offsetof(BrickPoolView, range_edge), 5 * sizeof(void*) + 16);
  EXPECT_EQ(sizeof(BrickPoolView), 5 * sizeof(void*) + 24);
  EXPECT_EQ(offsetof(TransferView, size), 2 * sizeof(void*));
  EXPECT_EQ(sizeof(TransferView), 3 * sizeof(void*));
  EXPECT_EQ(offsetof(CameraView, width), 48u);
}

}  // namespace
}  // namespace svx::render
