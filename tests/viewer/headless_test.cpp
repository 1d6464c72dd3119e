// svx-view --headless: no display, an EGL context (Mesa's software device on a development
// machine, the CUDA device on a GPU host) drawing into a framebuffer object, and the viewer's
// one loop driven by a script. A 64³ label scene built with the real programs; checks that
//   (a) the screenshots equal svx-render's PNGs of the same views (start, after a scripted
//       orbit, after `size`), CPU backend;
//   (b) the UI is drawn into the frame (screenshot_window differs from the frame where the
//       panels are, and only in part of it);
//   (c) the frame log is complete: every rendered frame, numbered in order, every field, the
//       presented ones with their loop time; the coarse prefetch at start, reduced frames while
//       the camera moves, a refined frame faded in, the last frame final at the new size;
//   (d) the stats name the headless surface and the times to the first frame and the first
//       final frame; the viewer ends with the script (no `quit`) with exit code 0;
//   (e) on a GPU host: --backend cuda headless equals svx-render --backend cuda and presents
//       through CUDA–OpenGL interop when the EGL device is the CUDA device (skipped where
//       svx-render finds no CUDA device).

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/viewer/viewer_test_support.h"

namespace {

namespace fs = std::filesystem;
using namespace svx::viewer::testing;

constexpr int kWidth = 256, kHeight = 192;

void write_scene(const fs::path& p, const fs::path& db, float azimuth) {
  std::ofstream s(p);
  s << "database = \"" << db.string() << "\"\n"
    << "[image]\nwidth = " << kWidth << "\nheight = " << kHeight
    << "\nbackground = [0.05, 0.05, 0.08]\n"
    << "[camera]\norbit = { azimuth = " << azimuth
    << ", elevation = 25.0, distance = 1.3 }\nfov = 35.0\n"
    << "[render]\npixel_tolerance = 1.0\ncache_mb = 64\n"
    << "[transfer_function]\ntype = \"label\"\nlabels = [\n"
    << "  { value = 1, color = [0.90, 0.35, 0.25], opacity = 0.08 },\n"
    << "  { value = 2, color = [0.30, 0.80, 0.35], opacity = 0.5 },\n"
    << "  { value = 3, color = [0.25, 0.45, 0.95], opacity = 0.5 },\n"
    << "  { value = 4, color = [0.95, 0.85, 0.25], opacity = 0.9 },\n"
    << "  { value = 5, color = [0.80, 0.30, 0.90], opacity = 0.3 },\n"
    << "  { value = 6, color = [0.30, 0.90, 0.90], opacity = 1.0 },\n"
    << "]\n[effects]\nshading = true\n";
}

class ViewerHeadless : public ::testing::Test {
 protected:
  static fs::path dir;
  static Result viewer;
  static std::string setup_error;

  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("svx-viewer-headless-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path db = dir / "v.svxdb";
    auto step = [](const std::string& cmd) {
      if (!setup_error.empty()) return;
      const Result r = run(cmd);
      if (r.exit_code != 0) setup_error = cmd + " failed:\n" + r.output;
    };
    step(bin() + "svx synth --preset intersecting --dims 64 --kind label -o " +
         (dir / "v.nhdr").string());
    // Brick size 8: three levels (1 + 8 + 64 bricks), so there is something to refine.
    step(bin() + "svx-build " + (dir / "v.nhdr").string() + " --kind label --brick-size 8 -q -o " +
         db.string());
    write_scene(dir / "a.toml", db, 35.0f);
    write_scene(dir / "c.toml", db, 75.0f);  // after the scripted orbit of 10 × 4°
    step(bin() + "svx-render " + (dir / "a.toml").string() + " -o " + (dir / "ref_a.png").string());
    step(bin() + "svx-render " + (dir / "c.toml").string() + " -o " + (dir / "ref_c.png").string());
    step(bin() + "svx-render " + (dir / "c.toml").string() + " --width 200 --height 150 -o " +
         (dir / "ref_r.png").string());
    std::ofstream script(dir / "script.txt");
    script << "# tests/viewer/headless_test.cpp\nwait_for_bricks 20\n"
           << "screenshot " << (dir / "A.png").string() << "\n"
           << "screenshot_window " << (dir / "W.png").string() << "\n"
           << "stats " << (dir / "s0.json").string() << "\n";
    for (int i = 0; i < 10; ++i) script << "orbit 4 0\nframes 1\n";
    script << "wait_for_bricks 20\n"
           << "screenshot " << (dir / "C.png").string() << "\n"
           << "size 200 150\nwait_for_bricks 20\n"
           << "screenshot " << (dir / "R.png").string() << "\n"
           << "stats " << (dir / "s1.json").string() << "\n";  // no quit: the script's end is
    script.close();
    if (setup_error.empty())
      viewer = run("timeout 60 " + bin() + "svx-view " + (dir / "a.toml").string() +
                   " --headless --script " + (dir / "script.txt").string() + " --frame-log " +
                   (dir / "frames.json").string());
  }
  static void TearDownTestSuite() {
    const auto* suite = ::testing::UnitTest::GetInstance()->current_test_suite();
    if (suite != nullptr && !suite->Failed()) {
      fs::remove_all(dir);
    } else {
      std::cout << "kept " << dir.string() << "\n";
    }
  }
  void SetUp() override {
    ASSERT_TRUE(setup_error.empty()) << setup_error;
    ASSERT_EQ(viewer.exit_code, 0) << "svx-view --headless failed:\n" << viewer.output;
  }
  static Image shot(const std::string& name) { return read_png(dir / name); }
  static nlohmann::json json(const std::string& name) {
    return nlohmann::json::parse(std::ifstream(dir / name));
  }
  static void expect_same(const std::string& mine, const std::string& theirs, int w, int h) {
    const Image a = shot(mine), b = shot(theirs);
    ASSERT_EQ(a.width, w) << mine;
    ASSERT_EQ(a.height, h) << mine;
    ASSERT_EQ(b.width, w) << theirs;
    const Diff d = diff(a, b);
    std::cout << mine << " vs svx-render " << theirs << ": max |Δ| " << d.max << "/255, "
              << d.pixels << " pixels differ of " << w * h << "\n";
    EXPECT_LE(d.max, 1) << mine;
    EXPECT_LE(double(d.pixels), 0.005 * w * h) << mine;
  }
};
fs::path ViewerHeadless::dir;
Result ViewerHeadless::viewer;
std::string ViewerHeadless::setup_error;

TEST_F(ViewerHeadless, ScreenshotsMatchSvxRenderOfTheSameView) {
  expect_same("A.png", "ref_a.png", kWidth, kHeight);
  expect_same("C.png", "ref_c.png", kWidth, kHeight);
  expect_same("R.png", "ref_r.png", 200, 150);
}

TEST_F(ViewerHeadless, TheUiIsDrawnIntoTheFrame) {
  const Image frame = shot("A.png"), window = shot("W.png");
  ASSERT_EQ(window.width, kWidth);
  ASSERT_EQ(window.height, kHeight);
  const Diff d = diff(frame, window);
  std::cout << "the UI covers " << d.pixels << " of " << kWidth * kHeight << " pixels\n";
  EXPECT_GT(double(d.pixels), 0.02 * kWidth * kHeight);
  EXPECT_LT(double(d.pixels), double(kWidth * kHeight));
}

TEST_F(ViewerHeadless, FrameLogIsComplete) {
  const auto frames = json("frames.json");
  const auto s1 = json("s1.json");
  ASSERT_GT(frames.size(), 12u);
  const char* keys[] = {"frame",    "time_s",    "presented", "tolerance",    "width",
                        "height",   "reduced",   "blend",     "frame_ms",     "complete",
                        "uploaded", "stand_ins", "holes",     "brick_leaves", "loaded"};
  uint64_t presented = 0;
  bool reduced = false, blended = false;
  double previous = -1.0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    for (const char* k : keys) ASSERT_TRUE(f.contains(k)) << "frame " << i << " lacks " << k;
    EXPECT_EQ(f["frame"].get<std::size_t>(), i);
    EXPECT_GE(f["time_s"].get<double>(), previous) << "frame " << i;
    previous = f["time_s"].get<double>();
    if (f["presented"].get<bool>()) {
      ++presented;
      ASSERT_TRUE(f.contains("loop_ms")) << "presented frame " << i << " lacks loop_ms";
      EXPECT_GE(f["loop_ms"].get<double>(), f["frame_ms"].get<double>()) << "frame " << i;
    }
    if (f["reduced"].get<bool>()) {
      reduced = true;
      EXPECT_EQ(f["width"], kWidth / 2) << "frame " << i;
    }
    blended = blended || f["blend"].get<bool>();
  }
  // Every frame the viewer rendered and showed is in the log.
  EXPECT_EQ(presented, s1["frames_rendered"].get<uint64_t>());
  // Nothing resident at start: the fine cut's frame is not shown, the coarse prefetch is.
  EXPECT_FALSE(frames[0]["presented"].get<bool>());
  EXPECT_EQ(frames[1]["width"], kWidth / 8);
  EXPECT_TRUE(frames[2]["presented"].get<bool>());
  EXPECT_TRUE(reduced) << "no reduced-resolution frame while the camera moved";
  EXPECT_TRUE(blended) << "no refined frame was faded in";
  EXPECT_TRUE(frames.back()["complete"].get<bool>());
  EXPECT_EQ(frames.back()["width"], 200);
  EXPECT_EQ(frames.back()["height"], 150);
  std::cout << frames.size() << " frames logged, " << presented << " presented\n";
}

TEST_F(ViewerHeadless, StatsNameTheSurfaceAndTheTimes) {
  const auto s0 = json("s0.json"), s1 = json("s1.json");
  const std::string surface = s1["surface"];
  std::cout << "surface: " << surface << "\n";
  EXPECT_TRUE(surface.starts_with("EGL headless: ")) << surface;
  EXPECT_EQ(s1["presentation"], "host copy (cpu backend)");
  EXPECT_EQ(s1["window"], nlohmann::json({200, 150}));
  EXPECT_EQ(s1["frame_size"], nlohmann::json({200, 150}));
  const double first = s0["first_presented_s"], final_s = s0["first_final_s"];
  std::cout << "first frame " << first << " s, first final frame " << final_s << " s after start\n";
  EXPECT_GT(first, 0.0);
  EXPECT_GE(final_s, first);
  EXPECT_GE(s1["frames_presented"].get<uint64_t>(), s1["frames_rendered"].get<uint64_t>());
}

TEST_F(ViewerHeadless, NeedsAScript) {
  const Result r = run(bin() + "svx-view " + (dir / "a.toml").string() + " --headless");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--headless needs a --script"), std::string::npos) << r.output;
}

TEST_F(ViewerHeadless, CudaBackendMatchesSvxRenderThroughInterop) {
  const Result ref = run(bin() + "svx-render " + (dir / "a.toml").string() + " --backend cuda -o " +
                         (dir / "ref_cuda.png").string());
  if (ref.exit_code == 3) GTEST_SKIP() << "no CUDA device: " << ref.output;
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  std::ofstream(dir / "script_g.txt")
      << "wait_for_bricks 20\nscreenshot " << (dir / "G.png").string() << "\nstats "
      << (dir / "sg.json").string() << "\n";
  const Result v = run("timeout 60 " + bin() + "svx-view " + (dir / "a.toml").string() +
                       " --headless --backend cuda --script " + (dir / "script_g.txt").string());
  ASSERT_EQ(v.exit_code, 0) << v.output;
  expect_same("G.png", "ref_cuda.png", kWidth, kHeight);
  const auto sg = json("sg.json");
  const std::string surface = sg["surface"], presentation = sg["presentation"];
  std::cout << "CUDA headless: " << surface << " | " << presentation << "\n";
  // On the CUDA device's EGL device the frames must take the interop path.
  if (surface.find("= CUDA device") != std::string::npos)
    EXPECT_EQ(presentation, "CUDA-GL interop (pixel buffer)");
  else
    EXPECT_TRUE(presentation.starts_with("host copy: ")) << presentation;
}

}  // namespace
