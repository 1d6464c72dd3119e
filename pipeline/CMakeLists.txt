# Builds split-voxel bricks in work units: leaves from the input volume, inner levels from their
# children, checkpointed in a work directory. mpi_transport.cpp is svx-build's MPI glue, kept in
# its own library so nothing else links MPI.
add_library(svx_pipeline STATIC
  box_cache_reader.cpp brick_samples.cpp brick_summary.cpp build_config.cpp build_input.cpp
  build_job.cpp build_lock.cpp build_setup.cpp child_level.cpp cpu_set.cpp level_builds.cpp
  loopback_transport.cpp output_guard.cpp unit_builder.cpp unit_file.cpp unit_queue.cpp
  work_directory.cpp)
target_link_libraries(svx_pipeline PUBLIC svx_partition svx_io svx_db svx_synth TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE svx_warnings svx_toml)

add_library(svx_pipeline_mpi STATIC mpi_transport.cpp)
target_link_libraries(svx_pipeline_mpi PUBLIC svx_pipeline MPI::MPI_C PRIVATE svx_warnings)
# The C API from C++: keep the deprecated MPI C++ bindings out.
target_compile_definitions(svx_pipeline_mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
