# Google Benchmark micro-benchmarks; end-to-end scripts live beside them (bench/*.sh).
add_executable(svx_primitive_bench split_construction_bench.cpp)
target_link_libraries(svx_primitive_bench PRIVATE svx_core benchmark::benchmark svx_warnings)

# Single-process fixture builder for GPU benchmark machines without an MPI runtime.
add_executable(svx_fixture_build fixture_build.cpp)
target_link_libraries(svx_fixture_build PRIVATE svx_merge svx_io svx_db CLI11::CLI11 TBB::tbb svx_warnings)

# Box reads through the TIFF-stack and Zarr readers against raw (docs/INPUTS.md).
add_executable(svx_reader_bench reader_bench.cpp)
target_link_libraries(svx_reader_bench PRIVATE svx_io TIFF::TIFF PkgConfig::BLOSC PkgConfig::LIBDEFLATE
  TBB::tbb CLI11::CLI11 fmt::fmt svx_warnings)

# Any readable volume as a chunked HDF5 dataset (the HDF5 input of docs/SCALING.md's bytes read).
add_executable(svx_hdf5_write hdf5_write.cpp)
target_link_libraries(svx_hdf5_write PRIVATE svx_pipeline svx_io svx_hdf5 CLI11::CLI11 svx_warnings)

# Per-block reconstruction error of the old and new intensity construction (docs/ACCURACY.md).
add_executable(svx_block_errors block_error_study.cpp)
target_link_libraries(svx_block_errors PRIVATE svx_io svx_core CLI11::CLI11 svx_warnings)
