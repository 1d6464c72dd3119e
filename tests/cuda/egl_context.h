#pragma once
// A headless OpenGL 3.3 core context for tests on a GPU host with no X server: EGL on an EGL
// device (EGL_EXT_device_enumeration + EGL_EXT_platform_device), a pbuffer surface,
// eglBindAPI(EGL_OPENGL_API). libEGL.so.1 is loaded with dlopen at run time, not linked, so the
// test binary starts — and its cases that need no GL run — on a machine without libEGL or
// without the driver's EGL vendor library (libEGL_nvidia); every way this can fail leaves a
// reason for GTEST_SKIP. The GL calls themselves go through libGL (glvnd), which dispatches to
// whichever vendor libEGL made current.

// No prototypes: every EGL function is a pointer looked up in the loaded library, so nothing
// here can link against libEGL by accident.
#define EGL_EGL_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>

#include <cstdio>
#include <string>
#include <vector>

namespace svx::testing {

class EglContext {
 public:
  // Makes a width × height pbuffer context current on this thread. With cuda_device ≥ 0 the
  // EGL device that is that CUDA device (EGL_NV_device_cuda) is tried first, then the others.
  EglContext(int width, int height, int cuda_device) {
    library_ = ::dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
    if (library_ == nullptr) {
      const char* e = ::dlerror();
      failure_ = std::string("cannot load libEGL.so.1 (") + (e != nullptr ? e : "?") + ")";
      return;
    }
    if (!load()) return;
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (query_devices_(16, devices, &count) == EGL_FALSE || count == 0) {
      failure_ = "eglQueryDevicesEXT lists no EGL device (no EGL vendor library for a GPU?)";
      return;
    }
    std::vector<EGLDeviceEXT> order;
    for (int pass = 0; pass < 2; ++pass)
      for (EGLint i = 0; i < count; ++i)
        if ((cuda_ordinal(devices[i]) == cuda_device && cuda_device >= 0) == (pass == 0))
          order.push_back(devices[i]);
    for (EGLDeviceEXT d : order) {
      std::string why;
      if (try_device(d, width, height, why)) {
        failure_.clear();
        return;
      }
      failure_ += (failure_.empty() ? "" : "; ") + device_name(d) + ": " + why;
    }
  }
  ~EglContext() {
    if (display_ != EGL_NO_DISPLAY) {
      make_current_(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (context_ != EGL_NO_CONTEXT) destroy_context_(display_, context_);
      if (surface_ != EGL_NO_SURFACE) destroy_surface_(display_, surface_);
      terminate_(display_);
    }
    // libEGL stays loaded: vendor libraries may keep thread-exit hooks into it.
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  bool ok() const { return context_ != EGL_NO_CONTEXT; }
  const std::string& failure() const { return failure_; }  // why there is no context
  const std::string& device() const { return device_; }    // the EGL device used

 private:
  template <typename F>
  bool symbol(F& f, const char* name, bool extension) {
    f = extension ? reinterpret_cast<F>(get_proc_(name))
                  : reinterpret_cast<F>(::dlsym(library_, name));
    if (f == nullptr) failure_ = std::string("libEGL.so.1 has no ") + name;
    return f != nullptr;
  }
  bool load() {
    if (!symbol(get_proc_, "eglGetProcAddress", false)) return false;
    const bool core =
        symbol(initialize_, "eglInitialize", false) && symbol(terminate_, "eglTerminate", false) &&
        symbol(choose_config_, "eglChooseConfig", false) &&
        symbol(create_pbuffer_, "eglCreatePbufferSurface", false) &&
        symbol(bind_api_, "eglBindAPI", false) &&
        symbol(create_context_, "eglCreateContext", false) &&
        symbol(make_current_, "eglMakeCurrent", false) &&
        symbol(destroy_context_, "eglDestroyContext", false) &&
        symbol(destroy_surface_, "eglDestroySurface", false) &&
        symbol(get_error_, "eglGetError", false) && symbol(query_string_, "eglQueryString", false);
    if (!core) return false;
    const bool ext = symbol(query_devices_, "eglQueryDevicesEXT", true) &&
                     symbol(query_device_string_, "eglQueryDeviceStringEXT", true) &&
                     symbol(query_device_attrib_, "eglQueryDeviceAttribEXT", true) &&
                     symbol(platform_display_, "eglGetPlatformDisplayEXT", true);
    if (!ext) {
      const char* client = query_string_(EGL_NO_DISPLAY, EGL_EXTENSIONS);
      failure_ += std::string(
                      " (EGL_EXT_device_enumeration / EGL_EXT_platform_device missing; "
                      "client extensions: ") +
                  (client != nullptr ? client : "none") + ")";
    }
    return ext;
  }
  bool has_extension(EGLDeviceEXT d, const char* name) {
    const char* list = query_device_string_(d, EGL_EXTENSIONS);
    if (list == nullptr) return false;
    const std::string padded = " " + std::string(list) + " ";
    return padded.find(" " + std::string(name) + " ") != std::string::npos;
  }
  int cuda_ordinal(EGLDeviceEXT d) {
    EGLAttrib ordinal = -1;
    if (!has_extension(d, "EGL_NV_device_cuda") ||
        query_device_attrib_(d, EGL_CUDA_DEVICE_NV, &ordinal) == EGL_FALSE)
      return -1;
    return int(ordinal);
  }
  std::string device_name(EGLDeviceEXT d) {
    std::string name = "EGL device";
    if (has_extension(d, "EGL_EXT_device_drm"))
      if (const char* file = query_device_string_(d, EGL_DRM_DEVICE_FILE_EXT))
        name += std::string(" ") + file;
    if (has_extension(d, "EGL_MESA_device_software")) name += " (Mesa software)";
    if (const int cuda = cuda_ordinal(d); cuda >= 0)
      name += " = CUDA device " + std::to_string(cuda);
    return name;
  }
  std::string egl_error(const char* what) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", unsigned(get_error_()));
    return std::string(what) + " failed (EGL error " + code + ")";
  }
  bool try_device(EGLDeviceEXT d, int width, int height, std::string& why) {
    EGLDisplay display = platform_display_(EGL_PLATFORM_DEVICE_EXT, d, nullptr);
    EGLint major = 0, minor = 0;
    if (display == EGL_NO_DISPLAY) {
      why = egl_error("eglGetPlatformDisplayEXT");
      return false;
    }
    if (initialize_(display, &major, &minor) == EGL_FALSE) {
      why = egl_error("eglInitialize");
      return false;
    }
    // clang-format off
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                                     EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                     EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                                     EGL_ALPHA_SIZE, 8, EGL_NONE};
    // clang-format on
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (choose_config_(display, config_attribs, &config, 1, &configs) == EGL_FALSE ||
        configs == 0) {
      why = "no RGBA8 pbuffer config for desktop OpenGL";
      terminate_(display);
      return false;
    }
    const EGLint surface_attribs[] = {EGL_WIDTH, width, EGL_HEIGHT, height, EGL_NONE};
    EGLSurface surface = create_pbuffer_(display, config, surface_attribs);
    if (surface == EGL_NO_SURFACE) {
      why = egl_error("eglCreatePbufferSurface");
      terminate_(display);
      return false;
    }
    if (bind_api_(EGL_OPENGL_API) == EGL_FALSE) {
      why = egl_error("eglBindAPI(EGL_OPENGL_API)");
      destroy_surface_(display, surface);
      terminate_(display);
      return false;
    }
    // clang-format off
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    // clang-format on
    EGLContext context = create_context_(display, config, EGL_NO_CONTEXT, context_attribs);
    if (context == EGL_NO_CONTEXT) {
      why = egl_error("eglCreateContext (OpenGL 3.3 core)");
      destroy_surface_(display, surface);
      terminate_(display);
      return false;
    }
    if (make_current_(display, surface, surface, context) == EGL_FALSE) {
      why = egl_error("eglMakeCurrent");
      destroy_context_(display, context);
      destroy_surface_(display, surface);
      terminate_(display);
      return false;
    }
    display_ = display;
    surface_ = surface;
    context_ = context;
    device_ = device_name(d) + ", EGL " + std::to_string(major) + "." + std::to_string(minor);
    return true;
  }

  void* library_ = nullptr;
  std::string failure_, device_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLSurface surface_ = EGL_NO_SURFACE;
  EGLContext context_ = EGL_NO_CONTEXT;
  PFNEGLGETPROCADDRESSPROC get_proc_ = nullptr;
  PFNEGLINITIALIZEPROC initialize_ = nullptr;
  PFNEGLTERMINATEPROC terminate_ = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config_ = nullptr;
  PFNEGLCREATEPBUFFERSURFACEPROC create_pbuffer_ = nullptr;
  PFNEGLBINDAPIPROC bind_api_ = nullptr;
  PFNEGLCREATECONTEXTPROC create_context_ = nullptr;
  PFNEGLMAKECURRENTPROC make_current_ = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context_ = nullptr;
  PFNEGLDESTROYSURFACEPROC destroy_surface_ = nullptr;
  PFNEGLGETERRORPROC get_error_ = nullptr;
  PFNEGLQUERYSTRINGPROC query_string_ = nullptr;
  PFNEGLQUERYDEVICESEXTPROC query_devices_ = nullptr;
  PFNEGLQUERYDEVICESTRINGEXTPROC query_device_string_ = nullptr;
  PFNEGLQUERYDEVICEATTRIBEXTPROC query_device_attrib_ = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC platform_display_ = nullptr;
};

}  // namespace svx::testing
