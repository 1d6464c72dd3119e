# Google Benchmark micro-benchmarks; end-to-end scripts live beside them (bench/*.sh).
add_executable(svx_primitive_bench split_construction_bench.cpp)
target_link_libraries(svx_primitive_bench PRIVATE svx_core benchmark::benchmark svx_warnings)
