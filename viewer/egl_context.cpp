#include "viewer/egl_context.h"

// No prototypes: every EGL function is a pointer looked up in the loaded library, so nothing
// here can link against libEGL by accident.
#define EGL_EGL_PROTOTYPES 0
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <dlfcn.h>

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace svx::viewer {
namespace {

bool listed(const char* list, const char* name) {
  if (list == nullptr) return false;
  // Whole words of a blank-separated list.
  const std::string_view all(list), word(name);
  for (std::size_t at = all.find(word); at != std::string_view::npos; at = all.find(word, at + 1)) {
    const std::size_t end = at + word.size();
    if ((at == 0 || all[at - 1] == ' ') && (end == all.size() || all[end] == ' ')) return true;
  }
  return false;
}

}  // namespace

struct EglContext::Impl {
  void* library = nullptr;
  std::string description;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLSurface surface = EGL_NO_SURFACE;
  EGLContext context = EGL_NO_CONTEXT;

  PFNEGLGETPROCADDRESSPROC get_proc = nullptr;
  PFNEGLGETDISPLAYPROC get_display = nullptr;
  PFNEGLINITIALIZEPROC initialize = nullptr;
  PFNEGLTERMINATEPROC terminate = nullptr;
  PFNEGLCHOOSECONFIGPROC choose_config = nullptr;
  PFNEGLCREATEPBUFFERSURFACEPROC create_pbuffer = nullptr;
  PFNEGLBINDAPIPROC bind_api = nullptr;
  PFNEGLCREATECONTEXTPROC create_context = nullptr;
  PFNEGLMAKECURRENTPROC make_current = nullptr;
  PFNEGLDESTROYCONTEXTPROC destroy_context = nullptr;
  PFNEGLDESTROYSURFACEPROC destroy_surface = nullptr;
  PFNEGLGETERRORPROC get_error = nullptr;
  PFNEGLQUERYSTRINGPROC query_string = nullptr;
  // Extensions: null where the library lacks them.
  PFNEGLQUERYDEVICESEXTPROC query_devices = nullptr;
  PFNEGLQUERYDEVICESTRINGEXTPROC query_device_string = nullptr;
  PFNEGLQUERYDEVICEATTRIBEXTPROC query_device_attrib = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC platform_display = nullptr;

  template <typename F>
  void core(F& f, const char* name) {
    f = reinterpret_cast<F>(::dlsym(library, name));
    if (f == nullptr) throw EglError(std::string("libEGL.so.1 has no ") + name);
  }
  template <typename F>
  void extension(F& f, const char* name) {
    f = reinterpret_cast<F>(get_proc(name));
  }
  void load() {
    library = ::dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
    if (library == nullptr) {
      const char* e = ::dlerror();
      throw EglError(std::string("cannot load libEGL.so.1 (") + (e != nullptr ? e : "?") + ")");
    }
    core(get_proc, "eglGetProcAddress");
    core(get_display, "eglGetDisplay");
    core(initialize, "eglInitialize");
    core(terminate, "eglTerminate");
    core(choose_config, "eglChooseConfig");
    core(create_pbuffer, "eglCreatePbufferSurface");
    core(bind_api, "eglBindAPI");
    core(create_context, "eglCreateContext");
    core(make_current, "eglMakeCurrent");
    core(destroy_context, "eglDestroyContext");
    core(destroy_surface, "eglDestroySurface");
    core(get_error, "eglGetError");
    core(query_string, "eglQueryString");
    extension(query_devices, "eglQueryDevicesEXT");
    extension(query_device_string, "eglQueryDeviceStringEXT");
    extension(query_device_attrib, "eglQueryDeviceAttribEXT");
    extension(platform_display, "eglGetPlatformDisplayEXT");
  }

  std::string egl_error(const char* what) const {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", unsigned(get_error()));
    return std::string(what) + " failed (EGL error " + code + ")";
  }
  bool device_has(EGLDeviceEXT d, const char* name) const {
    return listed(query_device_string(d, EGL_EXTENSIONS), name);
  }
  int cuda_ordinal(EGLDeviceEXT d) const {
    EGLAttrib ordinal = -1;
    if (query_device_attrib == nullptr || !device_has(d, "EGL_NV_device_cuda") ||
        query_device_attrib(d, EGL_CUDA_DEVICE_NV, &ordinal) == EGL_FALSE)
      return -1;
    return int(ordinal);
  }
  bool software(EGLDeviceEXT d) const { return device_has(d, "EGL_MESA_device_software"); }
  std::string device_name(EGLDeviceEXT d) const {
    std::string name = "EGL device";
    if (device_has(d, "EGL_EXT_device_drm"))
      if (const char* file = query_device_string(d, EGL_DRM_DEVICE_FILE_EXT))
        name += std::string(" ") + file;
    if (software(d)) name += " (Mesa software)";
    if (const int cuda = cuda_ordinal(d); cuda >= 0)
      name += " = CUDA device " + std::to_string(cuda);
    return name;
  }

  // Initialises `d` and makes an OpenGL 3.3 core context current on it; on failure leaves
  // nothing behind and says why.
  bool try_display(EGLDisplay d, const std::string& name, std::string& why) {
    if (d == EGL_NO_DISPLAY) {
      why = egl_error("getting the display");
      return false;
    }
    EGLint major = 0, minor = 0;
    if (initialize(d, &major, &minor) == EGL_FALSE) {
      why = egl_error("eglInitialize");
      return false;
    }
    const bool surfaceless = listed(query_string(d, EGL_EXTENSIONS), "EGL_KHR_surfaceless_context");
    EGLConfig config = nullptr;
    EGLint configs = 0;
    // A pbuffer-capable config where there is one (the fallback needs it), else any.
    for (const EGLint surface_type : {EGLint(EGL_PBUFFER_BIT), EGLint(EGL_DONT_CARE)}) {
      // clang-format off
      const EGLint attribs[] = {EGL_SURFACE_TYPE, surface_type,
                                EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                                EGL_ALPHA_SIZE, 8, EGL_NONE};
      // clang-format on
      if (choose_config(d, attribs, &config, 1, &configs) == EGL_TRUE && configs > 0) break;
      configs = 0;
      if (!surfaceless) break;  // a surfaceless-less display needs the pbuffer config
    }
    auto fail = [&](std::string text, EGLContext c, EGLSurface s) {
      why = std::move(text);
      if (c != EGL_NO_CONTEXT) destroy_context(d, c);
      if (s != EGL_NO_SURFACE) destroy_surface(d, s);
      terminate(d);
      return false;
    };
    if (configs == 0)
      return fail("no RGBA8 config for desktop OpenGL", EGL_NO_CONTEXT, EGL_NO_SURFACE);
    if (bind_api(EGL_OPENGL_API) == EGL_FALSE)
      return fail(egl_error("eglBindAPI(EGL_OPENGL_API)"), EGL_NO_CONTEXT, EGL_NO_SURFACE);
    // clang-format off
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                      EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    // clang-format on
    EGLContext c = create_context(d, config, EGL_NO_CONTEXT, context_attribs);
    if (c == EGL_NO_CONTEXT)
      return fail(egl_error("eglCreateContext (OpenGL 3.3 core)"), EGL_NO_CONTEXT, EGL_NO_SURFACE);
    EGLSurface s = EGL_NO_SURFACE;
    if (!surfaceless) {
      const EGLint surface_attribs[] = {EGL_WIDTH, 16, EGL_HEIGHT, 16, EGL_NONE};
      s = create_pbuffer(d, config, surface_attribs);
      if (s == EGL_NO_SURFACE)
        return fail(egl_error("eglCreatePbufferSurface (no EGL_KHR_surfaceless_context)"), c, s);
    }
    if (make_current(d, s, s, c) == EGL_FALSE) return fail(egl_error("eglMakeCurrent"), c, s);
    display = d;
    surface = s;
    context = c;
    description = name + ", EGL " + std::to_string(major) + "." + std::to_string(minor) +
                  (surfaceless ? ", surfaceless" : ", 16x16 pbuffer");
    return true;
  }

  void open(int cuda_device) {
    load();
    std::string failures;
    auto note = [&](const std::string& name, const std::string& why) {
      failures += (failures.empty() ? "" : "; ") + name + ": " + why;
    };
    // 1. EGL devices, the CUDA device's first and Mesa's software one last.
    EGLint count = 0;
    EGLDeviceEXT devices[16];
    if (query_devices == nullptr || query_device_string == nullptr || platform_display == nullptr) {
      note("EGL devices", "EGL_EXT_device_enumeration / EGL_EXT_platform_device missing");
    } else if (query_devices(16, devices, &count) == EGL_FALSE || count == 0) {
      note("EGL devices", "eglQueryDevicesEXT lists none");
    } else {
      std::vector<EGLDeviceEXT> order;
      for (int pass = 0; pass < 3; ++pass)
        for (EGLint i = 0; i < count; ++i) {
          const bool mine = cuda_device >= 0 && cuda_ordinal(devices[i]) == cuda_device;
          const int rank = mine ? 0 : software(devices[i]) ? 2 : 1;
          if (rank == pass) order.push_back(devices[i]);
        }
      for (EGLDeviceEXT dev : order) {
        std::string why;
        const std::string name = device_name(dev);
        if (try_display(platform_display(EGL_PLATFORM_DEVICE_EXT, dev, nullptr), name, why)) return;
        note(name, why);
      }
    }
    // 2. Mesa's surfaceless platform.
    std::string why;
    const char* client = query_string(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (platform_display != nullptr && listed(client, "EGL_MESA_platform_surfaceless")) {
      if (try_display(platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                      "Mesa surfaceless platform", why))
        return;
      note("Mesa surfaceless platform", why);
    }
    // 3. The default display.
    if (try_display(get_display(EGL_DEFAULT_DISPLAY), "EGL default display", why)) return;
    note("EGL default display", why);
    throw EglError("no headless OpenGL 3.3 core context through EGL: " + failures);
  }
};

EglContext::EglContext(int cuda_device) : impl_(std::make_unique<Impl>()) {
  impl_->open(cuda_device);
}

EglContext::~EglContext() {
  Impl& i = *impl_;
  if (i.display != EGL_NO_DISPLAY) {
    i.make_current(i.display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (i.context != EGL_NO_CONTEXT) i.destroy_context(i.display, i.context);
    if (i.surface != EGL_NO_SURFACE) i.destroy_surface(i.display, i.surface);
    i.terminate(i.display);
  }
  // libEGL stays loaded: vendor libraries may keep thread-exit hooks into it.
}

const std::string& EglContext::description() const {
  return impl_->description;
}

}  // namespace svx::viewer
