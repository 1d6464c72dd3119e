#include "viewer/cuda_gl_buffer.h"

#if SVX_VIEWER_HAVE_CUDA
// GL entry points straight from libGL, as in viewer/gl_presenter.cpp; cuda_gl_interop.h wants
// the GL headers first.
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <cuda_gl_interop.h>
#include <cuda_runtime.h>

#include <algorithm>
#include <string>

namespace svx::viewer {
namespace {

// The message of a failed call. A failed runtime call also stays behind as the thread's last
// error, and the backend's next launch check (cudaGetLastError) would report it as the
// kernel's: it is cleared here.
std::string cuda_failure(cudaError_t err, const char* what) {
  cudaGetLastError();
  return std::string(what) + ": " + cudaGetErrorString(err);
}

std::string gl_renderer() {
  const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return name != nullptr ? name : "unknown renderer";
}

cudaGraphicsResource_t as_resource(void* r) {
  return static_cast<cudaGraphicsResource_t>(r);
}

}  // namespace

int current_cuda_device() {
  int count = 0, device = -1;
  if (cudaGetDeviceCount(&count) != cudaSuccess || count == 0 ||
      cudaGetDevice(&device) != cudaSuccess)
    device = -1;
  cudaGetLastError();
  return device;
}

CudaGlBuffer::CudaGlBuffer() {
  // The device the CUDA backend made current on this thread (it renders on the UI thread).
  int device = -1;
  cudaError_t err = cudaGetDevice(&device);
  if (err != cudaSuccess) throw InteropError(cuda_failure(err, "no CUDA device"));
  // The CUDA devices behind the current GL context: interop needs the one CUDA renders on. A
  // context elsewhere (Mesa, another vendor, a remote X server) lists none. Where the query
  // itself fails, registration below is the test (it fails on a foreign context) and the
  // query's message goes with its refusal.
  unsigned count = 0;
  int gl_devices[8] = {};
  err = cudaGLGetDevices(&count, gl_devices, 8, cudaGLDeviceListAll);
  std::string query_failure;
  if (err != cudaSuccess) {
    query_failure = "; " + cuda_failure(err, "cudaGLGetDevices");
  } else if (count == 0) {
    throw InteropError("the OpenGL context (" + gl_renderer() + ") is on no CUDA device");
  } else {
    int* listed_end = gl_devices + std::min(count, 8u);
    if (std::find(gl_devices, listed_end, device) == listed_end)
      throw InteropError("the OpenGL context (" + gl_renderer() + ") is not on CUDA device " +
                         std::to_string(device));
  }
  glGenBuffers(1, &buffer_);
  try {
    allocate(std::size_t(256) * 256 * 4);  // registration is tried now: a refusal shows at start
  } catch (const InteropError& e) {
    glDeleteBuffers(1, &buffer_);
    throw InteropError("OpenGL context " + gl_renderer() + ": " + e.what() + query_failure);
  }
}

CudaGlBuffer::~CudaGlBuffer() {
  if (resource_ != nullptr) cudaGraphicsUnregisterResource(as_resource(resource_));
  glDeleteBuffers(1, &buffer_);
}

void CudaGlBuffer::allocate(std::size_t bytes) {
  // A registered buffer's store cannot change: unregister, reallocate, register again.
  if (resource_ != nullptr) cudaGraphicsUnregisterResource(as_resource(resource_));
  resource_ = nullptr;
  bytes_ = 0;
  for (int i = 0; i < 16 && glGetError() != GL_NO_ERROR; ++i) {
  }  // earlier errors are not this call's
  glBindBuffer(GL_PIXEL_UNPACK_BUFFER, buffer_);
  glBufferData(GL_PIXEL_UNPACK_BUFFER, GLsizeiptr(bytes), nullptr, GL_STREAM_DRAW);
  glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
  if (const GLenum gl = glGetError(); gl != GL_NO_ERROR)
    throw InteropError("glBufferData of " + std::to_string(bytes) + " bytes failed (GL error " +
                       std::to_string(gl) + ")");
  cudaGraphicsResource_t r = nullptr;
  const cudaError_t err =
      cudaGraphicsGLRegisterBuffer(&r, buffer_, cudaGraphicsRegisterFlagsWriteDiscard);
  if (err != cudaSuccess) throw InteropError(cuda_failure(err, "cudaGraphicsGLRegisterBuffer"));
  resource_ = r;
  bytes_ = bytes;
}

void CudaGlBuffer::fill(int width, int height, render::Float3 background,
                        const std::function<void(const render::Rgba8Target&)>& write) {
  const std::size_t pitch = std::size_t(width) * 4;
  const std::size_t need = pitch * std::size_t(height);
  if (need > bytes_) allocate(need);
  cudaGraphicsResource_t r = as_resource(resource_);
  cudaError_t err = cudaGraphicsMapResources(1, &r, 0);
  if (err != cudaSuccess) throw InteropError(cuda_failure(err, "cudaGraphicsMapResources"));
  void* pointer = nullptr;
  std::size_t size = 0;
  err = cudaGraphicsResourceGetMappedPointer(&pointer, &size, r);
  if (err != cudaSuccess || size < need) {
    const std::string why = err != cudaSuccess
                                ? cuda_failure(err, "cudaGraphicsResourceGetMappedPointer")
                                : "the mapped buffer is smaller than the frame";
    cudaGraphicsUnmapResources(1, &r, 0);
    throw InteropError(why);
  }
  try {
    write({static_cast<uint8_t*>(pointer), pitch, background});
  } catch (...) {
    cudaGraphicsUnmapResources(1, &r, 0);
    throw;
  }
  // Unmapping orders the kernel's writes before GL's next use of the buffer.
  err = cudaGraphicsUnmapResources(1, &r, 0);
  if (err != cudaSuccess) throw InteropError(cuda_failure(err, "cudaGraphicsUnmapResources"));
}

}  // namespace svx::viewer

#else  // built without CUDA: the interop path does not exist, the viewer keeps the host path

namespace svx::viewer {

int current_cuda_device() {
  return -1;
}

CudaGlBuffer::CudaGlBuffer() {
  throw InteropError("svx was built without CUDA");
}
CudaGlBuffer::~CudaGlBuffer() = default;
void CudaGlBuffer::allocate(std::size_t) {}
void CudaGlBuffer::fill(int, int, render::Float3,
                        const std::function<void(const render::Rgba8Target&)>&) {
  throw InteropError("svx was built without CUDA");
}

}  // namespace svx::viewer

#endif
