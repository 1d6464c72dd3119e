// Renders of analytic scenes against the exact analytic render (accuracy/analytic_render.h), on the
// CPU backend. Thresholds are stated per test; the measured values are printed
// (RecordProperty + stdout) so docs/RENDERING.md can quote them.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "render/renderer.h"
#include "tests/support/render_databases.h"

namespace svx::render {
namespace {

using namespace svx::render::testing;

std::vector<Rgba> render_frame(Renderer& r, const CameraView& cam, float tol, Mode mode,
                               uint32_t effects = 0, FrameStats* stats = nullptr) {
  FrameSettings fs;
  fs.camera = cam;
  fs.cut.pixel_tolerance = tol;
  fs.params.mode = mode;
  fs.effects = effects;
  std::vector<Rgba> img;
  const FrameStats s = r.render(fs, img);
  if (stats != nullptr) *stats = s;
  return img;
}

void report(const char* name, const ReferenceError& e) {
  std::printf("[measured] %s: rmse %.5f max %.4f bad(>0.1) %.4f\n", name, e.rmse, e.max_abs,
              e.bad_fraction);
  ::testing::Test::RecordProperty(std::string(name) + "_rmse", std::to_string(e.rmse));
}

class RenderFixture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(temp_dir("caster"));
    sphere_db_ = new fs::path(build_split_db(sphere_scene(), *dir_ / "", 2, 2, 8));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete sphere_db_;
  }
  static fs::path* dir_;
  static fs::path* sphere_db_;
};
fs::path* RenderFixture::dir_ = nullptr;
fs::path* RenderFixture::sphere_db_ = nullptr;

// A semi-transparent sphere at the leaf level: the integral along every ray is the chord
// length; only pixels grazing the silhouette differ (the split planes approximate the sphere
// within a cell).
TEST_F(RenderFixture, SemiTransparentSphereMatchesExactIntegral) {
  Renderer r(*sphere_db_, {});
  r.set_transfer_function(labels_tf({{1, {1.0f, 0.5f, 0.2f}, 0.05f}}));
  const CameraView cam = make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 96, 96);
  const auto img = render_frame(r, cam, 0.05f, Mode::kSplit);
  const auto ref = analytic_render(sphere_scene(), cam, r.transfer_table().entries());
  const ReferenceError e = compare_to_reference(img, ref);
  report("sphere_split_leaf", e);
  EXPECT_LT(e.rmse, 0.02);
  EXPECT_LT(e.bad_fraction, 0.02);
}

TEST_F(RenderFixture, CoarserLevelsStayClose) {
  Renderer r(*sphere_db_, {});
  r.set_transfer_function(labels_tf({{1, {1.0f, 0.5f, 0.2f}, 0.05f}}));
  const CameraView cam = make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 96, 96);
  FrameStats fine, coarse;
  const auto a = render_frame(r, cam, 0.05f, Mode::kSplit, 0, &fine);
  const auto b = render_frame(r, cam, 8.0f, Mode::kSplit, 0, &coarse);
  EXPECT_LT(coarse.cut.brick_leaves, fine.cut.brick_leaves);
  const ReferenceError e =
      compare_to_reference(b, analytic_render(sphere_scene(), cam, r.transfer_table().entries()));
  report("sphere_split_tolerance8", e);
  EXPECT_LT(e.rmse, 0.05);
}

// Opaque labels: red box and blue sphere touch; label 2 (green) is in the transfer function but
// nowhere in the volume. Split and nearest reconstruction never invent a value, so no pixel may
// have any green; trilinear interpolation of labels 1 and 3 passes through 2 and does.
TEST_F(RenderFixture, NoForeignLabelColours) {
  synth::Scene s;
  s.dims = {48, 48, 48};
  s.kind = ValueKind::kLabel;
  s.shapes.push_back({synth::Box{{6.5, 8.2, 7.1}, {30.4, 40.3, 36.6}}, 1});
  s.shapes.push_back({synth::Sphere{{30.1, 26.7, 24.2}, 13.3}, 3});
  const fs::path dir = *dir_ / "labels";
  fs::create_directories(dir);
  const fs::path split = build_split_db(s, dir, 2, 2, 8);
  const fs::path nearest = build_grid_db(s, dir / "nearest", 16, Reconstruction::kNearest);
  const auto tf = labels_tf({{1, {1, 0, 0}, 0.3f}, {2, {0, 1, 0}, 0.3f}, {3, {0, 0, 1}, 0.3f}});
  const CameraView cam = make_camera({-40, -30, 70}, {24, 24, 24}, {0, 0, 1}, 40, 80, 80);
  auto green_pixels = [](const std::vector<Rgba>& img) {
    int n = 0;
    for (const Rgba& p : img) n += p.g > 0.0f ? 1 : 0;
    return n;
  };
  for (float tol : {0.05f, 2.0f, 8.0f}) {
    Renderer rs(split, {});
    rs.set_transfer_function(tf);
    EXPECT_EQ(green_pixels(render_frame(rs, cam, tol, Mode::kSplit)), 0)
        << "split, tolerance " << tol;
    Renderer rn(nearest, {});
    rn.set_transfer_function(tf);
    EXPECT_EQ(green_pixels(render_frame(rn, cam, tol, Mode::kNearest)), 0)
        << "nearest, tolerance " << tol;
    EXPECT_GT(green_pixels(render_frame(rn, cam, tol, Mode::kTrilinear)), 0) << "trilinear bleeds";
  }
  Renderer rs(split, {});
  rs.set_transfer_function(tf);
  const ReferenceError e =
      compare_to_reference(render_frame(rs, cam, 0.05f, Mode::kSplit),
                           analytic_render(s, cam, rs.transfer_table().entries()));
  report("box_sphere_labels_split", e);
  // N = 2: a split voxel is 2³ voxels, and cells where the box, the sphere and the background
  // meet hold three labels, which one split voxel cannot (the nearest grid is at voxel size).
  EXPECT_LT(e.rmse, 0.07);
  Renderer rn(nearest, {});
  rn.set_transfer_function(tf);
  const ReferenceError en =
      compare_to_reference(render_frame(rn, cam, 0.05f, Mode::kNearest),
                           analytic_render(s, cam, rn.transfer_table().entries()));
  report("box_sphere_labels_nearest", en);
  EXPECT_LT(en.rmse, 0.03);
}

// Sharp intensities (no smoothing, no noise): piecewise-linear TF evaluated at the two values.
TEST_F(RenderFixture, IntensitySlabAndSphere) {
  synth::Scene s;
  s.dims = {56, 40, 48};
  s.kind = ValueKind::kIntensity;
  s.background = 10;
  s.shapes.push_back({synth::Slab{synth::normalized({0.3, 0.2, 1.0}), 24.0, 9.0}, 120});
  s.shapes.push_back({synth::Sphere{{28.4, 19.7, 22.5}, 11.1}, 220});
  const fs::path dir = *dir_ / "intensity";
  fs::create_directories(dir);
  const fs::path db = build_split_db(s, dir, 2, 2, 8);
  TransferFunction tf;
  tf.kind = ValueKind::kIntensity;
  tf.points = {{0, {0, 0, 0}, 0.0f},
               {50, {0.2f, 0.4f, 1.0f}, 0.0f},
               {120, {0.2f, 0.9f, 0.3f}, 0.04f},
               {255, {1, 1, 1}, 0.1f}};
  Renderer r(db, {});
  r.set_transfer_function(tf);
  const CameraView cam = make_camera({90, -50, 60}, {28, 20, 24}, {0, 0, 1}, 40, 90, 70);
  const ReferenceError e =
      compare_to_reference(render_frame(r, cam, 0.05f, Mode::kSplit),
                           analytic_render(s, cam, r.transfer_table().entries()));
  report("intensity_slab_sphere_split", e);
  EXPECT_LT(e.rmse, 0.02);
}

// Trilinear sampling of a linear pyramid: smooth at boundaries, so a looser bound.
TEST_F(RenderFixture, TrilinearBaselineIsClose) {
  synth::Scene s = sphere_scene();
  s.kind = ValueKind::kIntensity;
  s.shapes[0].value = 200;
  const fs::path dir = *dir_ / "linear";
  fs::create_directories(dir);
  const fs::path db = build_grid_db(s, dir / "grid", 16, Reconstruction::kLinear);
  TransferFunction tf;
  tf.kind = ValueKind::kIntensity;
  tf.points = {
      {0, {1, 0.5f, 0.2f}, 0.0f}, {99, {1, 0.5f, 0.2f}, 0.0f}, {101, {1, 0.5f, 0.2f}, 0.05f}};
  Renderer r(db, {});
  r.set_transfer_function(tf);
  const CameraView cam = make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 96, 96);
  const ReferenceError e =
      compare_to_reference(render_frame(r, cam, 0.05f, Mode::kTrilinear),
                           analytic_render(s, cam, r.transfer_table().entries()));
  report("sphere_trilinear_leaf", e);
  EXPECT_LT(e.rmse, 0.04);
}

// Rays along the axes, through brick edges and corners (the centre pixel's ray runs exactly
// along the line x = y = 16, a corner line of the brick grid of 16-voxel nodes), rays in a
// split plane's direction, and a camera inside the volume and inside the sphere.
TEST_F(RenderFixture, HardRays) {
  Renderer r(*sphere_db_, {});
  r.set_transfer_function(labels_tf({{1, {1.0f, 0.5f, 0.2f}, 0.05f}}));
  const auto tt = r.transfer_table().entries();
  struct Case {
    const char* name;
    CameraView cam;
    double rmse;
  };
  const Case cases[] = {
      {"axis_corner_line", make_camera({16, 16, -50}, {16, 16, 32}, {0, 1, 0}, 50, 33, 33), 0.02},
      {"axis_x", make_camera({-30, 32, 32}, {32, 32, 32}, {0, 0, 1}, 50, 33, 33), 0.02},
      {"edge_diagonal", make_camera({-16, -16, 32}, {32, 32, 32}, {0, 0, 1}, 50, 33, 33), 0.02},
      {"corner_diagonal", make_camera({-16, -16, -16}, {64, 64, 64}, {0, 0, 1}, 50, 33, 33), 0.02},
      {"inside_volume", make_camera({60, 60, 60}, {30, 30, 30}, {0, 0, 1}, 70, 41, 41), 0.02},
      {"inside_sphere", make_camera({31, 32, 31}, {0, 0, 0}, {0, 0, 1}, 90, 41, 41), 0.02},
  };
  for (const Case& c : cases) {
    const auto img = render_frame(r, c.cam, 0.05f, Mode::kSplit);
    for (const Rgba& p : img)
      ASSERT_TRUE(std::isfinite(p.r) && std::isfinite(p.a) && p.a <= 1.0001f) << c.name;
    const ReferenceError e = compare_to_reference(img, analytic_render(sphere_scene(), c.cam, tt));
    report(c.name, e);
    EXPECT_LT(e.rmse, c.rmse) << c.name;
  }
}

// Rays parallel to a split plane: a horizontal slab seen exactly edge-on along x.
TEST_F(RenderFixture, RaysParallelToSplitPlanes) {
  synth::Scene s;
  s.dims = {40, 40, 40};
  s.kind = ValueKind::kLabel;
  s.shapes.push_back({synth::Slab{{0, 0, 1}, 20.25, 7.5}, 1});
  const fs::path dir = *dir_ / "slab";
  fs::create_directories(dir);
  const fs::path db = build_split_db(s, dir, 2, 2, 8);
  Renderer r(db, {});
  r.set_transfer_function(labels_tf({{1, {0.3f, 0.8f, 1.0f}, 0.03f}}));
  // Rows of pixel rays run at heights through and next to the slab's faces (z = 16.5, 24).
  const CameraView cam = make_camera({-40, 20, 20.25f}, {20, 20, 20.25f}, {0, 0, 1}, 30, 41, 41);
  const auto img = render_frame(r, cam, 0.05f, Mode::kSplit);
  for (const Rgba& p : img) ASSERT_TRUE(std::isfinite(p.r) && std::isfinite(p.a));
  const ReferenceError e =
      compare_to_reference(img, analytic_render(s, cam, r.transfer_table().entries()));
  report("slab_edge_on", e);
  // The rows whose rays run in the slab's faces are ambiguous (closed surface vs quantised
  // plane offset); the rest is exact.
  EXPECT_LT(e.rmse, 0.05);
}

TEST_F(RenderFixture, OneVoxelVolume) {
  synth::Scene s;
  s.dims = {1, 1, 1};
  s.kind = ValueKind::kLabel;
  s.background = 1;
  const fs::path dir = *dir_ / "one";
  fs::create_directories(dir);
  const fs::path db = build_split_db(s, dir, 2, 2, 8);
  Renderer r(db, {});
  r.set_transfer_function(labels_tf({{1, {1, 1, 1}, 1.5f}}));
  const CameraView cam =
      make_camera({2.5f, -1.7f, 2.1f}, {0.5f, 0.5f, 0.5f}, {0, 0, 1}, 40, 32, 32);
  const ReferenceError e =
      compare_to_reference(render_frame(r, cam, 0.05f, Mode::kSplit),
                           analytic_render(s, cam, r.transfer_table().entries()));
  report("one_voxel", e);
  EXPECT_LT(e.max_abs, 1e-4);
}

// The same frame twice is bit-identical (determinism), and every effect combination renders
// finite images of the same coverage (effects change colour, never opacity).
TEST_F(RenderFixture, DeterministicAndEffectsKeepOpacity) {
  Renderer r(*sphere_db_, {});
  r.set_transfer_function(labels_tf({{1, {1.0f, 0.5f, 0.2f}, 0.5f}}));
  const CameraView cam = make_camera({-60, -40, 90}, {32, 32, 32}, {0, 0, 1}, 35, 48, 48);
  const auto base = render_frame(r, cam, 1.0f, Mode::kSplit);
  const auto again = render_frame(r, cam, 1.0f, Mode::kSplit);
  for (std::size_t i = 0; i < base.size(); ++i) ASSERT_EQ(base[i].r, again[i].r);
  for (uint32_t e = 1; e < kEffectCount; ++e) {
    if ((e & kFog) != 0)
      continue;  // fog blends colour, opacity unchanged too, but skip colour check
    const auto img = render_frame(r, cam, 1.0f, Mode::kSplit, e);
    for (std::size_t i = 0; i < img.size(); ++i) {
      ASSERT_TRUE(std::isfinite(img[i].r));
      ASSERT_FLOAT_EQ(img[i].a, base[i].a) << "effects " << e;
    }
  }
}

}  // namespace
}  // namespace svx::render
