#include "viewer/glfw_window_surface.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>

#include <iostream>

namespace svx::viewer {
namespace {

class GlfwWindowSurface final : public DisplaySurface {
 public:
  GlfwWindowSurface(int width, int height, const std::string& title, bool vsync,
                    SurfaceEvents events)
      : events_(std::move(events)) {
    glfwSetErrorCallback([](int code, const char* text) {
      std::cerr << "svx-view: GLFW error " << code << ": " << text << "\n";
    });
    if (glfwInit() == GLFW_FALSE)
      throw DisplayError(
          "cannot initialise GLFW (no display? set DISPLAY, run under xvfb-run, or use "
          "--headless)");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    glfwWindowHint(GLFW_DOUBLEBUFFER, GLFW_TRUE);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (window_ == nullptr) {
      glfwTerminate();
      throw DisplayError("cannot open an OpenGL 3.3 core window");
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(vsync ? 1 : 0);
    glfwSetWindowUserPointer(window_, this);
    // Our callbacks first: ImGui's backend chains to the callbacks installed before it.
    glfwSetScrollCallback(window_, on_scroll);
    glfwSetKeyCallback(window_, on_key);
  }
  ~GlfwWindowSurface() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }

  std::string description() const override { return "GLFW window"; }
  void framebuffer_size(int& w, int& h) const override { glfwGetFramebufferSize(window_, &w, &h); }
  void window_size(int& w, int& h) const override { glfwGetWindowSize(window_, &w, &h); }
  void request_size(int w, int h) override { glfwSetWindowSize(window_, w, h); }
  bool close_requested() const override { return glfwWindowShouldClose(window_) != GLFW_FALSE; }
  void poll_events() override { glfwPollEvents(); }
  void wait_events(double seconds) override { glfwWaitEventsTimeout(seconds); }
  double time() const override { return glfwGetTime(); }
  PointerState pointer() const override {
    PointerState p;
    glfwGetCursorPos(window_, &p.x, &p.y);
    p.left = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    p.right = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS;
    p.middle = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    p.shift = down(GLFW_KEY_LEFT_SHIFT) || down(GLFW_KEY_RIGHT_SHIFT);
    return p;
  }
  FlyKeys fly_keys() const override {
    auto axis = [&](int plus, int minus) { return float(down(plus)) - float(down(minus)); };
    return {axis(GLFW_KEY_W, GLFW_KEY_S), axis(GLFW_KEY_D, GLFW_KEY_A),
            axis(GLFW_KEY_E, GLFW_KEY_Q)};
  }
  void imgui_init() override { ImGui_ImplGlfw_InitForOpenGL(window_, true); }
  void imgui_new_frame() override { ImGui_ImplGlfw_NewFrame(); }
  void imgui_shutdown() override { ImGui_ImplGlfw_Shutdown(); }
  void present() override { glfwSwapBuffers(window_); }
  unsigned read_buffer() const override { return 0x0405; }  // GL_BACK

 private:
  bool down(int key) const { return glfwGetKey(window_, key) == GLFW_PRESS; }
  static GlfwWindowSurface* self(GLFWwindow* w) {
    return static_cast<GlfwWindowSurface*>(glfwGetWindowUserPointer(w));
  }
  static void on_scroll(GLFWwindow* w, double, double dy) {
    if (GlfwWindowSurface* s = self(w); s != nullptr && s->events_.scroll) s->events_.scroll(dy);
  }
  static void on_key(GLFWwindow* w, int key, int, int action, int) {
    GlfwWindowSurface* s = self(w);
    if (s == nullptr || action != GLFW_PRESS || !s->events_.key) return;
    switch (key) {
      case GLFW_KEY_ESCAPE:
        return s->events_.key(Key::kQuit);
      case GLFW_KEY_TAB:
      case GLFW_KEY_H:
        return s->events_.key(Key::kToggleUi);
      case GLFW_KEY_F12:
      case GLFW_KEY_P:
        return s->events_.key(Key::kScreenshot);
      case GLFW_KEY_O:
        return s->events_.key(Key::kOrbitMode);
      case GLFW_KEY_F:
        return s->events_.key(Key::kFlyMode);
      case GLFW_KEY_R:
        return s->events_.key(Key::kResetCamera);
      default:
        return;
    }
  }

  SurfaceEvents events_;
  GLFWwindow* window_ = nullptr;
};

}  // namespace

std::unique_ptr<DisplaySurface> open_glfw_window(int width, int height, const std::string& title,
                                                 bool vsync, SurfaceEvents events) {
  return std::make_unique<GlfwWindowSurface>(width, height, title, vsync, std::move(events));
}

}  // namespace svx::viewer
