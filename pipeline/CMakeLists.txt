# Builds split-voxel bricks in work units: leaves from the input volume, inner levels from their
# children, checkpointed in a work directory. mpi_*.cpp is svx-build's MPI glue, kept in its own
# library so nothing else links MPI.
file(GLOB SVX_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER SVX_PIPELINE_SOURCES EXCLUDE REGEX "/mpi_[^/]*\\.cpp$")
add_library(svx_pipeline STATIC ${SVX_PIPELINE_SOURCES})
target_link_libraries(svx_pipeline PUBLIC svx_partition svx_io svx_db svx_synth TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE svx_warnings tomlplusplus::tomlplusplus)

add_library(svx_pipeline_mpi STATIC mpi_transport.cpp)
target_link_libraries(svx_pipeline_mpi PUBLIC svx_pipeline MPI::MPI_C PRIVATE svx_warnings)
# The C API from C++: keep the deprecated MPI C++ bindings out.
target_compile_definitions(svx_pipeline_mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
