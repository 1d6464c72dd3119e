#pragma once
// An OpenGL framebuffer object with one RGBA8 colour renderbuffer: what a headless context
// (viewer/egl_context.h, which has no window and no default framebuffer) draws into instead of
// a window's back buffer. Bound as the draw and read framebuffer while it exists; read its
// pixels with GlPresenter::read_back(w, h, GlFramebuffer::kReadBuffer).

namespace svx::viewer {

class GlFramebuffer {
 public:
  // GL_COLOR_ATTACHMENT0: the buffer screenshots read.
  static constexpr unsigned kReadBuffer = 0x8CE0;

  // Needs a current OpenGL 3.3 context; throws Error when the framebuffer is incomplete.
  GlFramebuffer(int width, int height);
  ~GlFramebuffer();
  GlFramebuffer(const GlFramebuffer&) = delete;
  GlFramebuffer& operator=(const GlFramebuffer&) = delete;

  // Reallocates the colour buffer (its contents are undefined afterwards).
  void resize(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  unsigned framebuffer_ = 0;
  unsigned colour_ = 0;
  int width_ = 0, height_ = 0;
};

}  // namespace svx::viewer
