# The ray caster: LOD cut, brick cache and loader, the per-ray code (header-only, host/device),
# the TBB CPU backend and, when nvcc exists, the CUDA backend. No MPI.
set(SVX_RENDER_SOURCES
  brick_cache.cpp brick_loader.cpp camera.cpp cpu_backend.cpp image_io.cpp lod_cut.cpp
  render_names.cpp render_settings.cpp renderer.cpp settings_file.cpp summary_store.cpp
  transfer_function.cpp transfer_resolve.cpp)
add_library(svx_render STATIC ${SVX_RENDER_SOURCES})
target_link_libraries(svx_render
  PUBLIC svx_db svx_core TBB::tbb nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PNG::PNG svx_toml fmt::fmt svx_warnings)

# The flags svx-render, svx-view and svx-accuracy share (render/render_flags.h), over CLI11.
add_library(svx_render_flags STATIC render_flags.cpp)
target_link_libraries(svx_render_flags PUBLIC svx_render PRIVATE CLI11::CLI11 fmt::fmt svx_warnings)

if(SVX_HAVE_CUDA)
  # Device translation units are C++17 (see core/host_device.h); the launch wrapper passes
  # lambdas to kernels, hence extended lambdas.
  add_library(svx_render_cuda STATIC cuda/cuda_backend.cu cuda/staged_upload.cu)
  target_link_libraries(svx_render_cuda PUBLIC svx_core CUDA::cudart PRIVATE svx_warnings)
  set_target_properties(svx_render_cuda PROPERTIES CUDA_STANDARD 17 CUDA_SEPARABLE_COMPILATION OFF
                                                   POSITION_INDEPENDENT_CODE ON)
  target_compile_options(svx_render_cuda PRIVATE
    $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr --extended-lambda -lineinfo>)
  # The register cap (render/cuda/cuda_parallel_for.cuh): blocks per multiprocessor the kernels
  # must fit, 0 for no bound.
  set(SVX_CUDA_MIN_BLOCKS 6 CACHE STRING "__launch_bounds__ minimum blocks per multiprocessor (0: none)")
  target_compile_definitions(svx_render_cuda PRIVATE SVX_CUDA_MIN_BLOCKS=${SVX_CUDA_MIN_BLOCKS})
  target_link_libraries(svx_render PUBLIC svx_render_cuda)
  target_compile_definitions(svx_render PRIVATE SVX_RENDER_HAVE_CUDA=1)
endif()

# The effects and cut benchmarks live in bench/ with the others but are defined here, beside
# their library.
if(SVX_BUILD_BENCH)
  add_executable(svx_render_effects_bench ${PROJECT_SOURCE_DIR}/bench/render_effects_bench.cpp)
  target_link_libraries(svx_render_effects_bench PRIVATE svx_render svx_merge svx_synth benchmark::benchmark svx_warnings)
  # The cut's cost per frame on a scene's database (docs/RENDERING.md).
  add_executable(svx_lod_cut_bench ${PROJECT_SOURCE_DIR}/bench/lod_cut_bench.cpp)
  target_link_libraries(svx_lod_cut_bench PRIVATE svx_render_flags svx_render benchmark::benchmark svx_warnings)
endif()
