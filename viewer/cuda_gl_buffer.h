#pragma once
// The viewer's CUDA–OpenGL interop path: an OpenGL pixel buffer object registered with CUDA
// (cudaGraphicsGLRegisterBuffer, write-discard). For each frame it is mapped
// (cudaGraphicsMapResources), the CUDA backend writes the frame into it as 8-bit RGBA on the
// device (RenderBackend::render_rgba8: render/display_pixel.h, the host path's rule), it is
// unmapped, and GlPresenter::upload_buffer fills the frame's texture from it inside the GPU. The
// float frame (16 bytes a pixel) never crosses PCIe, and the 8-bit frame is not uploaded back.
//
// Possible only when the GL context is on the CUDA device the renderer uses. The constructor
// checks that and registers the buffer; it throws InteropError naming why the path is
// unavailable (built without CUDA, no CUDA device, the context on another or no CUDA device,
// registration refused), and the viewer then keeps the host path (docs/VIEWER.md). This header
// needs no CUDA headers, so the viewer builds the same with and without nvcc.

#include <cstddef>
#include <functional>

#include "core/error.h"
#include "render/render_backend.h"

namespace svx::viewer {

class InteropError : public Error {
 public:
  using Error::Error;
};

// The CUDA device the CUDA backend renders on from this thread (cudaGetDevice), for choosing
// the headless GL context's device; -1 without CUDA or without a device. Leaves no CUDA error.
int current_cuda_device();

class CudaGlBuffer {
 public:
  // Needs a current OpenGL context, on the thread that renders with CUDA.
  CudaGlBuffer();
  ~CudaGlBuffer();
  CudaGlBuffer(const CudaGlBuffer&) = delete;
  CudaGlBuffer& operator=(const CudaGlBuffer&) = delete;

  // Maps the buffer (grown first when it holds fewer than width × height × 4 bytes), calls
  // write(target) — which must fill it on the device: rows of 4 × width bytes, row 0 first —
  // and unmaps it, also when write throws. Then gl_buffer() holds the frame. Throws
  // InteropError when the buffer cannot be grown or mapped (the caller falls back).
  void fill(int width, int height, render::Float3 background,
            const std::function<void(const render::Rgba8Target&)>& write);
  // The pixel buffer's GL name, for GlPresenter::upload_buffer.
  unsigned gl_buffer() const { return buffer_; }

 private:
  void allocate(std::size_t bytes);  // (re)allocates the GL store and registers it

  unsigned buffer_ = 0;
  std::size_t bytes_ = 0;
  void* resource_ = nullptr;  // the cudaGraphicsResource_t, opaque here
};

}  // namespace svx::viewer
