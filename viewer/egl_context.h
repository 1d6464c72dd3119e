#pragma once
// A headless OpenGL 3.3 core context made through EGL, with no window system: svx-view's
// `--headless` mode (viewer/headless_surface.h) and the CUDA–OpenGL interop test use it. The
// display is, in this order of preference:
//   1. an EGL device (EGL_EXT_device_enumeration + EGL_EXT_platform_device): the one that is
//      the given CUDA device first (EGL_NV_device_cuda), then the other hardware devices, Mesa's
//      software device (EGL_MESA_device_software) last;
//   2. Mesa's surfaceless platform (EGL_MESA_platform_surfaceless);
//   3. eglGetDisplay(EGL_DEFAULT_DISPLAY) (Mesa honours EGL_PLATFORM there).
// The context has no surface (EGL_KHR_surfaceless_context) where the display allows it, else a
// 16 × 16 pbuffer it never draws to: everything is drawn into a framebuffer object
// (viewer/gl_framebuffer.h). libEGL.so.1 is loaded with dlopen at run time, not linked, so the
// programs start on a machine without it (only the headless mode then fails, naming why). The
// GL calls themselves go through libGL (glvnd), which dispatches to whichever vendor libEGL
// made current.

#include <memory>
#include <string>

#include "core/error.h"

namespace svx::viewer {

// No headless context can be made; the message lists what was tried and why each failed.
class EglError : public Error {
 public:
  using Error::Error;
};

class EglContext {
 public:
  // Makes the context current on this thread. cuda_device ≥ 0: prefer the EGL device that is
  // that CUDA device. Throws EglError.
  explicit EglContext(int cuda_device);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // What the context is on: the EGL device or platform, surfaceless or pbuffer, EGL version.
  const std::string& description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svx::viewer
