# The merge stage: the levels that span several slabs, the assembly of every unit into the one
# database, its metadata (build parameters, histogram, default transfer function), and the
# whole build in one call (octree_builder.h).
add_library(svx_merge STATIC
  build_driver.cpp database_assembly.cpp database_metadata.cpp octree_builder.cpp)
target_link_libraries(svx_merge PUBLIC svx_pipeline nlohmann_json::nlohmann_json PRIVATE svx_warnings)
