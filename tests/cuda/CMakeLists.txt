# The split-voxel primitive's host/device code compiled by nvcc (CI has nvcc, no GPU). The test
# decodes planes and samples split voxels on the device and compares with the host; without a
# GPU it reports itself skipped.
add_executable(svx_cuda_tests split_voxel_device_test.cu)
target_link_libraries(svx_cuda_tests PRIVATE svx_core GTest::gtest_main CUDA::cudart svx_warnings)
set_target_properties(svx_cuda_tests PROPERTIES CUDA_STANDARD 17 CUDA_SEPARABLE_COMPILATION OFF)
target_compile_options(svx_cuda_tests PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr>)
gtest_discover_tests(svx_cuda_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cuda)

# The viewer's CUDA–OpenGL interop path against its host path, in a headless OpenGL context made
# through EGL (no X server; viewer/egl_context.h, which loads libEGL at run time). Without a CUDA device or an EGL context on it the GPU cases report themselves
# skipped; the host path through EGL runs wherever a context can be made (Mesa's too).
if(TARGET svx_viewer)
  set(OpenGL_GL_PREFERENCE GLVND)  # as viewer/ does: the imported target is per directory
  find_package(OpenGL REQUIRED)
  add_executable(svx_interop_tests cuda_gl_interop_test.cpp)
  target_link_libraries(svx_interop_tests PRIVATE
    svx_viewer svx_accuracy svx_render svx_merge svx_synth OpenGL::GL CUDA::cudart ${CMAKE_DL_LIBS}
    GTest::gtest_main svx_warnings)
  gtest_discover_tests(svx_interop_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cuda)
endif()
