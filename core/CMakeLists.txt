# The primitive, keys and geometry shared by the build and the renderer, the error types, and
# durable files (written under a temporary name, fsynced, renamed). Headers marked
# SVX_HOST_DEVICE compile under nvcc too (render/ and tests/cuda/ check that).
add_library(svx_core STATIC
  cube_partitions.cpp durable_file.cpp enum_names.cpp error.cpp exit_codes.cpp node_key.cpp plane_codec.cpp
  split_construction.cpp split_names.cpp two_means.cpp voxel_type.cpp)
target_include_directories(svx_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(svx_core PUBLIC fmt::fmt TBB::tbb PRIVATE svx_warnings)

# Typed TOML values with FILE:LINE:COLUMN errors, for every configuration file svx reads.
add_library(svx_toml STATIC toml_fields.cpp)
target_link_libraries(svx_toml PUBLIC svx_core tomlplusplus::tomlplusplus PRIVATE svx_warnings)
