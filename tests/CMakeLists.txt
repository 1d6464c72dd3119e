# One GoogleTest binary per stage folder; test files mirror the source tree
# (tests/core/plane_codec_test.cpp tests core/plane_codec.*).
include(GoogleTest)

# Real volumes shipped in data/ (see data/README.md for provenance).
set(SVX_TEST_DATA_DIR ${PROJECT_SOURCE_DIR}/data)

function(svx_add_test_suite name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main svx_warnings)
  target_compile_definitions(${name} PRIVATE
    SVX_TEST_DATA_DIR="${SVX_TEST_DATA_DIR}"
    SVX_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
endfunction()

svx_add_test_suite(svx_core_tests core svx_core)
svx_add_test_suite(svx_io_tests io svx_io svx_hdf5 ZLIB::ZLIB)
svx_add_test_suite(svx_partition_tests partition svx_partition)
svx_add_test_suite(svx_pipeline_tests pipeline svx_merge svx_pipeline svx_io)
svx_add_test_suite(svx_synth_tests synth svx_synth)
if(TARGET svx_render)
  svx_add_test_suite(svx_render_tests render svx_render svx_pipeline svx_synth)
endif()
svx_add_test_suite(svx_app_tests app nlohmann_json::nlohmann_json)
# The CLI tests run the programs themselves.
add_dependencies(svx_app_tests svx svx-build)

if(SVX_HAVE_CUDA)
  add_subdirectory(cuda)
endif()
