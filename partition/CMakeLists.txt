# Deterministic build plans as pure functions: brick grid, levels, slabs. No MPI, no I/O.
file(GLOB SVX_PARTITION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(svx_partition STATIC ${SVX_PARTITION_SOURCES})
target_link_libraries(svx_partition PUBLIC svx_core PRIVATE svx_warnings)
