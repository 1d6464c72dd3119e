# The primitive, keys and geometry shared by the build and the renderer. Headers marked
# SVX_HOST_DEVICE compile under nvcc too (render/ and tests/cuda/ check that).
file(GLOB SVX_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(svx_core STATIC ${SVX_CORE_SOURCES})
target_include_directories(svx_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(svx_core PUBLIC fmt::fmt TBB::tbb PRIVATE svx_warnings)
