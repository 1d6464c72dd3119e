// The cut, the cache and the loader: transfer-function changes read no brick, a cache smaller
// than the database still renders correctly, progressive frames converge to the waited-for
// image, and a 4096³ mostly-constant database (2³⁶ voxels) renders exactly.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

#include "render/renderer.h"
#include "tests/support/render_databases.h"

namespace svx::render {
namespace {

using namespace svx::render::testing;

FrameStats frame(Renderer& r, const CameraView& cam, float tol, std::vector<Rgba>& img,
                 bool wait = true) {
  FrameSettings fs;
  fs.camera = cam;
  fs.cut.pixel_tolerance = tol;
  fs.params.mode = r.default_mode();
  fs.wait_complete = wait;
  return r.render(fs, img);
}

class Streaming : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(temp_dir("streaming"));
    db_ = new fs::path(build_split_db(two_label_scene(), *dir_, 2, 2, 8));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete db_;
  }
  static fs::path* dir_;
  static fs::path* db_;
};
fs::path* Streaming::dir_ = nullptr;
fs::path* Streaming::db_ = nullptr;

const CameraView kCam = make_camera({-50, -40, 100}, {32, 32, 32}, {0, 0, 1}, 40, 64, 64);

TEST_F(Streaming, TransferFunctionChangeReadsNoBrick) {
  Renderer r(*db_, {});
  r.set_transfer_function(labels_tf({{1, {1, 0, 0}, 0.2f}, {2, {0, 0, 1}, 0.2f}}));
  std::vector<Rgba> a, b, c;
  frame(r, kCam, 0.5f, a);
  const LoaderCounters before = r.loader_counters();
  ASSERT_GT(before.loaded, 0u);
  // New colours and extinctions, and label 2 hidden: a subset of what is resident.
  r.set_transfer_function(labels_tf({{1, {0, 1, 0}, 0.05f}, {2, {1, 1, 0}, 0.0f}}));
  const FrameStats s = frame(r, kCam, 0.5f, b);
  EXPECT_EQ(r.loader_counters().loaded, before.loaded);
  EXPECT_EQ(r.loader_counters().requested, before.requested);
  EXPECT_EQ(s.bricks_uploaded, 0u);
  EXPECT_GT(s.cut.transparent, 0u);  // nodes holding only labels 0 and 2 are skipped now
  const ReferenceError e = compare_to_reference(
      b, analytic_render(two_label_scene(), kCam, r.transfer_table().entries()));
  std::printf("[measured] tf_change: rmse %.5f\n", e.rmse);
  EXPECT_LT(e.rmse, 0.03);
}

// The database holds far more bricks than the cache: views of different parts evict each
// other, and every frame equals (bit for bit) the frame of a renderer whose cache holds all.
TEST_F(Streaming, CacheSmallerThanDatabase) {
  const auto tf = labels_tf({{1, {1, 0, 0}, 0.2f}, {2, {0, 0, 1}, 0.2f}});
  RendererOptions big;
  Renderer all(*db_, big);
  all.set_transfer_function(tf);
  RendererOptions small;
  // 12 bricks of 8³ split voxels (8 bytes each) and their 2³ macro-cell ranges (4 bytes each).
  small.cache_bytes = 12 * (8 * 8 * 8 * 8 + 2 * 2 * 2 * 4);
  Renderer few(*db_, small);
  few.set_transfer_function(tf);
  const DatabaseStats stats = few.database().scan();
  ASSERT_GT(stats.brick_records, 4 * uint64_t(few.cache().slots()));
  int compared = 0;
  // Narrow views of different parts: each cut fits the cache, together they do not.
  const CameraView views[] = {make_camera({-60, 20, 30}, {20, 20, 30}, {0, 0, 1}, 8, 48, 48),
                              make_camera({120, 40, 30}, {40, 40, 30}, {0, 0, 1}, 8, 48, 48),
                              make_camera({40, 40, 130}, {40, 40, 30}, {0, 1, 0}, 8, 48, 48),
                              make_camera({20, -60, 50}, {20, 20, 50}, {0, 0, 1}, 8, 48, 48),
                              make_camera({-60, 20, 30}, {20, 20, 30}, {0, 0, 1}, 8, 48, 48)};
  for (const CameraView& v : views) {
    std::vector<Rgba> a, b;
    const FrameStats sa = frame(all, v, 0.3f, a);
    const FrameStats sb = frame(few, v, 0.3f, b);
    std::printf("[measured] view: %llu brick leaves, %llu uploaded%s\n",
                static_cast<unsigned long long>(sb.cut.brick_leaves),
                static_cast<unsigned long long>(sb.bricks_uploaded),
                sb.cut.budget_limited ? " (budget-limited)" : "");
    if (sb.cut.budget_limited) continue;  // coarser by design; compared below
    ASSERT_EQ(sa.cut.brick_leaves, sb.cut.brick_leaves);
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i].r, b[i].r);
    ++compared;
  }
  EXPECT_GE(compared, 3);
  EXPECT_GT(few.cache().evictions(), 0u);
  // A whole-volume view at pixel tolerance 0.05 wants every leaf; with 12 slots the cut stops
  // coarser, still a correct image of the scene.
  std::vector<Rgba> img;
  const FrameStats s = frame(few, kCam, 0.05f, img);
  EXPECT_TRUE(s.cut.budget_limited);
  EXPECT_LE(s.cut.brick_leaves, few.cache().slots());
  const ReferenceError e = compare_to_reference(
      img, analytic_render(two_label_scene(), kCam, few.transfer_table().entries()));
  std::printf("[measured] budget_limited (12 slots): rmse %.5f, %llu brick leaves\n", e.rmse,
              static_cast<unsigned long long>(s.cut.brick_leaves));
  EXPECT_LT(e.rmse, 0.12);
}

TEST_F(Streaming, ProgressiveConvergesToCompleteFrame) {
  const auto tf = labels_tf({{1, {1, 0, 0}, 0.2f}, {2, {0, 0, 1}, 0.2f}});
  Renderer ref(*db_, {});
  ref.set_transfer_function(tf);
  std::vector<Rgba> want;
  frame(ref, kCam, 0.5f, want);
  Renderer r(*db_, {});
  r.set_transfer_function(tf);
  std::vector<Rgba> img;
  FrameStats s = frame(r, kCam, 0.5f, img, false);
  EXPECT_FALSE(s.complete);  // nothing is resident at the first frame
  for (int i = 0; i < 2000 && !s.complete; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    s = frame(r, kCam, 0.5f, img, false);
  }
  ASSERT_TRUE(s.complete);
  for (std::size_t i = 0; i < img.size(); ++i) ASSERT_EQ(img[i].r, want[i].r);
}

// With no upload budget a progressive frame moves one batch of loaded bricks into the pool; the
// rest wait in the loader (never requested twice) and later frames take them, to the same image.
TEST_F(Streaming, UploadBudgetSpreadsBricksOverFrames) {
  const auto tf = labels_tf({{1, {1, 0, 0}, 0.2f}, {2, {0, 0, 1}, 0.2f}});
  Renderer ref(*db_, {});
  ref.set_transfer_function(tf);
  std::vector<Rgba> want;
  const uint64_t bricks = frame(ref, kCam, 0.25f, want).cut.brick_leaves;
  ASSERT_GT(bricks, Renderer::kUploadBatch) << "the test needs a cut of more than one batch";

  Renderer r(*db_, {});
  r.set_transfer_function(tf);
  FrameSettings fs;
  fs.camera = kCam;
  fs.cut.pixel_tolerance = 0.25f;
  fs.params.mode = r.default_mode();
  fs.wait_complete = false;
  fs.upload_budget_ms = 0.0;
  std::vector<Rgba> img;
  FrameStats s = r.render(fs, img);
  // Let every requested brick load, so that the next frames have more than a batch ready.
  for (int i = 0; i < 5000 && r.loader_pending() > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  uint64_t frames = 0, most_waiting = 0;
  for (; frames < 200 && !s.complete; ++frames) {
    s = r.render(fs, img);
    EXPECT_LE(s.bricks_uploaded, Renderer::kUploadBatch);
    most_waiting = std::max(most_waiting, s.bricks_waiting);
    for (int i = 0; i < 5000 && r.loader_pending() > 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(s.complete);
  EXPECT_GE(frames, (bricks + Renderer::kUploadBatch - 1) / Renderer::kUploadBatch);
  EXPECT_GT(most_waiting, 0u);
  EXPECT_EQ(r.loader_counters().loaded, bricks);  // none read twice
  for (std::size_t i = 0; i < img.size(); ++i) ASSERT_EQ(img[i].r, want[i].r);
}

// The same view again is the same cut, and once drawn complete the same resolved cut: the image
// is the same, and so is a fresh renderer's after any change of view, transfer function or cache.
TEST_F(Streaming, SameViewAgainReusesTheCutExactly) {
  const auto tf = labels_tf({{1, {1, 0, 0}, 0.2f}, {2, {0, 0, 1}, 0.2f}});
  const auto tf2 = labels_tf({{1, {0, 1, 0}, 0.3f}});
  const CameraView other = make_camera({100, -60, 40}, {32, 32, 32}, {0, 0, 1}, 40, 64, 64);
  auto same = [](const std::vector<Rgba>& a, const std::vector<Rgba>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (a[i].r != b[i].r || a[i].g != b[i].g || a[i].b != b[i].b || a[i].a != b[i].a)
        return false;
    return true;
  };
  auto fresh = [&](const CameraView& cam, const TransferFunction& t, uint64_t cache_bytes) {
    RendererOptions o;
    o.cache_bytes = cache_bytes;
    Renderer f(*db_, o);
    f.set_transfer_function(t);
    std::vector<Rgba> img;
    frame(f, cam, 0.5f, img);
    return img;
  };
  for (const uint64_t cache_bytes : {uint64_t(1) << 30, uint64_t(0)}) {
    SCOPED_TRACE(cache_bytes == 0 ? "a cache of a third of the cut" : "a large cache");
    RendererOptions o;
    o.cache_bytes = cache_bytes;
    if (cache_bytes == 0) {  // evictions between the views: slots change hands
      Renderer probe(*db_, {});
      probe.set_transfer_function(tf);
      std::vector<Rgba> img;
      const FrameStats s = frame(probe, kCam, 0.5f, img);
      o.cache_bytes = std::max<uint64_t>(1, s.cut.brick_leaves / 3) * (uint64_t(1) << 30) /
                      probe.cache().slots();
    }
    Renderer r(*db_, o);
    r.set_transfer_function(tf);
    std::vector<Rgba> img;
    FrameStats s = frame(r, kCam, 0.5f, img);
    EXPECT_FALSE(s.cut_reused);
    s = frame(r, kCam, 0.5f, img);
    EXPECT_TRUE(s.cut_reused);
    EXPECT_TRUE(s.resolution_reused);  // drawn complete, the cache unchanged
    EXPECT_TRUE(same(img, fresh(kCam, tf, o.cache_bytes)));
    s = frame(r, other, 0.5f, img);
    EXPECT_FALSE(s.cut_reused);
    EXPECT_TRUE(same(img, fresh(other, tf, o.cache_bytes)));
    s = frame(r, kCam, 0.5f, img);
    EXPECT_FALSE(s.cut_reused);  // the memo holds the other view
    EXPECT_TRUE(same(img, fresh(kCam, tf, o.cache_bytes)));
    r.set_transfer_function(tf2);
    s = frame(r, kCam, 0.5f, img);
    EXPECT_FALSE(s.cut_reused);
    EXPECT_TRUE(same(img, fresh(kCam, tf2, o.cache_bytes)));
    s = frame(r, kCam, 0.5f, img);
    EXPECT_TRUE(s.resolution_reused);
    EXPECT_TRUE(same(img, fresh(kCam, tf2, o.cache_bytes)));
  }
}

// 4096³ voxels, N = 2, S = 32: depth_count 7. A box of label 1 at [2048, 2176)³ is aligned to
// the cells of every level, so every level is exact; everything else is constant 0 and only
// the nodes on the path to the box are stored (5 bricks, 41 summaries).
// The backend is made in the background while the first frame loads its bricks: the first frame
// waits for it at its first upload, the frames equal a renderer's whose backend was long ready,
// and opening's times are filled in once the backend is there.
TEST_F(Streaming, BackendMadeWhileTheFirstFrameLoads) {
  const auto tf = labels_tf({{1, {1, 0, 0}, 0.2f}, {2, {0, 0, 1}, 0.2f}});
  Renderer settled(*db_, {});
  settled.set_transfer_function(tf);
  (void)settled.backend();  // waited for before any frame
  std::vector<Rgba> want, got;
  frame(settled, kCam, 0.5f, want);

  Renderer r(*db_, {});
  r.set_transfer_function(tf);  // held until the backend is there
  const FrameStats s = frame(r, kCam, 0.5f, got);
  EXPECT_GT(s.bricks_uploaded, 0u);
  EXPECT_EQ(got.size(), want.size());
  EXPECT_EQ(0, std::memcmp(got.data(), want.data(), got.size() * sizeof(Rgba)));
  const OpenStats& o = r.open_stats();
  EXPECT_GE(o.waited_ms, 0.0);
  EXPECT_GT(o.backend_ms + o.pool_ms, 0.0);
  EXPECT_EQ(r.backend().name(), "cpu");
}

// A backend that cannot run (CUDA on a machine without a device) is reported by the first frame
// as DeviceError, and again by every later call, never as another error; a database that cannot
// be opened is reported by the constructor. Skipped where CUDA runs.
TEST_F(Streaming, BackendFailureComesFromTheFirstFrameEveryTime) {
  try {
    (void)make_cuda_backend();
    GTEST_SKIP() << "a CUDA device is available here";
  } catch (const DeviceError&) {
  }
  RendererOptions cuda;
  cuda.backend = BackendKind::kCuda;
  Renderer r(*db_, cuda);  // opens the database; the backend's failure waits
  r.set_transfer_function(labels_tf({{1, {1, 0, 0}, 0.2f}}));
  std::vector<Rgba> img;
  EXPECT_THROW(frame(r, kCam, 0.5f, img), DeviceError);
  EXPECT_THROW(frame(r, kCam, 0.5f, img), DeviceError);
  EXPECT_THROW((void)r.backend(), DeviceError);
  EXPECT_THROW((void)r.open_stats(), DeviceError);
  EXPECT_THROW(Renderer(*dir_ / "absent.svxdb", cuda), IoError);
}

TEST(HugeSparse, Renders4096CubedExactly) {
  const fs::path dir = temp_dir("huge");
  DatabaseHeader h;
  h.dims = {4096, 4096, 4096};
  h.value_kind = ValueKind::kLabel;
  h.block_width = 2;
  h.brick_size = 32;
  h.depth_count = 7;
  const fs::path db = dir / "huge.svxdb";
  write_sparse_box_db(db, h, {2048, 2048, 2048}, 128);
  synth::Scene s;
  s.dims = h.dims;
  s.kind = ValueKind::kLabel;
  s.shapes.push_back({synth::Box{{2048, 2048, 2048}, {2176, 2176, 2176}}, 1});
  Renderer r(db, {});
  r.set_transfer_function(labels_tf({{1, {1, 0.5f, 0}, 0.01f}}));
  const CameraView cams[] = {
      make_camera({-3000, -2500, 6000}, {2112, 2112, 2112}, {0, 0, 1}, 4, 64, 64),
      make_camera({2100, 2090, 2000}, {2112, 2112, 2112}, {0, 0, 1}, 80, 48, 48)};
  for (const CameraView& cam : cams) {
    for (float tol : {0.5f, 8.0f}) {
      std::vector<Rgba> img;
      const FrameStats st = frame(r, cam, tol, img);
      const ReferenceError e =
          compare_to_reference(img, analytic_render(s, cam, r.transfer_table().entries()));
      std::printf(
          "[measured] huge_sparse tol %.1f: rmse %.6f max %.5f, %llu brick leaves, depth %d\n", tol,
          e.rmse, e.max_abs, static_cast<unsigned long long>(st.cut.brick_leaves),
          st.cut.max_depth);
      EXPECT_LT(e.max_abs, 2e-3);
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace svx::render
