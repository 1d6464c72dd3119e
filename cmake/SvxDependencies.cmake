# Finds every package svx is built on and stops with a message naming the one that is missing,
# together with the Debian package that provides it (scripts/install-deps.sh installs them all).

function(svx_require found name debian_package)
  if(NOT ${found})
    message(FATAL_ERROR
      "svx: required dependency '${name}' was not found. "
      "On Debian 12 install it with: apt-get install ${debian_package} "
      "(or run scripts/install-deps.sh, which installs every dependency).")
  endif()
endfunction()

find_package(Threads REQUIRED)

find_package(MPI COMPONENTS C QUIET)
svx_require(MPI_C_FOUND "Open MPI" "libopenmpi-dev openmpi-bin")

find_package(HDF5 COMPONENTS C QUIET)
svx_require(HDF5_FOUND "HDF5" "libhdf5-dev")
add_library(svx_hdf5 INTERFACE)
target_include_directories(svx_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(svx_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
target_compile_definitions(svx_hdf5 INTERFACE ${HDF5_DEFINITIONS})

find_package(LZO QUIET)
svx_require(LZO_FOUND "LZO" "liblzo2-dev")

find_package(BerkeleyDB QUIET)
svx_require(BerkeleyDB_FOUND "Berkeley DB (C++ API)" "libdb++-dev")

find_package(TBB CONFIG QUIET)
svx_require(TBB_FOUND "oneTBB" "libtbb-dev")

find_package(ZLIB QUIET)
svx_require(ZLIB_FOUND "zlib" "zlib1g-dev")

find_package(TIFF QUIET)
svx_require(TIFF_FOUND "libtiff" "libtiff-dev")

find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(BLOSC QUIET IMPORTED_TARGET blosc)
  # libtiff's own Deflate codec; bench/reader_bench.cpp times it alone on the same strips.
  pkg_check_modules(LIBDEFLATE QUIET IMPORTED_TARGET libdeflate)
endif()
svx_require(BLOSC_FOUND "c-blosc" "libblosc-dev")
svx_require(LIBDEFLATE_FOUND "libdeflate" "libdeflate-dev")

# GDCM's own CMake package also imports its command-line tools (warnings when libgdcm-tools is
# absent): find the libraries directly.
find_path(GDCM_INCLUDE_DIR gdcmImageReader.h PATH_SUFFIXES gdcm-3.0)
find_library(GDCM_MSFF_LIBRARY gdcmMSFF)
find_library(GDCM_DSED_LIBRARY gdcmDSED)
find_library(GDCM_COMMON_LIBRARY gdcmCommon)
find_library(GDCM_DICT_LIBRARY gdcmDICT)
set(GDCM_FOUND OFF)
if(GDCM_INCLUDE_DIR AND GDCM_MSFF_LIBRARY AND GDCM_DSED_LIBRARY AND GDCM_COMMON_LIBRARY
   AND GDCM_DICT_LIBRARY)
  set(GDCM_FOUND ON)
endif()
svx_require(GDCM_FOUND "GDCM" "libgdcm-dev")
add_library(svx_gdcm INTERFACE)
target_include_directories(svx_gdcm SYSTEM INTERFACE ${GDCM_INCLUDE_DIR})
target_link_libraries(svx_gdcm INTERFACE ${GDCM_MSFF_LIBRARY} ${GDCM_DICT_LIBRARY}
                      ${GDCM_DSED_LIBRARY} ${GDCM_COMMON_LIBRARY})

find_package(PNG QUIET)
svx_require(PNG_FOUND "libpng" "libpng-dev")

find_package(fmt CONFIG QUIET)
svx_require(fmt_FOUND "fmt" "libfmt-dev")

find_package(CLI11 CONFIG QUIET)
svx_require(CLI11_FOUND "CLI11" "libcli11-dev")

find_package(nlohmann_json CONFIG QUIET)
svx_require(nlohmann_json_FOUND "nlohmann-json" "nlohmann-json3-dev")

find_package(tomlplusplus CONFIG QUIET)
svx_require(tomlplusplus_FOUND "toml++" "libtomlplusplus-dev")

if(SVX_BUILD_TESTS)
  # No test uses GoogleMock: libgtest-dev's GTestConfig.cmake includes libgmock-dev's targets
  # only when they are installed (OPTIONAL), so libgmock-dev is not needed.
  find_package(GTest CONFIG QUIET)
  svx_require(GTest_FOUND "GoogleTest" "libgtest-dev")
endif()
if(SVX_BUILD_BENCH)
  find_package(benchmark CONFIG QUIET)
  svx_require(benchmark_FOUND "Google Benchmark" "libbenchmark-dev")
endif()

set(SVX_HAVE_CUDA OFF)
if(SVX_WITH_CUDA)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    # H100/H200 (sm_90) unless the user asks for others.
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90)
    endif()
    enable_language(CUDA)
    # CMake 3.25 knows no CUDA20 dialect for nvcc: device translation units are C++17, and so
    # are the host/device headers of core/ (core/host_device.h).
    set(CMAKE_CUDA_STANDARD 17)
    set(CMAKE_CUDA_STANDARD_REQUIRED ON)
    find_package(CUDAToolkit REQUIRED)
    set(SVX_HAVE_CUDA ON)
    message(STATUS "svx: CUDA device code enabled (${CMAKE_CUDA_COMPILER}, sm_${CMAKE_CUDA_ARCHITECTURES})")
  else()
    message(STATUS "svx: nvcc not found, CUDA device code disabled")
  endif()
endif()

# One Python for the module (python/), its tests and the include check: Debian's interpreter,
# which has python3-numpy / -pytest / -matplotlib, unless one is named (a pyenv or virtualenv
# python3 earlier on PATH would lack them).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter QUIET)
