# The viewer's tests, label `viewer`: the pure parts (camera, script, transfer-function edits)
# without a window, and the real window under Xvfb. The window test's CTest command calls
# xvfb-run itself, so CI needs nothing but the packages of scripts/install-deps.sh.
add_executable(svx_viewer_tests
  camera_controller_test.cpp interaction_script_test.cpp transfer_edit_test.cpp)
target_link_libraries(svx_viewer_tests PRIVATE svx_viewer_model GTest::gtest_main svx_warnings)
gtest_discover_tests(svx_viewer_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS viewer)

# Builds a small label database with the real programs, renders references with svx-render,
# replays a script in svx-view and checks its screenshots, stats and frame log.
add_executable(svx_viewer_window_tests window_test.cpp)
target_link_libraries(svx_viewer_window_tests PRIVATE
  svx_render PNG::PNG nlohmann_json::nlohmann_json GTest::gtest_main svx_warnings)
target_compile_definitions(svx_viewer_window_tests PRIVATE SVX_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(svx_viewer_window_tests svx svx-build svx-render svx-view)

find_program(SVX_XVFB_RUN xvfb-run)
if(SVX_XVFB_RUN)
  # 24-bit screen: xvfb-run's default (8-bit) offers no visual for an OpenGL 3.3 context.
  add_test(NAME viewer.window
           COMMAND ${SVX_XVFB_RUN} -a -s "-screen 0 1024x768x24" $<TARGET_FILE:svx_viewer_window_tests>)
  set_tests_properties(viewer.window PROPERTIES LABELS viewer TIMEOUT 120)
else()
  message(STATUS "svx: xvfb-run not found: viewer.window will report itself skipped (apt-get install xvfb xauth)")
  add_test(NAME viewer.window
           COMMAND ${CMAKE_COMMAND} -E echo "viewer.window skipped: xvfb-run was not found at configure time (apt-get install xvfb xauth)")
  set_tests_properties(viewer.window PROPERTIES LABELS viewer SKIP_REGULAR_EXPRESSION "skipped")
endif()

# svx-view --headless (tests/viewer/headless_test.cpp): an EGL context with no display — Mesa's
# software EGL device here (libegl-mesa0), the CUDA device on a GPU host — and the same loop
# driven by a script; screenshots against svx-render, the frame log, the UI in the frame.
add_executable(svx_viewer_headless_tests headless_test.cpp)
target_link_libraries(svx_viewer_headless_tests PRIVATE
  PNG::PNG nlohmann_json::nlohmann_json GTest::gtest_main svx_warnings)
target_include_directories(svx_viewer_headless_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(svx_viewer_headless_tests PRIVATE SVX_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(svx_viewer_headless_tests svx svx-build svx-render svx-view)
add_test(NAME viewer.headless COMMAND svx_viewer_headless_tests)
set_tests_properties(viewer.headless PROPERTIES LABELS viewer TIMEOUT 120)
