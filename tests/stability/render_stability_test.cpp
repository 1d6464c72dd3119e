// Hard cases of both render backends (ARCHITECTURE §5): rays along the axes, through brick edges
// and corners, parallel to split planes through voxel centres and cell faces, grazing the volume;
// cameras inside the volume, on its faces, edges and corners, and exactly on brick corners;
// degenerate images and fields of view; image sizes off the tile and CUDA block grid; frames of
// changing size and transfer function on one renderer; opaque and zero extinction; 16-bit labels
// at 65535; a sparse database past 2³² voxels with non-cubic dims; fixed-level cuts.
//
// Every render case is instantiated once per backend (Backend/<suite>.<case>/Cpu and …/Cuda).
// Each frame is finite, within a stated error of the exact analytic render
// (tests/support/render_databases.h) and deterministic: bit-identical on one and two TBB
// threads on the CPU, bit-identical run to run on CUDA. A CUDA frame is also compared with the
// CPU frame of the same settings (expect_matches_cpu). The CUDA instances skip, with the reason,
// where CUDA cannot run (no device, or svx built without nvcc).

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <ostream>
#include <string>
#include <tuple>

#include "accuracy/image_metrics.h"
#include "accuracy/plane_metrics.h"
#include "db/database_reader.h"
#include "render/render_names.h"
#include "render/renderer.h"
#include "tests/support/render_databases.h"

namespace svx::render {

// GoogleTest (and the CTest names gtest_discover_tests makes) print a parameter through
// PrintTo, found by argument-dependent lookup in BackendKind's namespace; the default is its
// bytes.
static void PrintTo(BackendKind kind, std::ostream* os) {
  *os << (kind == BackendKind::kCpu ? "cpu" : "cuda");
}

namespace {

using namespace svx::render::testing;

const char* backend_name(BackendKind kind) {
  return kind == BackendKind::kCpu ? "Cpu" : "Cuda";
}

// Why the CUDA backend cannot run here, or "" when it can. Probed once, so every CUDA instance
// skips with the same reason; any error other than DeviceError is a failure, not a skip.
const std::string& cuda_unavailable() {
  static const std::string reason = [] {
    try {
      make_cuda_backend();
      return std::string();
    } catch (const DeviceError& e) {
      return std::string(e.what());
    }
  }();
  return reason;
}

FrameSettings settings(const CameraView& cam, float tol, Mode mode, uint32_t effects = 0,
                       uint32_t max_depth = 0xFFFFFFFFu) {
  FrameSettings fs;
  fs.camera = cam;
  fs.cut.pixel_tolerance = tol;
  fs.params.mode = mode;
  fs.effects = effects;
  fs.cut.max_depth = max_depth;
  return fs;
}

// Finite, premultiplied colour within [0, α], α within [0, 1].
void expect_sane(const std::vector<Rgba>& img, const char* what) {
  for (std::size_t i = 0; i < img.size(); ++i) {
    const Rgba& p = img[i];
    ASSERT_TRUE(std::isfinite(p.r) && std::isfinite(p.g) && std::isfinite(p.b) &&
                std::isfinite(p.a))
        << what << " pixel " << i;
    ASSERT_GE(p.a, 0.0f) << what;
    ASSERT_LE(p.a, 1.0001f) << what;
    ASSERT_GE(std::min({p.r, p.g, p.b}), 0.0f) << what;
  }
}

bool identical(const std::vector<Rgba>& a, const std::vector<Rgba>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Rgba)) == 0;
}

// CUDA against CPU. Both backends run the same per-ray code (render/ray_caster.h) on the same
// cut, bricks and transfer table, so they differ only in how floating point is evaluated: nvcc
// contracts a·b + c into FMAs (g++ for plain x86-64 has no FMA to contract into), and CUDA's
// expf/powf are within 2/4 ulp where glibc's are within 1. Through the well-conditioned
// arithmetic of one ray that is expected to stay of order 1e-6 to 1e-5 a channel, so
// kRoundingBound = 1e-3 is a wide margin. A ray that passes within rounding of a decision (the
// side of a split plane, the axis of a DDA step or the cell it starts in, the opacity cutoff, the
// step count of a trilinear leaf) may branch the other way on one backend and change by up to
// one segment's contribution. Such pixels are rare: docs/RESULTS.md's 1920×1080 frames of a
// 2048³ volume differ by max |Δ| 1.05e-2 at RMSE 2.8e-5 (split) and 9.6e-2 at 1.4e-4
// (trilinear); even if all of the split RMSE sat in pixels just over 1e-3, they would be under
// 0.1 % of the frame. So at most max(2, 1 %) of a frame's pixels may exceed the bound; a
// systematic defect (a wrong kernel, pixel index or buffer) moves far more. The CUDA frame is
// also held to its case's analytic bound on its own, which bounds what those few pixels can do.
constexpr double kRoundingBound = 1e-3;

void expect_matches_cpu(const std::vector<Rgba>& cuda, const std::vector<Rgba>& cpu,
                        const char* what) {
  ASSERT_EQ(cuda.size(), cpu.size()) << what;
  double sum = 0, max_abs = 0;
  std::size_t outliers = 0;
  for (std::size_t i = 0; i < cuda.size(); ++i) {
    const float d[4] = {cuda[i].r - cpu[i].r, cuda[i].g - cpu[i].g, cuda[i].b - cpu[i].b,
                        cuda[i].a - cpu[i].a};
    double m = 0;
    for (float x : d) {
      sum += double(x) * double(x);
      m = std::max(m, double(std::abs(x)));
    }
    max_abs = std::max(max_abs, m);
    if (!(m <= kRoundingBound)) ++outliers;  // NaN counts
  }
  const double rmse = cuda.empty() ? 0.0 : std::sqrt(sum / double(4 * cuda.size()));
  std::printf("[measured] %s: cuda vs cpu rmse %.3g max %.3g, %zu of %zu pixels over %.0e\n", what,
              rmse, max_abs, outliers, cuda.size(), kRoundingBound);
  EXPECT_LE(outliers, std::max<std::size_t>(2, cuda.size() / 100))
      << what << ": CUDA and CPU differ by more than " << kRoundingBound << " in " << outliers
      << " of " << cuda.size() << " pixels (max " << max_abs << ")";
}

// What a render case runs: the renderer of the backend under test and, for CUDA, a CPU renderer
// of the same database and transfer function, so every CUDA frame is checked against the CPU's.
class Subject {
 public:
  Subject(const fs::path& db, BackendKind kind) : kind_(kind), r_(db, options(kind)) {
    if (kind == BackendKind::kCuda) cpu_.emplace(db, options(BackendKind::kCpu));
  }
  Renderer& renderer() { return r_; }
  const DatabaseHeader& header() const { return r_.header(); }
  const std::vector<Rgba>& table() const { return r_.transfer_table().entries(); }
  void set_transfer_function(const TransferFunction& tf) {
    r_.set_transfer_function(tf);
    if (cpu_) cpu_->set_transfer_function(tf);
  }
  // One frame (on `threads` TBB threads when > 0, CPU only); a CUDA frame is also compared with
  // the CPU's.
  std::vector<Rgba> frame(const FrameSettings& fs, const char* what, int threads = 0,
                          FrameStats* stats = nullptr) {
    std::vector<Rgba> img = render(fs, threads, stats);
    if (cpu_) {
      std::vector<Rgba> ref;
      cpu_->render(fs, ref);
      expect_matches_cpu(img, ref, what);
    }
    return img;
  }
  // One frame rendered twice must be the same bytes. On the CPU on one and two TBB threads: the
  // schedule must not leak into the image. On CUDA (one thread a pixel, no atomics, no thread
  // count to vary) run to run, the second frame from the warm cache: a difference is a race or a
  // read of memory no upload wrote.
  std::vector<Rgba> deterministic(const FrameSettings& fs, const char* what) {
    const bool cpu = kind_ == BackendKind::kCpu;
    std::vector<Rgba> a = frame(fs, what, cpu ? 1 : 0);
    EXPECT_TRUE(identical(a, render(fs, cpu ? 2 : 0, nullptr)))
        << what << (cpu ? ": 1 vs 2 threads" : ": run to run");
    return a;
  }

 private:
  static RendererOptions options(BackendKind kind) {
    RendererOptions o;
    o.backend = kind;
    return o;
  }
  std::vector<Rgba> render(const FrameSettings& fs, int threads, FrameStats* stats) {
    std::optional<tbb::global_control> limit;
    if (threads > 0)
      limit.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    std::vector<Rgba> img;
    const FrameStats s = r_.render(fs, img);
    if (stats != nullptr) *stats = s;
    return img;
  }
  BackendKind kind_;
  Renderer r_;
  std::optional<Renderer> cpu_;
};

// Every render case runs once per backend; the CUDA instance skips where CUDA cannot run.
class BackendTest : public ::testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    if (GetParam() == BackendKind::kCuda && !cuda_unavailable().empty())
      GTEST_SKIP() << "CUDA backend unavailable: " << cuda_unavailable();
  }
  BackendKind backend() const { return GetParam(); }
  Subject subject(const fs::path& db) const { return Subject(db, backend()); }
};

std::string backend_param_name(const ::testing::TestParamInfo<BackendKind>& info) {
  return backend_name(info.param);
}

// A slab whose faces run exactly through voxel centres (z = 16.5, 23.5) and one whose faces
// are cell faces (z = 16, 24), in separate volumes.
synth::Scene slab_scene(double lo, double hi) {
  synth::Scene s;
  s.dims = {40, 40, 40};
  s.kind = ValueKind::kLabel;
  s.shapes.push_back({synth::Slab{{0, 0, 1}, 0.5 * (lo + hi), hi - lo}, 1});
  return s;
}

// The databases are built once for both backends (a value-parameterised suite is one suite).
class StabilityRender : public BackendTest {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(temp_dir("stability"));
    sphere_split_ = new fs::path(build_split_db(sphere_scene(), *dir_ / "", 2, 2, 8));
    // Every case's bound rests on this database: its content CRC names it across machines.
    std::printf("[measured] sphere database: content crc %08x\n",
                DatabaseReader(*sphere_split_).scan().content_crc);
    sphere_nearest_ = new fs::path(
        build_grid_db(sphere_scene(), *dir_ / "nearest", 16, Reconstruction::kNearest));
    synth::Scene li = sphere_scene();
    li.kind = ValueKind::kIntensity;
    li.shapes[0].value = 200;
    sphere_linear_ = new fs::path(build_grid_db(li, *dir_ / "linear", 16, Reconstruction::kLinear));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete sphere_split_;
    delete sphere_nearest_;
    delete sphere_linear_;
  }
  static TransferFunction sphere_tf(float ext = 0.05f) {
    return labels_tf({{1, {1.0f, 0.5f, 0.2f}, ext}});
  }
  static TransferFunction linear_tf() {
    TransferFunction tf;
    tf.kind = ValueKind::kIntensity;
    tf.points = {
        {0, {1, 0.5f, 0.2f}, 0.0f}, {99, {1, 0.5f, 0.2f}, 0.0f}, {101, {1, 0.5f, 0.2f}, 0.05f}};
    return tf;
  }
  // Renders the split sphere with `cam`: sane, deterministic, within `rmse` of the analytic
  // render (and, on CUDA, of the CPU frame).
  ReferenceError check_sphere(const CameraView& cam, double rmse, const std::string& what,
                              float tol = 0.05f) {
    Subject s = subject(*sphere_split_);
    s.set_transfer_function(sphere_tf());
    const auto img = s.deterministic(settings(cam, tol, Mode::kSplit), what.c_str());
    expect_sane(img, what.c_str());
    const ReferenceError e =
        compare_to_reference(img, analytic_render(sphere_scene(), cam, s.table()));
    std::printf("[measured] %s %s: rmse %.5f max %.4f\n", backend_name(backend()), what.c_str(),
                e.rmse, e.max_abs);
    EXPECT_LT(e.rmse, rmse) << what;
    return e;
  }
  static fs::path* dir_;
  static fs::path* sphere_split_;
  static fs::path* sphere_nearest_;
  static fs::path* sphere_linear_;
};
fs::path* StabilityRender::dir_ = nullptr;
fs::path* StabilityRender::sphere_split_ = nullptr;
fs::path* StabilityRender::sphere_nearest_ = nullptr;
fs::path* StabilityRender::sphere_linear_ = nullptr;

// The render cases' database, built on 1 and on 16 TBB threads (an arena of 16 on any machine):
// the same bytes, so a bound measured on one machine holds on another.
TEST(StabilityRenderDatabase, SameOnOneAndSixteenThreads) {
  const fs::path dir = temp_dir("stability-threads");
  uint32_t crc[2] = {};
  for (int i = 0; i < 2; ++i) {
    const int threads = i == 0 ? 1 : 16;
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    tbb::task_arena arena(threads);
    fs::create_directories(dir / std::to_string(threads));
    arena.execute([&] {
      crc[i] =
          DatabaseReader(build_split_db(sphere_scene(), dir / std::to_string(threads), 2, 2, 8))
              .scan()
              .content_crc;
    });
  }
  std::printf("[measured] sphere database: content crc %08x (1 thread), %08x (16)\n", crc[0],
              crc[1]);
  EXPECT_EQ(crc[0], crc[1]);
  fs::remove_all(dir);
}

// Leaf nodes are 16 voxels wide (S = 8, N = 2): x, y, z = 16, 32, 48 are brick faces.
TEST_P(StabilityRender, RaysAlongEveryAxisDirection) {
  const float c = 32.0f;
  const Float3 eyes[6] = {{-40, c, c}, {104, c, c}, {c, -40, c},
                          {c, 104, c}, {c, c, -40}, {c, c, 104}};
  for (int i = 0; i < 6; ++i) {
    const Float3 up = i < 4 ? Float3{0, 0, 1} : Float3{0, 1, 0};
    check_sphere(make_camera(eyes[i], {c, c, c}, up, 50, 33, 33), 0.025, "axis");
  }
}

TEST_P(StabilityRender, RaysAlongBrickEdgeLines) {
  // Centre pixel rays exactly along x = y = 16, x = z = 48 and y = z = 32 (brick edge lines).
  check_sphere(make_camera({16, 16, -50}, {16, 16, 32}, {0, 1, 0}, 50, 33, 33), 0.025, "edge_z");
  check_sphere(make_camera({-50, 48, 48}, {32, 48, 48}, {0, 0, 1}, 50, 33, 33), 0.025, "edge_x");
  check_sphere(make_camera({32, -50, 32}, {32, 16, 32}, {0, 0, 1}, 50, 33, 33), 0.025, "edge_y");
}

TEST_P(StabilityRender, RaysThroughBrickCorners) {
  // The main diagonal passes through the brick corners (16,16,16), (32,32,32), (48,48,48).
  check_sphere(make_camera({-16, -16, -16}, {64, 64, 64}, {0, 0, 1}, 50, 33, 33), 0.025,
               "corner_diagonal");
  check_sphere(make_camera({80, -16, -16}, {0, 64, 64}, {0, 0, 1}, 50, 33, 33), 0.025,
               "anti_diagonal");
  // Face diagonal through the corner line x = y at z = 32 (a brick face).
  check_sphere(make_camera({-16, -16, 32}, {64, 64, 32}, {0, 0, 1}, 50, 33, 33), 0.025,
               "face_diagonal");
}

TEST_P(StabilityRender, CameraInsideTheVolume) {
  check_sphere(make_camera({60, 60, 60}, {30, 30, 30}, {0, 0, 1}, 70, 41, 41), 0.025,
               "inside_volume");
  check_sphere(make_camera({31, 32, 31}, {0, 0, 0}, {0, 0, 1}, 90, 41, 41), 0.025, "inside_sphere");
}

TEST_P(StabilityRender, CameraExactlyOnBrickAndCellCorners) {
  check_sphere(make_camera({16, 16, 16}, {40, 40, 40}, {0, 0, 1}, 80, 41, 41), 0.025,
               "on_brick_corner");
  check_sphere(make_camera({32, 32, 32}, {0, 10, 64}, {0, 0, 1}, 80, 41, 41), 0.025,
               "on_brick_corner_in_sphere");
  check_sphere(make_camera({2, 4, 6}, {40, 40, 40}, {0, 0, 1}, 80, 41, 41), 0.025,
               "on_cell_corner");
}

TEST_P(StabilityRender, CameraOnVolumeFacesEdgesAndCorners) {
  check_sphere(make_camera({0, 32, 32}, {64, 32, 32}, {0, 0, 1}, 70, 41, 41), 0.025, "on_face_x0");
  check_sphere(make_camera({64, 32, 32}, {0, 32, 32}, {0, 0, 1}, 70, 41, 41), 0.025, "on_face_x64");
  check_sphere(make_camera({0, 0, 32}, {64, 64, 32}, {0, 0, 1}, 70, 41, 41), 0.025, "on_edge");
  check_sphere(make_camera({0, 0, 0}, {64, 64, 64}, {0, 0, 1}, 70, 41, 41), 0.025, "on_corner");
  check_sphere(make_camera({64, 64, 64}, {0, 0, 0}, {0, 0, 1}, 70, 41, 41), 0.025, "on_far_corner");
}

TEST_P(StabilityRender, CameraOnFaceLookingOutSeesNothing) {
  Subject s = subject(*sphere_split_);
  s.set_transfer_function(sphere_tf());
  for (const CameraView& cam :
       {make_camera({0, 32, 32}, {-10, 32, 32}, {0, 0, 1}, 60, 21, 21),
        make_camera({64, 64, 64}, {100, 100, 100}, {0, 0, 1}, 40, 21, 21)}) {
    const auto img = s.frame(settings(cam, 0.05f, Mode::kSplit), "looking_out");
    expect_sane(img, "looking_out");
    for (const Rgba& p : img) ASSERT_EQ(p.a, 0.0f);
  }
}

TEST_P(StabilityRender, GrazingRaysAlongAVolumeFace) {
  // Rays within 1e-3 … 1e-6 rad of the face z = 64 (and exactly in it).
  for (float tilt : {1e-3f, 1e-5f, 1e-6f, 0.0f}) {
    const CameraView cam =
        make_camera({-200, 32, 64.0f + 200 * tilt}, {32, 32, 64}, {0, 0, 1}, 10, 33, 33);
    check_sphere(cam, 0.03, "grazing");
  }
}

TEST_P(StabilityRender, RaysMissingTheVolumeGiveZero) {
  Subject s = subject(*sphere_split_);
  s.set_transfer_function(sphere_tf());
  const CameraView cam = make_camera({-100, -100, 200}, {-200, -200, 300}, {0, 0, 1}, 30, 24, 24);
  const auto img = s.frame(settings(cam, 1.0f, Mode::kSplit), "missing");
  for (const Rgba& p : img) ASSERT_TRUE(p.r == 0 && p.g == 0 && p.b == 0 && p.a == 0);
}

TEST_P(StabilityRender, OpaqueExtinctionStaysBounded) {
  Subject s = subject(*sphere_split_);
  s.set_transfer_function(labels_tf({{1, {1, 1, 1}, kOpaqueExtinction}}));
  const CameraView cam = make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 48, 48);
  for (uint32_t e = 0; e < kEffectCount; ++e) {
    expect_sane(s.frame(settings(cam, 1.0f, Mode::kSplit, e), "opaque"), "opaque");
  }
  const auto img = s.frame(settings(cam, 0.05f, Mode::kSplit), "opaque");
  const ReferenceError err =
      compare_to_reference(img, analytic_render(sphere_scene(), cam, s.table()));
  EXPECT_LT(err.rmse, 0.1);  // opaque: only silhouette pixels differ
}

TEST_P(StabilityRender, ZeroExtinctionEverywhereIsExactlyEmpty) {
  Subject s = subject(*sphere_split_);
  s.set_transfer_function(labels_tf({{1, {1, 1, 1}, 0.0f}}));
  const CameraView cam = make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 32, 32);
  const auto img = s.frame(settings(cam, 0.05f, Mode::kSplit, kShading), "zero_extinction");
  for (const Rgba& p : img) ASSERT_TRUE(p.r == 0 && p.a == 0);
}

// The name predates the CUDA instance: there the frames are compared run to run.
TEST_P(StabilityRender, SplitFramesAreThreadIndependentWithEveryEffect) {
  Subject s = subject(*sphere_split_);
  s.set_transfer_function(sphere_tf(0.3f));
  const CameraView cam = make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 40, 40);
  for (uint32_t e = 0; e < kEffectCount; ++e) {
    const std::string what = "effects " + std::to_string(e);
    expect_sane(s.deterministic(settings(cam, 1.0f, Mode::kSplit, e), what.c_str()), what.c_str());
  }
}

TEST_P(StabilityRender, NearestAndTrilinearAreThreadIndependentAtBrickEdges) {
  const CameraView cams[] = {make_camera({16, 16, -50}, {16, 16, 32}, {0, 1, 0}, 50, 33, 33),
                             make_camera({-16, -16, -16}, {64, 64, 64}, {0, 0, 1}, 50, 33, 33),
                             make_camera({60, 60, 60}, {30, 30, 30}, {0, 0, 1}, 70, 33, 33)};
  Subject n = subject(*sphere_nearest_);
  n.set_transfer_function(sphere_tf());
  Subject l = subject(*sphere_linear_);
  l.set_transfer_function(linear_tf());
  for (const CameraView& cam : cams) {
    for (uint32_t e : {0u, uint32_t(kShading | kSpecular)}) {
      expect_sane(n.deterministic(settings(cam, 0.05f, Mode::kNearest, e), "nearest"), "nearest");
      expect_sane(l.deterministic(settings(cam, 0.05f, Mode::kTrilinear, e), "trilinear"),
                  "trilinear");
    }
    const ReferenceError en =
        compare_to_reference(n.frame(settings(cam, 0.05f, Mode::kNearest), "nearest"),
                             analytic_render(sphere_scene(), cam, n.table()));
    EXPECT_LT(en.rmse, 0.03);
  }
}

TEST_P(StabilityRender, DegenerateImageSizesAndFieldsOfView) {
  check_sphere(make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 1, 1), 0.05, "1x1");
  check_sphere(make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 1, 64), 0.05, "1x64");
  check_sphere(make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 64, 1), 0.05, "64x1");
  check_sphere(make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 0.5f, 17, 17), 0.05, "fov_0.5");
  check_sphere(make_camera({32, 32, 32}, {0, 0, 0}, {0, 0, 1}, 175.0f, 31, 31), 0.05, "fov_175");
}

// Work items run tile by tile (8 × 8 pixels, render/frame_view.h) and the CUDA launch has blocks
// of 128 items (2 tiles): sizes smaller than a tile, with partial tiles on the right and bottom,
// exactly one block, single rows and columns over many blocks, and a row 70001 pixels wide (past
// 2¹⁶, where a pixel or tile index kept in 16 bits, or a launch laid out over a grid's y or z
// (at most 65535 blocks), would break). The analytic bound catches a pixel traced twice,
// never, or stored at another pixel's index. The horizontal field of view is 40° whatever the
// aspect (make_camera's angle is vertical), so the sphere spans the wide rows.
TEST_P(StabilityRender, ImageSizesOffTheTileAndBlockGrid) {
  const int sizes[][2] = {{7, 5},   {9, 17},  {8, 16},  {16, 8},
                          {127, 1}, {1, 129}, {129, 3}, {70001, 1}};
  for (const auto& wh : sizes) {
    const double aspect = double(wh[0]) / double(wh[1]);
    const double half = std::atan(std::tan(20.0 * M_PI / 180.0) / std::max(1.0, aspect));
    const float fov = float(2.0 * half * 180.0 / M_PI);
    const std::string what = std::to_string(wh[0]) + "x" + std::to_string(wh[1]);
    check_sphere(make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, fov, wh[0], wh[1]), 0.05,
                 what);
  }
}

// One renderer across frames of changing size, effects, counters and transfer function: the
// backends reuse their image, counter and table buffers (CUDA's device arrays only grow and the
// table is uploaded when it changes), so a frame must not depend on what the previous frames
// left there. Each must be, byte for byte, the frame a fresh renderer gives.
TEST_P(StabilityRender, FramesOfChangingSizeAndTransferFunction) {
  const TransferFunction tfs[2] = {sphere_tf(), labels_tf({{1, {0.2f, 0.9f, 0.4f}, 0.3f}})};
  struct Step {
    int w, h, tf;
    uint32_t effects;
    bool count_steps;
  } steps[] = {{64, 48, 0, 0, true},      {7, 5, 0, 0, false},
               {1, 1, 0, kShading, true}, {33, 65, 1, kShading | kSpecular, true},
               {64, 48, 1, 0, false},     {80, 50, 0, kFog, true},
               {64, 48, 0, 0, true}};
  Subject s = subject(*sphere_split_);
  int current = -1;
  for (const Step& st : steps) {
    if (st.tf != current) s.set_transfer_function(tfs[st.tf]);
    current = st.tf;
    const std::string what = "changing " + std::to_string(st.w) + "x" + std::to_string(st.h);
    FrameSettings fs =
        settings(make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, st.w, st.h), 0.05f,
                 Mode::kSplit, st.effects);
    fs.count_steps = st.count_steps;
    const auto img = s.frame(fs, what.c_str());
    expect_sane(img, what.c_str());
    Subject fresh = subject(*sphere_split_);
    fresh.set_transfer_function(tfs[st.tf]);
    EXPECT_TRUE(identical(img, fresh.frame(fs, what.c_str()))) << what;
  }
}

// Rays exactly parallel to split planes that pass through voxel centres, and to planes on cell
// faces, at heights exactly in the planes.
TEST_P(StabilityRender, RaysParallelToSplitPlanes) {
  struct Case {
    double lo, hi;
    const char* name;
  } cases[] = {{16.5, 23.5, "planes_through_voxel_centres"}, {16.0, 24.0, "planes_on_cell_faces"}};
  for (const Case& c : cases) {
    const synth::Scene scene = slab_scene(c.lo, c.hi);
    // Both backends' instances build into their own folder (the suite's folder is shared).
    const fs::path d = *dir_ / (std::string(c.name) + "-" + backend_name(backend()));
    fs::create_directories(d);
    Subject s = subject(build_split_db(scene, d, 2, 2, 8));
    s.set_transfer_function(labels_tf({{1, {0.3f, 0.8f, 1.0f}, 0.03f}}));
    for (float z : {float(c.lo), float(c.hi), 20.0f}) {
      const CameraView cam = make_camera({-40, 20, z}, {20, 20, z}, {0, 0, 1}, 30, 41, 41);
      const auto one =
          s.deterministic(settings(cam, 0.05f, Mode::kSplit, kShading | kBoundary), c.name);
      expect_sane(one, c.name);
      // A ray exactly in a face of the closed slab is a measure-zero tie: the analytic render
      // counts it inside, the renderer may resolve it to either side. The frame must match the
      // exact render of the camera moved by ±1e-3 voxel off the face, or at the face.
      const auto img = s.frame(settings(cam, 0.05f, Mode::kSplit), c.name);
      double best = 1e9;
      for (float dz : {0.0f, -1e-3f, 1e-3f}) {
        const CameraView moved =
            make_camera({-40, 20, z + dz}, {20, 20, z + dz}, {0, 0, 1}, 30, 41, 41);
        best = std::min(best,
                        compare_to_reference(img, analytic_render(scene, moved, s.table())).rmse);
      }
      std::printf("[measured] %s %s z=%.1f: rmse %.5f\n", backend_name(backend()), c.name, z, best);
      EXPECT_LT(best, 0.05) << c.name << " z " << z;
    }
  }
}

TEST_P(StabilityRender, FlatVolumeOneVoxelThick) {
  synth::Scene scene;
  scene.dims = {48, 40, 1};
  scene.kind = ValueKind::kLabel;
  scene.shapes.push_back({synth::Sphere{{20.3, 18.1, 0.5}, 11.2}, 1});
  const fs::path d = *dir_ / (std::string("flat-") + backend_name(backend()));
  fs::create_directories(d);
  Subject s = subject(build_split_db(scene, d, 2, 2, 8));
  s.set_transfer_function(labels_tf({{1, {1, 1, 1}, 2.0f}}));
  const CameraView cam = make_camera({24, 20, 60}, {24, 20, 0.5f}, {0, 1, 0}, 50, 48, 48);
  const auto img = s.deterministic(settings(cam, 0.05f, Mode::kSplit), "flat");
  expect_sane(img, "flat");
  const ReferenceError e = compare_to_reference(img, analytic_render(scene, cam, s.table()));
  EXPECT_LT(e.rmse, 0.08);
}

// Anisotropic spacing 1 : 1 : 5 (issue 15; the build's case is StabilityBuild.AnisotropicOne
// ToFiveCtIsThreadIndependent): a 40 × 40 × 40 world sampled at 40 × 40 × 8 voxels, a sphere and
// an oblique slab 8 units thick, i.e. under 2 voxels along z. From along each axis and
// obliquely, split and nearest (labels), trilinear and split (the same world as intensities)
// are sane, deterministic and within a bound of the exact render; shaded frames (the gradient
// scaled per axis) sane and deterministic. The yardstick of label split is the nearest render
// of the same samples, the voxels themselves: split's error may exceed it by 30 % (measured
// 7–14 %); intensity split may not exceed trilinear on the full-resolution pyramid by 5 %
// (measured 0.75–0.89× of it). With
// the overlap of 2 samples on every axis, 10 units along z, the plate had material on both of
// its sides in most windows and split's error was 1.8–3.4× nearest's (holes and streaks); the
// overlap per axis in world units (world_overlap: 2, 2, 0 here) removed that.
TEST_P(StabilityRender, AnisotropicSpacingOneToFive) {
  auto world = [](ValueKind kind) {
    synth::Scene scene;
    scene.dims = {40, 40, 8};
    scene.spacing = {1.0, 1.0, 5.0};
    scene.kind = kind;
    const bool labels = kind == ValueKind::kLabel;
    scene.shapes.push_back({synth::Sphere{{19.3, 20.6, 18.7}, 11.4}, labels ? 1.0 : 200.0});
    scene.shapes.push_back(
        {synth::Slab{synth::normalized({0.35, -0.2, 0.9}), 25.0, 8.0}, labels ? 2.0 : 120.0});
    return scene;
  };
  const synth::Scene labels = world(ValueKind::kLabel), intensities = world(ValueKind::kIntensity);
  TransferFunction ramp;
  ramp.kind = ValueKind::kIntensity;
  ramp.points = {{0, {1.0f, 0.6f, 0.2f}, 0.0f},    {60, {1.0f, 0.6f, 0.2f}, 0.0f},
                 {100, {0.2f, 0.5f, 1.0f}, 0.12f}, {140, {0.2f, 0.5f, 1.0f}, 0.12f},
                 {180, {1.0f, 0.6f, 0.2f}, 0.08f}, {255, {1.0f, 0.6f, 0.2f}, 0.08f}};
  auto db_of = [&](const synth::Scene& scene, Reconstruction r) {
    const fs::path d =
        *dir_ / (std::string("spacing-") + std::string(reconstruction_name(r)) + "-" +
                 std::string(value_kind_name(scene.kind)) + "-" + backend_name(backend()));
    fs::create_directories(d);
    const fs::path db = build_db(scene, d, r, 2, 2, 8);
    EXPECT_EQ(DatabaseReader(db).header().spacing[2], 5.0);
    return db;
  };
  const TransferFunction label_tf =
      labels_tf({{1, {1.0f, 0.6f, 0.2f}, 0.08f}, {2, {0.2f, 0.5f, 1.0f}, 0.12f}});
  Subject split = subject(db_of(labels, Reconstruction::kSplit));
  Subject nearest = subject(db_of(labels, Reconstruction::kNearest));
  Subject linear = subject(db_of(intensities, Reconstruction::kLinear));
  Subject split_i = subject(db_of(intensities, Reconstruction::kSplit));
  split_i.set_transfer_function(ramp);
  split.set_transfer_function(label_tf);
  nearest.set_transfer_function(label_tf);
  linear.set_transfer_function(ramp);
  const Float3 eyes[] = {{20, 20, 110}, {-60, 20.5f, 20}, {19.5f, -60, 20}, {-35, -45, 75}};
  const char* views[] = {"down z", "along x", "along y", "oblique"};
  for (int v = 0; v < 4; ++v) {
    const CameraView cam = make_camera(eyes[v], {20, 20, 20}, {0, 1, 0.3f}, 40, 48, 48);
    double error[4];
    int k = 0;
    for (auto [s, mode, scene] :
         {std::tuple{&split, Mode::kSplit, &labels}, std::tuple{&nearest, Mode::kNearest, &labels},
          std::tuple{&linear, Mode::kTrilinear, &intensities},
          std::tuple{&split_i, Mode::kSplit, &intensities}}) {
      const std::string what = std::string(mode_name(mode)) + " " +
                               std::string(value_kind_name(scene->kind)) + ", spacing 1:1:5, " +
                               views[v];
      const auto img = s->deterministic(settings(cam, 0.05f, mode), what.c_str());
      expect_sane(img, what.c_str());
      error[k] = compare_to_reference(img, analytic_render(*scene, cam, s->table())).rmse;
      std::printf("[measured] %s %s: rmse %.5f\n", backend_name(backend()), what.c_str(), error[k]);
      EXPECT_LT(error[k], 0.12) << what;
      const std::string shaded = what + ", shaded";
      expect_sane(
          s->deterministic(settings(cam, 0.05f, mode, kShading | kBoundary), shaded.c_str()),
          shaded.c_str());
      ++k;
    }
    EXPECT_LE(error[0], 1.3 * error[1] + 0.005)
        << views[v] << ": split " << error[0] << " against the voxels' own " << error[1];
    EXPECT_LE(error[3], 1.05 * error[2])
        << views[v] << ": split intensities " << error[3] << " against trilinear " << error[2];
  }
}

TEST_P(StabilityRender, SixteenBitLabelsAtTheTopOfTheRange) {
  synth::Scene scene;
  scene.dims = {32, 32, 32};
  scene.kind = ValueKind::kLabel;
  scene.type = VoxelType::kU16;
  scene.background = 0;
  scene.shapes.push_back({synth::Box{{4.5, 4.5, 4.5}, {20.5, 27.5, 20.5}}, 65535});
  scene.shapes.push_back({synth::Sphere{{22.2, 15.1, 19.6}, 7.7}, 65534});
  const fs::path d = *dir_ / (std::string("u16-") + backend_name(backend()));
  fs::create_directories(d);
  Subject s = subject(build_split_db(scene, d, 2, 2, 8));
  ASSERT_EQ(s.header().value_bits, 16);
  s.set_transfer_function(labels_tf({{65535, {1, 0, 0}, 0.2f}, {65534, {0, 0, 1}, 0.2f}}));
  ASSERT_EQ(s.table().size(), 65536u);
  const CameraView cam = make_camera({-30, -20, 50}, {16, 16, 16}, {0, 0, 1}, 40, 48, 48);
  const auto img = s.deterministic(settings(cam, 0.05f, Mode::kSplit), "u16");
  expect_sane(img, "u16");
  const ReferenceError e = compare_to_reference(img, analytic_render(scene, cam, s.table()));
  std::printf("[measured] %s u16 labels: rmse %.5f\n", backend_name(backend()), e.rmse);
  EXPECT_LT(e.rmse, 0.08);
  for (const Rgba& p : img) ASSERT_EQ(p.g, 0.0f);  // no value between the two labels appears
}

TEST_P(StabilityRender, FixedLevelCutsStopAtTheRequestedDepth) {
  Subject s = subject(*sphere_split_);
  s.set_transfer_function(sphere_tf());
  const CameraView cam = make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 48, 48);
  const auto ref = analytic_render(sphere_scene(), cam, s.table());
  double previous = 1e9;
  for (uint32_t d = 0; d < s.header().depth_count; ++d) {
    FrameStats st;
    const auto img = s.frame(settings(cam, 0.0f, Mode::kSplit, 0, d), "level", 0, &st);
    expect_sane(img, "level");
    EXPECT_EQ(st.cut.max_depth, int(d));
    const double e = compare_to_reference(img, ref).rmse;
    EXPECT_LT(e, 0.2);
    previous = std::min(previous, e);
  }
  EXPECT_LT(previous, 0.02);
}

// An inner node whose own cells are uniform (the dominant value of a thin structure is the
// background) still has the structure below it: its summary covers its subtree
// (docs/FORMAT.md §5), so it is not constant and the default cut descends to the slab — the
// same as with refine_constant.
TEST_P(StabilityRender, ConstantInnerNodesWithDetailBelow) {
  synth::Scene scene;
  scene.dims = {64, 64, 64};
  scene.kind = ValueKind::kLabel;
  scene.shapes.push_back({synth::Slab{synth::normalized({0.2, 0.3, 1.0}), 30.3, 1.3}, 1});
  const fs::path d = *dir_ / (std::string("thin-") + backend_name(backend()));
  fs::create_directories(d);
  Subject s = subject(build_split_db(scene, d, 2, 2, 8));
  s.set_transfer_function(labels_tf({{1, {1, 0.6f, 0.1f}, 0.5f}}));
  const auto root = s.renderer().database().node({0, 0, 0, 0});
  ASSERT_TRUE(root.has_value());
  EXPECT_FALSE(root->is_constant()) << "the root's summary must cover the slab below it";
  EXPECT_EQ(root->max_value, 1);
  const CameraView cam = make_camera({-40, -70, 90}, {32, 32, 32}, {0, 0, 1}, 40, 48, 48);
  const auto ref = analytic_render(scene, cam, s.table());
  FrameSettings fs = settings(cam, 0.05f, Mode::kSplit);
  FrameStats a;
  const auto keep = s.frame(fs, "default", 0, &a);
  fs.cut.refine_constant = true;
  const auto refined = s.frame(fs, "refined");
  expect_sane(keep, "default");
  expect_sane(refined, "refined");
  EXPECT_GT(a.cut.brick_leaves, 0u);
  EXPECT_EQ(a.cut.max_depth, int(s.header().depth_count) - 1);
  const double ek = compare_to_reference(keep, ref).rmse,
               er = compare_to_reference(refined, ref).rmse;
  std::printf(
      "[measured] %s thin slab under a uniform root: rmse default cut %.4f, refine_constant %.4f\n",
      backend_name(backend()), ek, er);
  EXPECT_LT(ek, 0.08);  // a 1.3-voxel slab in 2-voxel leaf cells
  ASSERT_EQ(keep.size(), refined.size());
  for (std::size_t i = 0; i < keep.size(); ++i) {
    ASSERT_EQ(std::memcmp(&keep[i], &refined[i], sizeof(keep[i])), 0)
        << "refine_constant has nothing left to refine";
  }
}

INSTANTIATE_TEST_SUITE_P(Backend, StabilityRender,
                         ::testing::Values(BackendKind::kCpu, BackendKind::kCuda),
                         backend_param_name);

// Dims 5000 × 3000 × 700 (1.05·10¹⁰ voxels, past 2³²), N = 2, S = 32: depth_count 8, node
// widths 8192 … 64. A label-1 box [2560, 2816) × [1536, 1792) × [256, 512) is one constant
// node of depth 5 and aligned with the cells of every coarser level, so every level is exact;
// only the path to it is stored (5 bricks), everything else is constant 0 or absent.
using StabilityHugeSparse = BackendTest;

TEST_P(StabilityHugeSparse, NonCubicVolumePastTwoToTheThirtyTwo) {
  const fs::path dir = temp_dir(std::string("stability-huge-") + backend_name(backend()));
  DatabaseHeader h;
  h.dims = {5000, 3000, 700};
  h.value_kind = ValueKind::kLabel;
  h.block_width = 2;
  h.brick_size = 32;
  h.depth_count = 8;
  ASSERT_GT(uint64_t(h.dims.product()), uint64_t(1) << 32);
  const uint32_t box_lo[3] = {2560, 1536, 256};
  const uint32_t box_w = 256;
  const fs::path db = dir / "huge.svxdb";
  write_sparse_box_db(db, h, {box_lo[0], box_lo[1], box_lo[2]}, box_w);
  synth::Scene s;
  s.dims = h.dims;
  s.kind = ValueKind::kLabel;
  s.shapes.push_back({synth::Box{{2560, 1536, 256}, {2816, 1792, 512}}, 1});
  Subject sub = subject(db);
  sub.set_transfer_function(labels_tf({{1, {1, 0.5f, 0}, 0.01f}}));
  const CameraView cams[] = {
      make_camera({-3000, -2500, 4000}, {2688, 1664, 384}, {0, 0, 1}, 6, 48, 48),
      make_camera({2700, 1700, 300}, {2000, 1000, 600}, {0, 0, 1}, 90, 40, 40),
      make_camera({2560, 1536, 256}, {2816, 1792, 512}, {0, 0, 1}, 60, 40, 40)};
  for (const CameraView& cam : cams) {
    const auto ref = analytic_render(s, cam, sub.table());
    for (float tol : {0.5f, 8.0f}) {
      const auto a = sub.deterministic(settings(cam, tol, Mode::kSplit), "huge");
      expect_sane(a, "huge");
      const ReferenceError e = compare_to_reference(a, ref);
      EXPECT_GT(
          std::count_if(ref.begin(), ref.end(), [](const ReferencePixel& p) { return p.a > 0.3; }),
          10)
          << "box in view";
      std::printf("[measured] %s huge non-cubic tol %.1f: rmse %.6f max %.5f\n",
                  backend_name(backend()), tol, e.rmse, e.max_abs);
      EXPECT_LT(e.max_abs, 2e-3);
    }
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Backend, StabilityHugeSparse,
                         ::testing::Values(BackendKind::kCpu, BackendKind::kCuda),
                         backend_param_name);

// The accuracy metrics themselves (accuracy/): the distance transform against brute force, the
// silhouette measure on known displacements, and the plane metric on an exact sphere.
TEST(StabilityMetrics, DistanceTransformIsExact) {
  const int w = 37, h = 23;
  for (int seed = 0; seed < 5; ++seed) {
    std::vector<uint8_t> seeds(std::size_t(w * h), 0);
    uint32_t x = 12345u + uint32_t(seed);
    for (int i = 0; i < 6 + seed * 5; ++i) {
      x = x * 1664525u + 1013904223u;
      seeds[(x >> 8) % seeds.size()] = 1;
    }
    const auto dt = accuracy::squared_distance_transform(seeds, w, h);
    for (int p = 0; p < w * h; ++p) {
      double best = 1e30;
      for (int q = 0; q < w * h; ++q)
        if (seeds[std::size_t(q)]) {
          const double dx = p % w - q % w, dy = p / w - q / w;
          best = std::min(best, dx * dx + dy * dy);
        }
      ASSERT_EQ(double(dt[std::size_t(p)]), best) << p;
    }
  }
}

TEST(StabilityMetrics, SilhouetteDisplacementOfShiftedDiscs) {
  const int w = 80, h = 60;
  auto disc = [&](double cx, double cy, double r) {
    std::vector<Rgba> img(std::size_t(w * h));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (std::hypot(x + 0.5 - cx, y + 0.5 - cy) < r) img[std::size_t(y * w + x)] = {1, 0, 0, 1};
    return img;
  };
  const auto a = disc(40, 30, 15);
  const accuracy::ImageError same = accuracy::compare_images(a, a, w, h);
  EXPECT_EQ(same.silhouette_mean, 0.0);
  EXPECT_EQ(same.rmse, 0.0);
  EXPECT_EQ(same.psnr, 999.0);
  const accuracy::ImageError grown = accuracy::compare_images(disc(40, 30, 18), a, w, h);
  EXPECT_NEAR(grown.silhouette_mean, 3.0, 0.6);
  EXPECT_NEAR(grown.silhouette_p95, 3.0, 1.1);
  const accuracy::ImageError empty = accuracy::compare_images(std::vector<Rgba>(a.size()), a, w, h);
  EXPECT_GT(empty.silhouette_mean, 90.0);
  EXPECT_EQ(accuracy::bleeding_pixels(a, 1), 0u);
  EXPECT_GT(accuracy::bleeding_pixels(a, 0), 0u);
}

TEST(StabilityMetrics, PlaneErrorsOfASphereAreSubVoxelAtTheLeaves) {
  const fs::path dir = temp_dir("stability-planes");
  const fs::path db = build_split_db(sphere_scene(), dir, 2, 2, 8);
  const DatabaseReader rd(db);
  const auto levels = accuracy::plane_errors(rd, sphere_scene());
  ASSERT_EQ(levels.size(), std::size_t(rd.header().depth_count));
  const auto& leaf = levels.back();
  EXPECT_EQ(leaf.level, 1);
  EXPECT_GT(leaf.split_cells, 1000u);
  EXPECT_EQ(leaf.spurious, 0u);
  EXPECT_LT(leaf.position_mean, 0.5);
  EXPECT_LT(leaf.normal_mean, 20.0);
  for (const auto& l : levels) {
    EXPECT_TRUE(std::isfinite(l.position_mean) && std::isfinite(l.normal_mean));
    EXPECT_EQ(accuracy::depth_of_level(rd.header(), l.level), l.depth);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace svx::render
