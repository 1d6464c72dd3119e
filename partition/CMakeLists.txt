# Deterministic build plans as pure functions: brick grid, levels, slabs. No MPI, no I/O.
add_library(svx_partition STATIC build_plan.cpp octree_layout.cpp)
target_link_libraries(svx_partition PUBLIC svx_core PRIVATE svx_warnings)
