cmake_minimum_required(VERSION 3.25)

# CUDA is optional at configure time: the renderer's device code is built when nvcc exists
# (it does in CI, without a GPU). Look for it before project() so the language can be enabled.
include(CheckLanguage)
if(NOT DEFINED CMAKE_CUDA_COMPILER AND EXISTS /usr/local/cuda/bin/nvcc)
  set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc)
endif()

project(svx VERSION 0.1.0 LANGUAGES C CXX)

option(SVX_WITH_CUDA "Build CUDA device code when nvcc is found" ON)
option(SVX_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SVX_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SVX_BUILD_RENDER "Build the renderer (svx-render)" ON)
option(SVX_BUILD_PYTHON "Build the Python module svx (pybind11)" ON)
option(SVX_BUILD_VIEWER "Build the interactive viewer (svx-view: GLFW, OpenGL, Dear ImGui)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SvxDependencies)
include(SvxWarnings)

# Every stage includes headers by their path from the repository root ("core/split_voxel.h"),
# so the data flow is readable from the includes.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(partition)
add_subdirectory(pipeline)
add_subdirectory(merge)
add_subdirectory(synth)
if(SVX_BUILD_RENDER)
  add_subdirectory(render)
endif()
if(SVX_BUILD_VIEWER AND TARGET svx_render)
  add_subdirectory(viewer)
endif()
if(SVX_BUILD_RENDER)
  add_subdirectory(accuracy)  # the accuracy study: metrics library + svx-accuracy (needs render/)
endif()
add_subdirectory(app)

if(SVX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SVX_BUILD_PYTHON AND TARGET svx_render)
  add_subdirectory(python)  # the Python module (after tests are enabled: it adds its pytest)
endif()
if(SVX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
