// The viewer's CUDA–OpenGL interop path against its host path, headless (no X server): an
// OpenGL 3.3 core context made through EGL on the CUDA device (viewer/egl_context.h, the one
// svx-view --headless uses) drawing into a framebuffer object (viewer/gl_framebuffer.h), a
// frame of a small split-voxel database shown once through host memory (CUDA render → float
// frame to the host → composited there, tests/support/host_composite.h → texture) and once through
// the interop buffer (CUDA render → 8-bit on the device → GL pixel buffer → texture,
// viewer/cuda_gl_buffer.h), both drawn by the viewer's GlPresenter and read back: byte-identical,
// also in the middle of a refinement blend. Without a CUDA device, or without an EGL context on it,
// those cases report themselves skipped with the reason; the host path through EGL (any EGL device,
// Mesa's software one included) and the fallback are checked wherever a context can be made.
//
// InteropGpu.DISABLED_BenchHostVsInterop times both paths per frame (1920 × 1080 by default);
// bench/gpu_interop.sh runs it on a GPU host.

#include <GL/gl.h>
#include <cuda_runtime.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "render/renderer.h"
#include "tests/support/host_composite.h"
#include "tests/support/render_databases.h"
#include "viewer/cuda_gl_buffer.h"
#include "viewer/egl_context.h"
#include "viewer/gl_framebuffer.h"
#include "viewer/gl_presenter.h"

namespace svx::viewer {
namespace {

using namespace svx::render::testing;
using render::Rgba;
using svx::testing::composite_rgba8;

constexpr int kWidth = 320, kHeight = 240;  // larger than CudaGlBuffer's first store: it grows
constexpr int kMaxWidth = 1920, kMaxHeight = 1080;  // the framebuffer (the bench's frame size)
constexpr std::array<float, 3> kBackground{0.2f, 0.3f, 0.45f};
constexpr render::Float3 kBackground3{kBackground[0], kBackground[1], kBackground[2]};
constexpr uint32_t kAllEffects =
    render::kShading | render::kSpecular | render::kFog | render::kBoundary;

bool have_cuda_device() {
  int count = 0;
  const bool ok = cudaGetDeviceCount(&count) == cudaSuccess && count > 0;
  cudaGetLastError();  // "no device" is not an error of the next test's CUDA calls
  return ok;
}

// One context and framebuffer for the whole binary (EGL displays are per device and per process
// anyway), on CUDA device 0 — the one the CUDA backend renders on — when there is one.
struct Headless {
  std::unique_ptr<EglContext> context;
  std::unique_ptr<GlFramebuffer> framebuffer;
  std::string why;  // no context: why not
  bool ok() const { return framebuffer != nullptr; }
  const std::string& failure() const { return why; }
  std::string device() const { return context != nullptr ? context->description() : why; }
};
Headless& egl() {
  static Headless h = [] {
    Headless made;
    try {
      made.context = std::make_unique<EglContext>(have_cuda_device() ? 0 : -1);
      made.framebuffer = std::make_unique<GlFramebuffer>(kMaxWidth, kMaxHeight);
    } catch (const Error& e) {
      made.why = e.what();
      made.framebuffer.reset();
    }
    return made;
  }();
  return h;
}

std::string gl_renderer() {
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return s != nullptr ? s : "?";
}

// two_label_scene (tests/support/render_databases.h), 3 levels of 8³ bricks; built once.
const fs::path& database() {
  static const fs::path db = build_split_db(two_label_scene(), temp_dir("interop"), 2, 2, 8);
  return db;
}

std::unique_ptr<render::Renderer> open_renderer(render::BackendKind kind) {
  render::RendererOptions o;
  o.backend = kind;
  auto r = std::make_unique<render::Renderer>(database(), o);
  r->set_transfer_function(
      labels_tf({{1, {1.0f, 0.4f, 0.1f}, 0.3f}, {2, {0.1f, 0.5f, 1.0f}, 0.15f}}));
  return r;
}

render::FrameSettings settings(int w, int h, float tolerance) {
  render::FrameSettings s;
  s.camera = render::make_camera({-50, -40, 100}, {32, 32, 32}, {0, 0, 1}, 40, w, h);
  s.params.mode = render::Mode::kSplit;
  s.effects = kAllEffects;
  s.cut.pixel_tolerance = tolerance;
  s.wait_complete = true;  // the cut's exact frame: the same on every render
  s.count_steps = false;
  return s;
}

// RGB of a host RGBA8 frame, as read_back returns the window's pixels.
std::vector<uint8_t> rgb_of(const std::vector<uint8_t>& rgba) {
  std::vector<uint8_t> rgb(rgba.size() / 4 * 3);
  for (std::size_t i = 0; i < rgba.size() / 4; ++i)
    for (int c = 0; c < 3; ++c) rgb[3 * i + std::size_t(c)] = rgba[4 * i + std::size_t(c)];
  return rgb;
}

// Pixels that are not the background: the frame shows the volume, not an empty screen.
std::size_t covered(const std::vector<uint8_t>& rgb) {
  const std::vector<uint8_t> bg = rgb_of(composite_rgba8({Rgba{}}, kBackground));
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < rgb.size(); i += 3)
    if (!std::equal(bg.begin(), bg.end(), rgb.begin() + std::ptrdiff_t(i))) ++n;
  return n;
}

std::size_t differing(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < std::min(a.size(), b.size()); i += 3)
    if (a[i] != b[i] || a[i + 1] != b[i + 1] || a[i + 2] != b[i + 2]) ++n;
  return n;
}

// The rows of a frame written `pitch` bytes apart (`row` bytes each) packed together;
// padding_kept: every byte between the rows still 0xAB, as the test filled them.
std::vector<uint8_t> unpadded(const std::vector<uint8_t>& padded, std::size_t row,
                              std::size_t pitch, bool& padding_kept) {
  const std::size_t rows = padded.size() / pitch;
  std::vector<uint8_t> got(rows * row);
  padding_kept = true;
  for (std::size_t y = 0; y < rows; ++y) {
    const uint8_t* src = padded.data() + y * pitch;
    std::copy_n(src, row, got.data() + y * row);
    padding_kept =
        padding_kept && std::all_of(src + row, src + pitch, [](uint8_t b) { return b == 0xAB; });
  }
  return got;
}

// The host path: the frame to host memory, composited there, uploaded from a host pointer.
void show_host(render::Renderer& r, GlPresenter& p, const render::FrameSettings& s, bool blend,
               double now) {
  std::vector<Rgba> image;
  r.render(s, image);
  p.upload(composite_rgba8(image, kBackground), s.camera.width, s.camera.height, blend, now);
}

// The interop path: the frame written as 8 bits into the GL pixel buffer on the device.
void show_interop(render::Renderer& r, CudaGlBuffer& buffer, GlPresenter& p,
                  const render::FrameSettings& s, bool blend, double now) {
  buffer.fill(s.camera.width, s.camera.height, kBackground3,
              [&](const render::Rgba8Target& t) { r.render_rgba8(s, t); });
  p.upload_buffer(buffer.gl_buffer(), s.camera.width, s.camera.height, blend, now);
}

std::vector<uint8_t> draw_and_read(GlPresenter& p, int w, int h, double now) {
  p.draw(w, h, now);
  glFinish();
  return GlPresenter::read_back(w, h, GlFramebuffer::kReadBuffer);
}

// Cases that need a GL context (any EGL device): skipped without one.
class InteropGl : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!egl().ok()) GTEST_SKIP() << "no EGL OpenGL 3.3 context: " << egl().failure();
  }
};

// Cases that need the interop path: a CUDA device and a GL context on it.
class InteropGpu : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_cuda_device()) GTEST_SKIP() << "no CUDA device on this machine";
    if (!egl().ok()) GTEST_SKIP() << "no EGL OpenGL 3.3 context: " << egl().failure();
    renderer = open_renderer(render::BackendKind::kCuda);
    try {
      buffer = std::make_unique<CudaGlBuffer>();
    } catch (const InteropError& e) {
      GTEST_SKIP() << "no interop with the EGL context (" << egl().device() << ", " << gl_renderer()
                   << "): " << e.what();
    }
    std::printf("[interop] %s | GL %s | %s\n", egl().device().c_str(), gl_renderer().c_str(),
                renderer->backend().device_description().c_str());
  }
  void TearDown() override {
    buffer.reset();  // GL and CUDA objects before the renderer's device memory
    renderer.reset();
  }
  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<CudaGlBuffer> buffer;
};

// The device conversion alone, without GL: the 8-bit frame the CUDA backend writes equals the
// host's composite of the float frame byte for byte, honours the pitch and leaves the padding.
TEST(InteropDevice, Rgba8TargetEqualsHostComposite) {
  if (!have_cuda_device()) GTEST_SKIP() << "no CUDA device on this machine";
  auto r = open_renderer(render::BackendKind::kCuda);
  ASSERT_TRUE(r->backend().renders_rgba8());
  const render::FrameSettings s = settings(kWidth, kHeight, 1.0f);
  std::vector<Rgba> image;
  r->render(s, image);
  const std::vector<uint8_t> host = composite_rgba8(image, kBackground);

  const std::size_t row = std::size_t(kWidth) * 4, pitch = row + 64;
  uint8_t* device = nullptr;
  ASSERT_EQ(cudaMalloc(&device, pitch * kHeight), cudaSuccess);
  ASSERT_EQ(cudaMemset(device, 0xAB, pitch * kHeight), cudaSuccess);
  r->render_rgba8(s, {device, pitch, kBackground3});
  std::vector<uint8_t> padded(pitch * kHeight);
  ASSERT_EQ(cudaMemcpy(padded.data(), device, padded.size(), cudaMemcpyDeviceToHost), cudaSuccess);
  cudaFree(device);
  bool padding_kept = false;
  const std::vector<uint8_t> got = unpadded(padded, row, pitch, padding_kept);
  EXPECT_EQ(differing(rgb_of(got), rgb_of(host)), 0u);
  EXPECT_TRUE(got == host);  // alpha too
  EXPECT_TRUE(padding_kept);
  EXPECT_GT(covered(rgb_of(host)), std::size_t(kWidth * kHeight) / 10);
  EXPECT_EQ(r->backend().timer().times().count("display_rgba8"), 1u);
}

// A host target (svx-render's PNG frames), on every backend here: the 8-bit frame equals the
// host's composite of the same backend's float frame byte for byte, honours the pitch and
// leaves the padding; the ray totals equal the float frame's, and CUDA's (summed on the device)
// the CPU's to 0.1 % (the backends' roundings may move a ray's exit by a cell).
TEST(InteropDevice, HostRgba8TargetEqualsHostComposite) {
  double cpu_steps = 0.0;
  std::vector<render::BackendKind> kinds{render::BackendKind::kCpu};
  if (have_cuda_device()) kinds.push_back(render::BackendKind::kCuda);
  for (render::BackendKind kind : kinds) {
    auto r = open_renderer(kind);
    SCOPED_TRACE(r->backend().name());
    render::FrameSettings s = settings(kWidth, kHeight, 1.0f);
    s.count_steps = true;
    std::vector<Rgba> image;
    const render::FrameStats float_stats = r->render(s, image);
    const std::vector<uint8_t> host = composite_rgba8(image, kBackground);

    const std::size_t row = std::size_t(kWidth) * 4, pitch = row + 12;
    std::vector<uint8_t> padded(pitch * kHeight, 0xAB);
    const render::FrameStats stats =
        r->render_rgba8(s, {padded.data(), pitch, kBackground3, /*host=*/true});
    bool padding_kept = false;
    const std::vector<uint8_t> got = unpadded(padded, row, pitch, padding_kept);
    EXPECT_TRUE(got == host);
    EXPECT_TRUE(padding_kept);
    EXPECT_GT(covered(rgb_of(host)), std::size_t(kWidth * kHeight) / 10);
    EXPECT_GT(float_stats.dda_steps, 0u);
    EXPECT_GT(float_stats.leaves_entered, 0u);
    EXPECT_EQ(stats.dda_steps, float_stats.dda_steps);
    EXPECT_EQ(stats.leaves_entered, float_stats.leaves_entered);
    if (kind == render::BackendKind::kCpu) cpu_steps = double(stats.dda_steps);
    EXPECT_NEAR(double(stats.dda_steps), cpu_steps, 1e-3 * cpu_steps);
  }
}

// The CPU backend has no device output: the viewer must take the host path.
TEST(InteropDevice, CpuBackendRendersIntoHostMemoryOnly) {
  auto r = open_renderer(render::BackendKind::kCpu);
  EXPECT_FALSE(r->backend().renders_rgba8());
  uint8_t byte = 0;
  EXPECT_THROW(r->render_rgba8(settings(8, 8, 1.0f), {&byte, 32, kBackground3}),
               render::DeviceError);
}

// The host path through the harness: what GlPresenter draws and reads back is exactly the
// composited frame — the first upload allocates the texture, the second overwrites it.
TEST_F(InteropGl, PresenterShowsHostFrameExactly) {
  std::printf("[egl] %s | GL %s\n", egl().device().c_str(), gl_renderer().c_str());
  auto r = open_renderer(render::BackendKind::kCpu);
  GlPresenter p;
  for (float tolerance : {8.0f, 1.0f}) {
    const render::FrameSettings s = settings(kWidth, kHeight, tolerance);
    std::vector<Rgba> image;
    r->render(s, image);
    const std::vector<uint8_t> rgba = composite_rgba8(image, kBackground);
    p.upload(rgba, kWidth, kHeight, false, 0.0);
    const std::vector<uint8_t> shown = draw_and_read(p, kWidth, kHeight, 0.0);
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
    EXPECT_EQ(differing(shown, rgb_of(rgba)), 0u) << "tolerance " << tolerance;
    EXPECT_GT(covered(shown), std::size_t(kWidth * kHeight) / 10);
  }
}

// Where interop cannot work the buffer refuses with a reason (the viewer then keeps the host
// path) and leaves no CUDA error behind for the backend's next launch check.
TEST_F(InteropGl, RefusesWithReasonWhereUnavailable) {
  const bool device = have_cuda_device();
  try {
    CudaGlBuffer buffer;
    EXPECT_TRUE(device) << "interop claimed without a CUDA device";
    std::printf("[interop] available: %s\n", gl_renderer().c_str());
  } catch (const InteropError& e) {
    EXPECT_NE(std::string(e.what()), "");
    std::printf("[interop] unavailable (%s): %s\n", gl_renderer().c_str(), e.what());
  }
  // (Without a device every runtime call fails again at once: nothing to leave behind.)
  if (device) {
    EXPECT_EQ(cudaPeekAtLastError(), cudaSuccess);
  }
}

TEST_F(InteropGpu, FrameEqualsHostFrame) {
  // Two sizes: the buffer grows for the first, is reused for the smaller second (a moving frame).
  for (const auto& [w, h] : {std::pair{kWidth, kHeight}, std::pair{kWidth / 2, kHeight / 2}}) {
    const render::FrameSettings s = settings(w, h, 1.0f);
    GlPresenter host_p, interop_p;
    show_host(*renderer, host_p, s, false, 0.0);
    const std::vector<uint8_t> host = draw_and_read(host_p, w, h, 0.0);
    show_interop(*renderer, *buffer, interop_p, s, false, 0.0);
    const std::vector<uint8_t> interop = draw_and_read(interop_p, w, h, 0.0);
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
    ASSERT_EQ(host.size(), interop.size());
    EXPECT_EQ(differing(host, interop), 0u) << w << " x " << h;
    EXPECT_TRUE(host == interop);
    EXPECT_GT(covered(interop), std::size_t(w * h) / 10);
    std::printf("[interop] %d x %d: %zu of %d pixels cover the volume, 0 differ\n", w, h,
                covered(interop), w * h);
  }
}

// Progressive refinement: a fine frame fading in over a coarse one (GlPresenter's two
// textures) shows the same pixels on both paths at every moment of the blend.
TEST_F(InteropGpu, RefinementBlendEqualsHostBlend) {
  const render::FrameSettings coarse = settings(kWidth, kHeight, 16.0f);
  const render::FrameSettings fine = settings(kWidth, kHeight, 0.5f);
  GlPresenter host_p, interop_p;
  for (GlPresenter* p : {&host_p, &interop_p}) p->set_blend_seconds(1.0);
  show_host(*renderer, host_p, coarse, false, 0.0);
  show_host(*renderer, host_p, fine, true, 10.0);
  show_interop(*renderer, *buffer, interop_p, coarse, false, 0.0);
  show_interop(*renderer, *buffer, interop_p, fine, true, 10.0);
  ASSERT_TRUE(interop_p.blending(10.5));
  for (double t : {10.0, 10.5, 11.5}) {
    const std::vector<uint8_t> host = draw_and_read(host_p, kWidth, kHeight, t);
    const std::vector<uint8_t> interop = draw_and_read(interop_p, kWidth, kHeight, t);
    EXPECT_EQ(differing(host, interop), 0u) << "at t = " << t;
  }
  // The blend is visible: mid-way differs from the end (the coarse and fine frames differ).
  const auto mid = draw_and_read(interop_p, kWidth, kHeight, 10.5);
  const auto end = draw_and_read(interop_p, kWidth, kHeight, 11.5);
  EXPECT_GT(differing(mid, end), 0u);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atoi(v) : fallback;
}

// Per frame on both paths, bricks resident: render (cut + kernel, and on the host path the
// float frame's copy to the host) + composite + texture upload, to glFinish. Median of N.
// SVX_INTEROP_BENCH_FRAMES (30), SVX_INTEROP_BENCH_WIDTH / _HEIGHT (1920 × 1080).
TEST_F(InteropGpu, DISABLED_BenchHostVsInterop) {
  const int frames = std::max(1, env_int("SVX_INTEROP_BENCH_FRAMES", 30));
  const int w = std::clamp(env_int("SVX_INTEROP_BENCH_WIDTH", kMaxWidth), 1, kMaxWidth);
  const int h = std::clamp(env_int("SVX_INTEROP_BENCH_HEIGHT", kMaxHeight), 1, kMaxHeight);
  const render::FrameSettings s = settings(w, h, 1.0f);
  GlPresenter p;
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  std::vector<double> host_total, host_render, interop_total, interop_render;
  std::vector<Rgba> image;
  for (int i = 0; i < frames + 3; ++i) {  // 3 warm-up frames per path (bricks, allocations)
    const bool keep = i >= 3;
    auto t0 = Clock::now();
    const render::FrameStats hs = renderer->render(s, image);
    p.upload(composite_rgba8(image, kBackground), w, h, false, 0.0);
    glFinish();
    auto t1 = Clock::now();
    render::FrameStats is;
    buffer->fill(w, h, kBackground3,
                 [&](const render::Rgba8Target& t) { is = renderer->render_rgba8(s, t); });
    p.upload_buffer(buffer->gl_buffer(), w, h, false, 0.0);
    glFinish();
    auto t2 = Clock::now();
    if (!keep) continue;
    host_total.push_back(ms(t0, t1));
    host_render.push_back(hs.seconds * 1e3);
    interop_total.push_back(ms(t1, t2));
    interop_render.push_back(is.seconds * 1e3);
  }
  const double ht = median(host_total), it = median(interop_total);
  std::printf(
      "[bench] %d x %d, median of %d frames (render + copy + upload, to glFinish):\n"
      "[bench]   host path:    %8.3f ms  (renderer %.3f ms incl. device->host float frame)\n"
      "[bench]   interop path: %8.3f ms  (renderer %.3f ms incl. 8-bit conversion)\n"
      "[bench]   saved per frame: %.3f ms (%.1f %%)\n",
      w, h, frames, ht, median(host_render), it, median(interop_render), ht - it,
      ht > 0 ? 100.0 * (ht - it) / ht : 0.0);
  std::printf(
      "[bench-json] {\"width\": %d, \"height\": %d, \"frames\": %d, \"host_ms\": %.4f, "
      "\"host_render_ms\": %.4f, \"interop_ms\": %.4f, \"interop_render_ms\": %.4f, "
      "\"gl\": \"%s\"}\n",
      w, h, frames, ht, median(host_render), it, median(interop_render), gl_renderer().c_str());
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
}

}  // namespace
}  // namespace svx::viewer
