# Builds split-voxel bricks: leaves from the input volume, inner levels from their children.
file(GLOB SVX_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(svx_pipeline STATIC ${SVX_PIPELINE_SOURCES})
target_link_libraries(svx_pipeline PUBLIC svx_partition svx_io TBB::tbb
  PRIVATE svx_warnings spdlog::spdlog tomlplusplus::tomlplusplus)
