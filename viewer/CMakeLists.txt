# The interactive viewer (svx-view, docs/VIEWER.md): GLFW window or headless EGL, OpenGL 3.3 core presentation,
# Dear ImGui controls over the renderer of render/. Two libraries so the tests of the pure
# parts (camera, script, transfer-function edits) need no window or GL.
find_package(glfw3 3.3 CONFIG QUIET)
svx_require(glfw3_FOUND "GLFW 3.3" "libglfw3-dev")
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL QUIET)
svx_require(OPENGL_FOUND "OpenGL" "libgl-dev")
# Debian's libimgui-dev ships a static library with the GLFW and OpenGL 3 backends compiled in,
# and no CMake package: find it by hand. It is built against the system stb (libstb-dev: font
# rasteriser and rectangle packer), which must be linked after it.
find_path(SVX_IMGUI_INCLUDE_DIR imgui.h PATH_SUFFIXES imgui)
find_library(SVX_IMGUI_LIBRARY imgui)
find_library(SVX_STB_LIBRARY stb)
if(SVX_IMGUI_INCLUDE_DIR AND SVX_IMGUI_LIBRARY AND SVX_STB_LIBRARY
   AND EXISTS ${SVX_IMGUI_INCLUDE_DIR}/backends/imgui_impl_glfw.h)
  set(svx_imgui_found TRUE)
else()
  set(svx_imgui_found FALSE)
endif()
svx_require(svx_imgui_found "Dear ImGui (with the GLFW / OpenGL 3 backends) and stb" "libimgui-dev libstb-dev")

add_library(svx_imgui INTERFACE)
target_include_directories(svx_imgui SYSTEM INTERFACE ${SVX_IMGUI_INCLUDE_DIR} ${SVX_IMGUI_INCLUDE_DIR}/backends)
target_link_libraries(svx_imgui INTERFACE ${SVX_IMGUI_LIBRARY} ${SVX_STB_LIBRARY} glfw OpenGL::GL ${CMAKE_DL_LIBS})

add_library(svx_viewer_model STATIC
  camera_controller.cpp interaction_script.cpp transfer_edit.cpp frame_pixels.cpp render_session.cpp)
target_link_libraries(svx_viewer_model
  PUBLIC svx_render nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt svx_warnings)

# The headless mode's EGL context (egl_context.cpp) loads libEGL.so.1 with dlopen: only the
# headers are needed here (libegl-dev).
find_path(SVX_EGL_INCLUDE_DIR EGL/egl.h)
svx_require(SVX_EGL_INCLUDE_DIR "EGL headers" "libegl-dev")

add_library(svx_viewer STATIC
  viewer_app.cpp gl_presenter.cpp cuda_gl_buffer.cpp tf_editor.cpp control_panel.cpp
  stats_overlay.cpp glfw_window_surface.cpp headless_surface.cpp egl_context.cpp
  gl_framebuffer.cpp)
target_include_directories(svx_viewer SYSTEM PRIVATE ${SVX_EGL_INCLUDE_DIR})
target_link_libraries(svx_viewer
  PUBLIC svx_viewer_model svx_render_flags
  PRIVATE svx_imgui glfw OpenGL::GL fmt::fmt svx_warnings ${CMAKE_DL_LIBS})
# CUDA–OpenGL interop (cuda_gl_buffer.cpp): host API calls of the CUDA runtime, compiled by the
# C++ compiler. Without nvcc the file builds a stub that always reports the path unavailable.
if(SVX_HAVE_CUDA)
  target_link_libraries(svx_viewer PRIVATE CUDA::cudart)
  target_compile_definitions(svx_viewer PRIVATE SVX_VIEWER_HAVE_CUDA=1)
endif()
