// svx-view in a real window (run under xvfb-run by CTest): a 64³ label scene built with the
// real programs, a script that edits the transfer function and moves the camera, and checks of
// what comes out —
//   (a) recolouring label 3 changes pixels where label 3 shows and no others,
//   (b) the camera move changes the image,
//   (c) the viewer's screenshots equal svx-render's PNGs of the same view and scene,
//   (d) transfer-function edits reload no brick (loader counters, bricks uploaded),
//   (e) progressive refinement: a coarse first frame at once, reduced resolution while moving,
//       refined frames faded in.
// The screenshots are taken with the UI shown: they must still be the rendered frame alone.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "render/image_io.h"
#include "tests/viewer/viewer_test_support.h"

namespace {

namespace fs = std::filesystem;
using namespace svx::viewer::testing;

const std::string kBin = bin();
constexpr int kWidth = 256, kHeight = 192;

const char* kLabels[] = {
    "  { value = 1, color = [0.90, 0.35, 0.25], opacity = 0.08 },",
    "  { value = 2, color = [0.30, 0.80, 0.35], opacity = 0.5 },",
    "  { value = 3, color = [0.25, 0.45, 0.95], opacity = 0.5 },",
    "  { value = 4, color = [0.95, 0.85, 0.25], opacity = 0.9 },",
    "  { value = 5, color = [0.80, 0.30, 0.90], opacity = 0.3 },",
    "  { value = 6, color = [0.30, 0.90, 0.90], opacity = 1.0 },",
};

// The scene of configs/scenes/intersecting-labels.toml at test size; `label3` replaces label
// 3's entry, `only3` hides every other label (the mask of where label 3 shows).
void write_scene(const fs::path& p, const fs::path& db, float azimuth, const std::string& label3,
                 bool only3) {
  std::ofstream s(p);
  s << "database = \"" << db.string() << "\"\n"
    << "[image]\nwidth = " << kWidth << "\nheight = " << kHeight
    << "\nbackground = [0.05, 0.05, 0.08]\n"
    << "[camera]\norbit = { azimuth = " << azimuth
    << ", elevation = 25.0, distance = 1.3 }\nfov = 35.0\n"
    << "[render]\npixel_tolerance = 1.0\ncache_mb = 64\n"
    << "[transfer_function]\ntype = \"label\"\nlabels = [\n";
  for (int i = 0; i < 6; ++i) {
    std::string line = i == 2 && !label3.empty() ? label3 : kLabels[i];
    if (only3 && i != 2) line.replace(line.rfind(" }"), 2, ", visible = false }");
    s << line << "\n";
  }
  s << "]\n[lighting]\nspecular = 0.3\nshininess = 24.0\n[effects]\nshading = true\nspecular = "
       "true\n";
}

// An intensity scene for the mode test: `points` is the TOML array's body.
void write_intensity_scene(const fs::path& p, const fs::path& db, const std::string& mode,
                           const std::string& points) {
  std::ofstream s(p);
  s << "database = \"" << db.string() << "\"\n"
    << "[image]\nwidth = " << kWidth << "\nheight = " << kHeight << "\n"
    << "[camera]\norbit = { azimuth = 200.0, elevation = 30.0, distance = 1.2 }\nfov = 40.0\n"
    << "[render]\ncache_mb = 64\nreconstruction = \"" << mode << "\"\n"
    << "[transfer_function]\ntype = \"intensity\"\npoints = [\n"
    << points << "]\n"
    << "[effects]\nshading = true\n";
}

class ViewerWindow : public ::testing::Test {
 protected:
  static fs::path dir;
  static Result viewer, viewer_t;
  static std::string setup_error;

  static void SetUpTestSuite() {
    dir = fs::temp_directory_path() / ("svx-viewer-window-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const fs::path db = dir / "v.svxdb";
    auto step = [](const std::string& cmd) {
      const Result r = run(cmd);
      if (r.exit_code != 0 && setup_error.empty()) setup_error = cmd + " failed:\n" + r.output;
    };
    step(kBin + "svx synth --preset intersecting --dims 64 --kind label -o " +
         (dir / "v.nhdr").string());
    // Brick size 8: three levels (1 + 8 + 64 bricks), so there is something to refine.
    step(kBin + "svx-build " + (dir / "v.nhdr").string() + " --kind label --brick-size 8 -q -o " +
         db.string());
    const std::string magenta = "  { value = 3, color = [1.0, 0.0, 1.0], opacity = 0.5 },";
    write_scene(dir / "a.toml", db, 35.0f, "", false);
    write_scene(dir / "c.toml", db, 75.0f, magenta, false);
    write_scene(dir / "mask.toml", db, 35.0f, "", true);
    step(kBin + "svx-render " + (dir / "a.toml").string() + " -o " + (dir / "ref_a.png").string());
    step(kBin + "svx-render " + (dir / "c.toml").string() + " -o " + (dir / "ref_c.png").string());
    step(kBin + "svx-render " + (dir / "mask.toml").string() + " -o " +
         (dir / "mask.png").string() + " --float " + (dir / "mask.f32").string());
    const fs::path d = dir;
    std::ofstream(dir / "script.txt") << "# tests/viewer/window_test.cpp\n"
                                      << "wait_for_bricks 20\n"
                                      << "screenshot " << (d / "A.png").string() << "\n"
                                      << "stats " << (d / "s0.json").string() << "\n"
                                      << "tf label 3 1 0 1\n"
                                      << "wait_for_bricks 20\n"
                                      << "screenshot " << (d / "B.png").string() << "\n"
                                      << "stats " << (d / "s1.json").string() << "\n"
                                      << "tf visible 2 off\n"
                                      << "wait_for_bricks 20\n"
                                      << "tf visible 2 on\n"
                                      << "wait_for_bricks 20\n"
                                      << "stats " << (d / "s2.json").string() << "\n"
                                      << "orbit 40 0\n"
                                      << "wait_for_bricks 20\n"
                                      << "screenshot " << (d / "C.png").string() << "\n"
                                      << "stats " << (d / "s3.json").string() << "\n"
                                      << "quit\n";
    // Intensity data in split mode, switched to trilinear on a companion linear pyramid after
    // a control point is added: the frame must equal svx-render of the pyramid with that TF.
    step(kBin + "svx synth --preset intersecting --dims 64 --kind intensity -o " +
         (dir / "i.nhdr").string());
    step(kBin + "svx-build " + (dir / "i.nhdr").string() +
         " --kind intensity --brick-size 8 -q -o " + (dir / "i.svxdb").string());
    step(kBin + "svx-build " + (dir / "i.nhdr").string() +
         " --kind intensity --brick-size 8 --reconstruction linear -q -o " +
         (dir / "il.svxdb").string());
    const std::string p0 = "  { value = 0, color = [0.0, 0.0, 0.0], extinction = 0.0 },\n";
    const std::string p2 = "  { value = 255, color = [1.0, 1.0, 1.0], extinction = 0.3 },\n";
    const std::string p1 = "  { value = 128, color = [1.0, 0.0, 0.0], extinction = 0.2 },\n";
    write_intensity_scene(dir / "t0.toml", dir / "i.svxdb", "auto", p0 + p2);
    write_intensity_scene(dir / "t.toml", dir / "il.svxdb", "linear", p0 + p1 + p2);
    step(kBin + "svx-render " + (dir / "t.toml").string() + " -o " + (dir / "ref_t.png").string());
    std::ofstream(dir / "script_t.txt") << "wait_for_bricks 20\n"
                                        << "tf point 128 1 0 0 0.2\n"
                                        << "reconstruction trilinear\n"
                                        << "wait_for_bricks 20\n"
                                        << "screenshot " << (d / "T.png").string() << "\n"
                                        << "stats " << (d / "t.json").string() << "\n"
                                        << "size 200 150\n"
                                        << "wait_for_bricks 20\n"
                                        << "screenshot " << (d / "R.png").string() << "\n"
                                        << "stats " << (d / "r.json").string() << "\n"
                                        << "quit\n";
    if (setup_error.empty())
      viewer_t =
          run("timeout 60 " + kBin + "svx-view " + (dir / "t0.toml").string() + " --linear " +
              (dir / "il.svxdb").string() + " --script " + (dir / "script_t.txt").string());
    if (setup_error.empty())
      viewer =
          run("timeout 60 " + kBin + "svx-view " + (dir / "a.toml").string() + " --script " +
              (dir / "script.txt").string() + " --frame-log " + (dir / "frames.json").string());
  }
  static void TearDownTestSuite() {
    // Kept when anything failed, for a look at the screenshots.
    const auto* suite = ::testing::UnitTest::GetInstance()->current_test_suite();
    if (suite != nullptr && !suite->Failed()) {
      fs::remove_all(dir);
    } else {
      std::cout << "kept " << dir.string() << "\n";
    }
  }

  void SetUp() override {
    ASSERT_TRUE(setup_error.empty()) << setup_error;
    ASSERT_EQ(viewer.exit_code, 0) << "svx-view failed:\n" << viewer.output;
    ASSERT_EQ(viewer_t.exit_code, 0) << "svx-view (intensity, trilinear) failed:\n"
                                     << viewer_t.output;
  }
  static Image shot(const std::string& name) { return read_png(dir / name); }
  static nlohmann::json json(const std::string& name) {
    return nlohmann::json::parse(std::ifstream(dir / name));
  }
};
fs::path ViewerWindow::dir;
Result ViewerWindow::viewer;
Result ViewerWindow::viewer_t;
std::string ViewerWindow::setup_error;

TEST_F(ViewerWindow, ScreenshotsMatchSvxRenderOfTheSameView) {
  // Tolerance: max one 8-bit level, on at most 0.5 % of the pixels (the frames are computed by
  // the same renderer; composite and quantisation are the PNG writer's).
  for (const auto& [mine, theirs] :
       {std::pair{"A.png", "ref_a.png"}, std::pair{"C.png", "ref_c.png"}}) {
    const Image a = shot(mine), b = shot(theirs);
    ASSERT_EQ(a.width, kWidth) << mine;
    ASSERT_EQ(a.height, kHeight) << mine;
    ASSERT_EQ(b.width, kWidth);
    const Diff d = diff(a, b);
    std::cout << mine << " vs svx-render " << theirs << ": max |Δ| " << d.max << "/255, "
              << d.pixels << " pixels differ of " << kWidth * kHeight << "\n";
    EXPECT_LE(d.max, 1) << mine;
    EXPECT_LE(double(d.pixels), 0.005 * kWidth * kHeight) << mine;
  }
}

TEST_F(ViewerWindow, IntensityPointAndTrilinearCompanionMatchSvxRender) {
  const Image a = shot("T.png"), b = shot("ref_t.png");
  ASSERT_EQ(a.width, kWidth);
  ASSERT_EQ(b.width, kWidth);
  const Diff d = diff(a, b);
  std::cout << "T.png (trilinear, --linear companion) vs svx-render: max |Δ| " << d.max << "/255, "
            << d.pixels << " pixels differ\n";
  EXPECT_LE(d.max, 1);
  EXPECT_LE(double(d.pixels), 0.005 * kWidth * kHeight);
  const auto t = json("t.json");
  EXPECT_EQ(t["mode"], "trilinear");
  EXPECT_EQ(t["transfer_function"]["points"].size(), 3u);
}

TEST_F(ViewerWindow, ResizeRendersAtTheNewSize) {
  const Image r = shot("R.png");
  EXPECT_EQ(r.width, 200);
  EXPECT_EQ(r.height, 150);
  const auto j = json("r.json");
  EXPECT_EQ(j["window"], nlohmann::json({200, 150}));
  EXPECT_EQ(j["frame_size"], nlohmann::json({200, 150}));
  EXPECT_EQ(j["last_frame"]["rays"], 200 * 150);
}

TEST_F(ViewerWindow, TransferFunctionEditRecoloursOnlyThatLabel) {
  const Image a = shot("A.png"), b = shot("B.png");
  int mw = 0, mh = 0;
  const auto mask = svx::render::read_float_image(dir / "mask.f32", mw, mh);
  ASSERT_EQ(mw, kWidth);
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  std::size_t inside = 0, inside_changed = 0, outside_changed = 0, redder = 0, greener = 0;
  for (std::size_t p = 0; p < mask.size(); ++p) {
    bool changed = false;
    for (std::size_t c = 0; c < 3; ++c) changed = changed || a.rgb[3 * p + c] != b.rgb[3 * p + c];
    if (mask[p].a > 0.0f) {
      ++inside;
      inside_changed += changed ? 1 : 0;
      // Blue (0.25, 0.45, 0.95) → magenta (1, 0, 1): more red, less green, wherever it changed.
      redder += changed && b.rgb[3 * p] > a.rgb[3 * p] ? 1 : 0;
      greener += changed && b.rgb[3 * p + 1] > a.rgb[3 * p + 1] ? 1 : 0;
    } else {
      outside_changed += changed ? 1 : 0;
    }
  }
  std::cout << "label 3 lies on " << inside << " pixels, " << inside_changed << " of them changed ("
            << redder << " redder, " << greener << " greener); " << outside_changed
            << " other pixels changed\n";
  EXPECT_GT(inside, 1000u);
  // Much of the ring lies behind the near-opaque slab (label 4, opacity 0.9 per voxel), where
  // no colour of label 3 can show: a quarter of the mask is the bound, 35 % was measured.
  EXPECT_GE(double(inside_changed), 0.25 * double(inside));
  EXPECT_GE(double(redder), 0.95 * double(inside_changed));
  EXPECT_EQ(greener, 0u);
  EXPECT_EQ(outside_changed, 0u);
}

TEST_F(ViewerWindow, CameraMoveChangesTheImage) {
  const Diff d = diff(shot("B.png"), shot("C.png"));
  std::cout << "orbit 40°: " << d.pixels << " pixels differ\n";
  EXPECT_GT(double(d.pixels), 0.2 * kWidth * kHeight);
}

TEST_F(ViewerWindow, TransferFunctionEditsReloadNoBrick) {
  const auto s0 = json("s0.json"), s1 = json("s1.json"), s2 = json("s2.json");
  EXPECT_GT(s0["loader"]["loaded"].get<uint64_t>(), 0u);
  EXPECT_TRUE(s0["last_frame"]["complete"].get<bool>());
  for (const auto& s : {s1, s2}) {
    EXPECT_EQ(s["loader"]["loaded"], s0["loader"]["loaded"]);
    EXPECT_EQ(s["loader"]["requested"], s0["loader"]["requested"]);
    EXPECT_EQ(s["loader"]["bytes_read"], s0["loader"]["bytes_read"]);
    EXPECT_EQ(s["last_frame"]["cache"]["uploaded"], 0);
    EXPECT_GT(s["frames_rendered"].get<uint64_t>(), s0["frames_rendered"].get<uint64_t>());
  }
  EXPECT_EQ(s1["transfer_function"]["labels"][2]["color"], nlohmann::json({1.0, 0.0, 1.0}));
  std::cout << "loader after load / recolour / hide+show label 2: " << s0["loader"]["loaded"]
            << " / " << s1["loader"]["loaded"] << " / " << s2["loader"]["loaded"] << " bricks\n";
}

// The CPU backend's frames are in host memory: the viewer shows them through the host path
// and says so (the overlay's "present" line, `stats`).
TEST_F(ViewerWindow, CpuBackendPresentsThroughHostMemory) {
  EXPECT_EQ(json("s0.json")["presentation"], "host copy (cpu backend)");
}

// On a GPU workstation: the viewer on the CUDA backend equals svx-render on CUDA (same backend,
// same frame), and is close to the CPU reference (docs/RENDERING.md's GPU bound, max 0.1 per
// channel, in 8-bit levels). Skipped where svx-render reports no CUDA device (exit 3).
TEST_F(ViewerWindow, CudaBackendMatchesSvxRender) {
  const Result ref = run(kBin + "svx-render " + (dir / "a.toml").string() + " --backend cuda -o " +
                         (dir / "ref_cuda.png").string());
  if (ref.exit_code == 3) GTEST_SKIP() << "no CUDA device: " << ref.output;
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  std::ofstream(dir / "script_g.txt")
      << "wait_for_bricks 20\nscreenshot " << (dir / "G.png").string() << "\nstats "
      << (dir / "sg.json").string() << "\nquit\n";
  const Result v = run("timeout 60 " + kBin + "svx-view " + (dir / "a.toml").string() +
                       " --backend cuda --script " + (dir / "script_g.txt").string());
  ASSERT_EQ(v.exit_code, 0) << v.output;
  const Diff same = diff(shot("G.png"), shot("ref_cuda.png"));
  const Diff cpu = diff(shot("G.png"), shot("ref_a.png"));
  std::cout << "CUDA viewer vs CUDA svx-render: max " << same.max << ", " << same.pixels
            << " pixels; vs CPU: max " << cpu.max << ", " << cpu.pixels << " pixels\n";
  // Interop where the window's OpenGL context is on the CUDA device, else the host path with the
  // reason (Mesa under Xvfb).
  const std::string presentation = json("sg.json")["presentation"];
  std::cout << "CUDA viewer presentation: " << presentation << "\n";
  EXPECT_TRUE(presentation == "CUDA-GL interop (pixel buffer)" ||
              presentation.starts_with("host copy: "))
      << presentation;
  EXPECT_LE(same.max, 1);
  EXPECT_LE(double(same.pixels), 0.005 * kWidth * kHeight);
  EXPECT_LE(cpu.max, 26);
}

TEST_F(ViewerWindow, ProgressiveRefinement) {
  const auto frames = json("frames.json");
  ASSERT_GT(frames.size(), 4u);
  // Nothing is resident when the window opens: the fine cut would be all holes, so it is not
  // shown; a coarse cut is fetched first through a frame 8 times smaller (not shown either),
  // and the fine frame drawn next stands in from it or has its own bricks: no holes.
  EXPECT_FALSE(frames[0]["presented"].get<bool>());
  EXPECT_GT(frames[0]["holes"].get<uint64_t>(), 0u);
  EXPECT_FALSE(frames[1]["presented"].get<bool>());
  EXPECT_EQ(frames[1]["width"], kWidth / 8);
  EXPECT_TRUE(frames[1]["complete"].get<bool>());
  EXPECT_LT(frames[1]["brick_leaves"].get<uint64_t>(), frames[0]["brick_leaves"].get<uint64_t>());
  EXPECT_TRUE(frames[2]["presented"].get<bool>());
  EXPECT_EQ(frames[2]["holes"], 0);
  EXPECT_EQ(frames[2]["width"], kWidth);
  const double first_ms =
      (frames[2]["time_s"].get<double>() - frames[0]["time_s"].get<double>()) * 1e3 +
      frames[2]["frame_ms"].get<double>();
  bool reduced = false, blended = false;
  for (const auto& f : frames) {
    if (f["reduced"].get<bool>()) {
      reduced = true;
      EXPECT_EQ(f["width"], kWidth / 2);
    }
    blended = blended || f["blend"].get<bool>();
    // Every brick is read once: the coarse pass does not discard the fine bricks it receives.
    EXPECT_LE(f["loaded"].get<uint64_t>(), frames[0]["brick_leaves"].get<uint64_t>() +
                                               frames[1]["brick_leaves"].get<uint64_t>());
  }
  EXPECT_TRUE(reduced) << "no reduced-resolution frame while the camera moved";
  EXPECT_TRUE(blended) << "no refined frame was faded in";
  EXPECT_TRUE(frames.back()["complete"].get<bool>());
  std::cout << frames.size() << " frames rendered; the first fine cut had " << frames[0]["holes"]
            << " holes; coarse prefetch of " << frames[1]["brick_leaves"]
            << " brick(s); first frame on screen after " << first_ms << " ms with "
            << frames[2]["stand_ins"] << " stand-ins, " << frames[2]["holes"] << " holes\n";
}

// Real input: xdotool (X test extension) drags the mouse, turns the wheel and presses the
// screenshot and quit keys in the window, as a user would, instead of a --script. A drag orbits
// the camera and the opposite drag brings it back; the wheel zooms; Escape ends the viewer.
TEST_F(ViewerWindow, MouseDragWheelAndKeysFromTheXServer) {
  if (run("command -v xdotool").exit_code != 0)
    GTEST_SKIP() << "xdotool not installed (apt-get install xdotool)";
  const fs::path shots = dir / "input";
  fs::create_directories(shots);
  // Each step waits for the frames to settle (no blend, 64³ scene: a full frame takes
  // milliseconds) before the next screenshot key.
  const std::string driver = R"(
    set -u
    bin=$1 scene=$2 out=$3
    "$bin/svx-view" "$scene" --hide-ui --blend-ms 0 --screenshot-dir "$out" >"$out/view.log" 2>&1 &
    viewer=$!
    w=$(timeout 30 xdotool search --sync --onlyvisible --name "svx view" | head -1)
    [ -n "$w" ] || { echo "no svx view window"; kill $viewer; exit 1; }
    shot() {  # F12, then wait for screenshot number $1
      xdotool key --window "$w" F12
      for _ in $(seq 100); do [ -s "$out/svx-view-000$1.png" ] && return 0; sleep 0.1; done
      echo "screenshot $1 never appeared"; kill $viewer; exit 1
    }
    drag() {  # from (128, 96) by $1 pixels along x, in small steps
      # The viewer polls the cursor once a frame: let a frame see the pointer at the start
      # before the button goes down, or the jump there would count as part of the drag.
      xdotool mousemove --window "$w" 128 96
      sleep 0.3
      xdotool mousedown 1
      sleep 0.3
      for i in 1 2 3 4 5 6; do xdotool mousemove --window "$w" $((128 + $1 * i / 6)) 96; sleep 0.05; done
      sleep 0.3
      xdotool mouseup 1
      sleep 1.5
    }
    sleep 1.5
    shot 0
    drag 72
    shot 1
    drag -72
    shot 2
    xdotool mousemove --window "$w" 128 96 click 4 click 4 click 4
    sleep 1.5
    shot 3
    xdotool key --window "$w" Escape 2>/dev/null
    for _ in $(seq 100); do kill -0 $viewer 2>/dev/null || break; sleep 0.1; done
    wait $viewer
    echo "svx-view exit $?"
  )";
  std::ofstream(dir / "input.sh") << driver;
  const Result r = run("timeout 90 bash " + (dir / "input.sh").string() + " " + kBin + " " +
                       (dir / "a.toml").string() + " " + shots.string());
  ASSERT_NE(r.output.find("svx-view exit 0"), std::string::npos) << r.output;
  const Image start = read_png(shots / "svx-view-0000.png"),
              orbited = read_png(shots / "svx-view-0001.png"),
              back = read_png(shots / "svx-view-0002.png"),
              zoomed = read_png(shots / "svx-view-0003.png");
  ASSERT_EQ(start.width, kWidth);
  ASSERT_EQ(zoomed.width, kWidth);
  const std::size_t pixels = std::size_t(kWidth) * kHeight;
  const Diff turned = diff(start, orbited), returned = diff(start, back), zoom = diff(back, zoomed);
  std::cout << "drag changed " << turned.pixels << " px, drag back left " << returned.pixels
            << " px different, wheel changed " << zoom.pixels << " px\n";
  EXPECT_GT(turned.pixels, pixels / 20) << "the drag did not orbit the camera";
  // The opposite drag undoes the orbit up to float rounding of the angles.
  EXPECT_LT(returned.pixels, pixels / 1000) << "the opposite drag did not bring the view back";
  EXPECT_GT(zoom.pixels, pixels / 20) << "the wheel did not zoom";
}

// --level K (issue 11): the viewer draws exactly octree depth K, as svx-render --level K does,
// and the script's `level` command switches depths.
TEST_F(ViewerWindow, LevelShowsExactlyThatDepth) {
  const fs::path d = dir;
  const Result ref = run(kBin + "svx-render " + (d / "a.toml").string() + " --level 1 -o " +
                         (d / "ref_l1.png").string());
  ASSERT_EQ(ref.exit_code, 0) << ref.output;
  std::ofstream(d / "script_l.txt") << "wait_for_bricks 20\n"
                                    << "screenshot " << (d / "L1.png").string() << "\n"
                                    << "stats " << (d / "l1.json").string() << "\n"
                                    << "level 0\n"
                                    << "wait_for_bricks 20\n"
                                    << "stats " << (d / "l0.json").string() << "\n"
                                    << "level -1\n"
                                    << "wait_for_bricks 20\n"
                                    << "stats " << (d / "lod.json").string() << "\n"
                                    << "quit\n";
  const Result r = run("timeout 60 " + kBin + "svx-view " + (d / "a.toml").string() +
                       " --level 1 --script " + (d / "script_l.txt").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Diff diff_l1 = diff(shot("L1.png"), shot("ref_l1.png"));
  std::cout << "level 1 vs svx-render --level 1: max |Δ| " << diff_l1.max << "/255, "
            << diff_l1.pixels << " pixels differ\n";
  EXPECT_LE(diff_l1.max, 1);
  EXPECT_LE(double(diff_l1.pixels), 0.005 * kWidth * kHeight);
  const auto l1 = json("l1.json"), l0 = json("l0.json"), lod = json("lod.json");
  EXPECT_EQ(l1["level"], 1);
  EXPECT_EQ(l1["last_frame"]["cut"]["max_depth"], 1);
  EXPECT_EQ(l0["level"], 0);
  EXPECT_EQ(l0["last_frame"]["cut"]["max_depth"], 0);
  EXPECT_EQ(lod["level"], -1);
  EXPECT_EQ(lod["last_frame"]["cut"]["max_depth"], 2);  // the LOD cut reaches the leaves
}

}  // namespace
