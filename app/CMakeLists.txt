# Command-line programs, one source file per subcommand.
add_executable(svx main.cpp synth_command.cpp info_command.cpp)
target_link_libraries(svx PRIVATE svx_partition svx_io svx_synth CLI11::CLI11 spdlog::spdlog svx_warnings)

add_executable(svx-build build_main.cpp)
target_link_libraries(svx-build PRIVATE svx_merge svx_pipeline svx_io CLI11::CLI11 svx_warnings)
