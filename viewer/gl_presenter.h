#pragma once
// Puts rendered frames on the screen: each frame (8-bit RGBA) becomes a texture drawn as one
// full-screen triangle of an OpenGL 3.3 core context. A frame comes either from host memory
// (the backend's 8-bit frame: the CPU backend, or CUDA without interop) or from an OpenGL pixel
// buffer the CUDA backend wrote on the device (viewer/cuda_gl_buffer.h: the interop path, no
// host round trip); both hold the same bytes, and from here on they are treated alike. Two
// textures: when the renderer refines the cut of an unchanged view (bricks arrived, or full
// resolution after a move), the new frame fades in over the one shown for `blend_seconds`, so
// refinement does not pop. A frame at the window's size is sampled with GL_NEAREST, so the
// window shows exactly the uploaded pixels; a reduced-resolution frame (camera moving) is
// magnified with GL_LINEAR.

#include <cstdint>
#include <vector>

namespace svx::viewer {

class GlPresenter {
 public:
  // Needs a current OpenGL 3.3 core context; throws Error when the shaders do not build.
  GlPresenter();
  ~GlPresenter();
  GlPresenter(const GlPresenter&) = delete;
  GlPresenter& operator=(const GlPresenter&) = delete;

  // A new frame, width × height × 4 bytes, row 0 at the top. With `blend`, it fades in over the
  // frame shown now, starting at `now` (seconds).
  void upload(const std::vector<uint8_t>& rgba, int width, int height, bool blend, double now);
  // The same from the GL pixel buffer object `pixel_buffer`, holding width × height × 4 bytes
  // from offset 0 (the interop path): the texture is filled inside the GPU.
  void upload_buffer(unsigned pixel_buffer, int width, int height, bool blend, double now);
  // Draws the frame over the whole framebuffer (viewport fb_width × fb_height).
  void draw(int fb_width, int fb_height, double now);
  bool blending(double now) const { return has_previous_ && now < blend_start_ + blend_seconds_; }
  void set_blend_seconds(double s) { blend_seconds_ = s; }
  int frame_width() const { return width_[current_]; }
  int frame_height() const { return height_[current_]; }
  bool has_frame() const { return width_[current_] > 0; }

  // The framebuffer's pixels as RGB rows, row 0 at the top, from `gl_read_buffer` of the bound
  // read framebuffer: GL_BACK of a window (before the UI is drawn over it), GL_COLOR_ATTACHMENT0
  // of a framebuffer object (viewer/gl_framebuffer.h). DisplaySurface::read_buffer says which.
  static std::vector<uint8_t> read_back(int fb_width, int fb_height, unsigned gl_read_buffer);

 private:
  // Stores the frame into the texture it goes to (swapping for a blend); `pixels` is a host
  // pointer, or an offset into the bound GL_PIXEL_UNPACK_BUFFER.
  void store(const void* pixels, int width, int height, bool blend, double now);

  unsigned program_ = 0;
  unsigned vao_ = 0;
  unsigned textures_[2] = {0, 0};
  int width_[2] = {0, 0};
  int height_[2] = {0, 0};
  int current_ = 0;
  bool has_previous_ = false;
  double blend_start_ = -1e30;
  double blend_seconds_ = 0.15;
  int u_current_ = -1, u_previous_ = -1, u_mix_ = -1;
};

}  // namespace svx::viewer
