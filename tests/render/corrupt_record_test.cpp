// A corrupt brick record is never a silent wrong image (issue 14): the frame says it is not
// complete, names the record and why, and draws the nearest resident ancestor's brick instead —
// its pixels are checked too (an earlier renderer drew the stand-in from a stale cache slot).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "render/renderer.h"
#include "tests/db/database_test_support.h"
#include "tests/support/render_databases.h"

namespace svx::render {
namespace {

using namespace svx::render::testing;

FrameStats frame(Renderer& r, float tol, std::vector<Rgba>& img, bool wait) {
  FrameSettings fs;
  fs.camera = make_camera({-50, -40, 100}, {32, 32, 32}, {0, 0, 1}, 40, 64, 64);
  fs.cut.pixel_tolerance = tol;
  fs.params.mode = r.default_mode();
  fs.wait_complete = wait;
  return r.render(fs, img);
}

TEST(CorruptRecord, IsReportedWithKeyAndReasonAndDrawnFromItsAncestor) {
  const fs::path dir = temp_dir("corrupt");
  const fs::path db = build_split_db(two_label_scene(), dir, 2, 2, 8);
  uint32_t leaf = 0;
  {
    Renderer probe(db, {});
    leaf = probe.header().depth_count - 1;
  }
  ASSERT_GE(leaf, 1u);
  // Flip one payload byte of every brick record below the root.
  int corrupted = 0;
  for (uint32_t d = 1; d <= leaf; ++d)
    for (uint32_t z = 0; z < (1u << d); ++z)
      for (uint32_t y = 0; y < (1u << d); ++y)
        for (uint32_t x = 0; x < (1u << d); ++x) {
          const auto key = test::brick_key(NodeKey{d, x, y, z});
          if (test::raw_record(db, key).empty()) continue;
          test::edit_record(db, key, [](std::vector<uint8_t>& r) {
            r[r.size() / 2] ^= 0x40;
            return true;
          });
          ++corrupted;
        }
  ASSERT_GT(corrupted, 0);

  Renderer r(db, {});
  r.set_transfer_function(labels_tf({{1, {1, 0, 0}, 0.2f}, {2, {0, 0, 1}, 0.2f}}));
  std::vector<Rgba> image;
  const FrameStats coarse = frame(r, 1e6f, image, true);  // the root only: intact
  EXPECT_EQ(coarse.cut.max_depth, 0);
  EXPECT_TRUE(coarse.complete);
  EXPECT_EQ(coarse.broken, 0u);
  const std::vector<Rgba> root_image = image;
  const FrameStats fine = frame(r, 0.25f, image, true);
  // The stand-in's pixels: every finer brick is broken, so the fine frame draws the root's brick
  // over each leaf's part of the ray — the coarse frame's image, up to the float rounding of
  // compositing a cell in pieces and the leaves the fine cut draws exactly from their summaries
  // (constant and empty nodes).
  double worst = 0.0;
  uint64_t covered = 0, lost = 0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    worst = std::max({worst, double(std::abs(image[i].r - root_image[i].r)),
                      double(std::abs(image[i].g - root_image[i].g)),
                      double(std::abs(image[i].b - root_image[i].b)),
                      double(std::abs(image[i].a - root_image[i].a))});
    if (root_image[i].a > 0.05f) {
      ++covered;
      if (!(image[i].a > 0.0f)) ++lost;
    }
  }
  std::printf("[measured] stand-in frame vs root frame: max |d| %.3g, %llu covered, %llu lost\n",
              worst, (unsigned long long)covered, (unsigned long long)lost);
  EXPECT_GT(covered, 0u);
  EXPECT_EQ(lost, 0u) << "pixels the root covers that the stand-ins left empty";
  EXPECT_LE(worst, 1e-5) << "the stand-ins did not draw the root's brick";
  std::printf(
      "[measured] fine: depth %d, %llu brick leaves, loaded %llu errors %llu missing %llu, "
      "corrupted %d\n",
      fine.cut.max_depth, (unsigned long long)fine.cut.brick_leaves,
      (unsigned long long)fine.loader.loaded, (unsigned long long)fine.loader.errors,
      (unsigned long long)fine.loader.missing, corrupted);
  EXPECT_FALSE(fine.complete);
  EXPECT_TRUE(fine.settled);  // nothing more will come: no endless refinement
  EXPECT_GT(fine.broken, 0u);
  ASSERT_FALSE(fine.broken_bricks.empty());
  const BrokenBrick& b = fine.broken_bricks.front();
  EXPECT_GE(b.key.depth, 1u);
  EXPECT_NE(b.reason.find("CRC"), std::string::npos) << b.reason;
  ASSERT_TRUE(b.stand_in.has_value());  // the coarse frame left its ancestor resident
  EXPECT_EQ(b.stand_in->depth, 0u);     // the root, the only intact brick
  EXPECT_NE(describe(b).find("drawn from its ancestor"), std::string::npos) << describe(b);
  EXPECT_GT(fine.loader.errors, 0u);
  const nlohmann::json j = to_json(fine);
  EXPECT_FALSE(j["complete"].get<bool>());
  EXPECT_GT(j["broken"].get<uint64_t>(), 0u);
  // Later frames keep reporting it (the record is never silently forgotten).
  EXPECT_GT(frame(r, 0.25f, image, false).broken, 0u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace svx::render
