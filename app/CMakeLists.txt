# Command-line programs, one source file per subcommand.
add_executable(svx main.cpp synth_command.cpp info_command.cpp diff_command.cpp)
target_link_libraries(svx PRIVATE svx_pipeline svx_partition svx_io svx_db svx_synth CLI11::CLI11 svx_warnings)

add_executable(svx-build build_main.cpp progress_bar.cpp)
target_link_libraries(svx-build PRIVATE svx_merge svx_pipeline_mpi svx_io svx_db CLI11::CLI11 svx_warnings)

# The headless renderer (render/): scene file or camera path → PNG, float image, stats JSON.
# No MPI: it links the renderer and the database reader only.
if(TARGET svx_render)
  add_executable(svx-render render_main.cpp)
  target_link_libraries(svx-render PRIVATE svx_render svx_render_flags CLI11::CLI11 fmt::fmt svx_warnings)
endif()

# The interactive viewer (viewer/, docs/VIEWER.md): window, live transfer-function editor,
# camera modes, scripted interactions.
if(TARGET svx_viewer)
  add_executable(svx-view view_main.cpp)
  target_link_libraries(svx-view PRIVATE svx_viewer svx_render_flags CLI11::CLI11 svx_warnings)
endif()

# The process DICOM series and HDF5 datasets are read in (io/isolated_reader.h): GDCM aborts and
# libhdf5 overruns a buffer on some damaged files, and that must end the read, not svx.
add_executable(svx-read-worker read_worker_main.cpp)
target_link_libraries(svx-read-worker PRIVATE svx_io svx_warnings)
# Found beside the running program, else at this build's path (tests, the Python module).
target_compile_definitions(svx_io PRIVATE SVX_READ_WORKER_BUILT="$<TARGET_FILE:svx-read-worker>")
