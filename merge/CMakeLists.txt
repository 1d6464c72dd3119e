# The merge stage: the levels that span several slabs, the assembly of every unit into the one
# database, its metadata (build parameters, histogram, default transfer function), and the
# whole build in one call (octree_builder.h).
file(GLOB SVX_MERGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(svx_merge STATIC ${SVX_MERGE_SOURCES})
target_link_libraries(svx_merge PUBLIC svx_pipeline nlohmann_json::nlohmann_json PRIVATE svx_warnings)
