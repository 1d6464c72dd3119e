# The split-voxel primitive's host/device code compiled by nvcc (CI has nvcc, no GPU). The test
# decodes planes and samples split voxels on the device and compares with the host; without a
# GPU it reports itself skipped.
add_executable(svx_cuda_tests split_voxel_device_test.cu)
target_link_libraries(svx_cuda_tests PRIVATE svx_core GTest::gtest_main CUDA::cudart)
set_target_properties(svx_cuda_tests PROPERTIES CUDA_STANDARD 17 CUDA_SEPARABLE_COMPILATION OFF)
target_compile_options(svx_cuda_tests PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr>)
gtest_discover_tests(svx_cuda_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cuda)
