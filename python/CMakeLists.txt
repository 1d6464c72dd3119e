# The Python module `svx` (pybind11): build/python/svx.cpython-*.so, imported with
# PYTHONPATH=<build>/python (docs/PYTHON.md). Its pytest suite runs under CTest (label python).
# The interpreter is chosen once in cmake/SvxDependencies.cmake.
find_package(Python3 COMPONENTS Interpreter Development QUIET)
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE FILEPATH "Python for pybind11")
svx_require(Python3_FOUND "Python 3 (interpreter and headers)" "python3-dev")
find_package(pybind11 CONFIG QUIET)
svx_require(pybind11_FOUND "pybind11" "pybind11-dev")

# The libraries go into a shared object: compile them position-independent (every one it links:
# GCC's default PIE hid svx_toml and svx_synth missing here; clang, the fuzz build, did not).
set_target_properties(svx_core svx_toml svx_io svx_db svx_partition svx_pipeline svx_merge
                      svx_render svx_synth PROPERTIES POSITION_INDEPENDENT_CODE ON)

pybind11_add_module(svx_python MODULE NO_EXTRAS level_sampler.cpp svx_module.cpp)
# DICOM and HDF5 inputs are read by svx-read-worker (io/isolated_reader.h): built with the module.
add_dependencies(svx_python svx-read-worker)
set_target_properties(svx_python PROPERTIES OUTPUT_NAME svx
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(svx_python PRIVATE svx_render svx_merge svx_pipeline svx_io svx_db svx_core
                      TBB::tbb fmt::fmt nlohmann_json::nlohmann_json svx_warnings)

if(SVX_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 300
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SVX_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
  # `pip install .` (pyproject.toml, setup.py) into a fresh folder, reusing this build directory.
  add_test(NAME python.pip_install
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/pip_install_check.py)
  set_tests_properties(python.pip_install PROPERTIES LABELS python TIMEOUT 300
                       ENVIRONMENT "SVX_SOURCE_DIR=${PROJECT_SOURCE_DIR};SVX_BUILD_DIR=${PROJECT_BINARY_DIR}")
endif()
