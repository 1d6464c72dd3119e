#include "viewer/headless_surface.h"

// Core-profile entry points straight from libGL, as in viewer/gl_presenter.cpp.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <imgui.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <thread>

#include "viewer/egl_context.h"
#include "viewer/gl_framebuffer.h"

namespace svx::viewer {
namespace {

class HeadlessSurface final : public DisplaySurface {
 public:
  HeadlessSurface(int width, int height, int cuda_device)
      : context_(make_context(cuda_device)), framebuffer_(width, height) {
    const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    description_ = "EGL headless: " + context_->description() + ", GL_RENDERER " +
                   (renderer != nullptr ? renderer : "?");
  }

  std::string description() const override { return description_; }
  void framebuffer_size(int& w, int& h) const override {
    w = framebuffer_.width();
    h = framebuffer_.height();
  }
  void window_size(int& w, int& h) const override { framebuffer_size(w, h); }
  void request_size(int w, int h) override { framebuffer_.resize(std::max(w, 1), std::max(h, 1)); }
  bool close_requested() const override { return false; }
  void poll_events() override {}
  void wait_events(double seconds) override {
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(seconds, 0.01)));
  }
  double time() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  PointerState pointer() const override { return {}; }
  FlyKeys fly_keys() const override { return {}; }
  void imgui_init() override {
    ImGuiIO& io = ImGui::GetIO();
    io.BackendPlatformName = "svx headless";
    last_frame_ = time();
  }
  void imgui_new_frame() override {
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(float(framebuffer_.width()), float(framebuffer_.height()));
    io.DisplayFramebufferScale = ImVec2(1.0f, 1.0f);
    const double now = time();
    io.DeltaTime = float(std::max(now - last_frame_, 1e-4));
    last_frame_ = now;
    io.MousePos = ImVec2(-FLT_MAX, -FLT_MAX);  // no mouse
  }
  void imgui_shutdown() override { ImGui::GetIO().BackendPlatformName = nullptr; }
  // Nothing is shown: the frame is done when the GPU has drawn it (so a frame's time is its
  // whole cost, and commands do not queue up without bound).
  void present() override { glFinish(); }
  unsigned read_buffer() const override { return GlFramebuffer::kReadBuffer; }

 private:
  static std::unique_ptr<EglContext> make_context(int cuda_device) {
    try {
      return std::make_unique<EglContext>(cuda_device);
    } catch (const EglError& e) {
      throw DisplayError(e.what());
    }
  }

  std::unique_ptr<EglContext> context_;
  GlFramebuffer framebuffer_;
  std::string description_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double last_frame_ = 0.0;
};

}  // namespace

std::unique_ptr<DisplaySurface> open_headless_surface(int width, int height, int cuda_device) {
  return std::make_unique<HeadlessSurface>(width, height, cuda_device);
}

}  // namespace svx::viewer
