# Assembles what goes into the database besides the bricks: metadata (build parameters, value
# histogram, default transfer function).
file(GLOB SVX_MERGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(svx_merge STATIC ${SVX_MERGE_SOURCES})
target_link_libraries(svx_merge PUBLIC svx_pipeline nlohmann_json::nlohmann_json PRIVATE svx_warnings)
