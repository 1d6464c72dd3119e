#pragma once
// One annotation for code that runs on the host and on the GPU (pbrt's PBRT_CPU_GPU):
// under nvcc it expands to __host__ __device__, everywhere else to nothing. Headers using it are
// also compiled as C++17 by nvcc (CMake 3.25 has no CUDA20 dialect), so they keep to C++17.

#if defined(__CUDACC__)
#define SVX_HOST_DEVICE __host__ __device__
#define SVX_INLINE __host__ __device__ __forceinline__
#else
#define SVX_HOST_DEVICE
// Forced on the host as under nvcc: the per-ray functions are small and called per cell or per
// sample, and GCC's size heuristics stopped inlining them into the march once it grew (perf:
// decode_plane, composite and normalize as calls, a quarter of a split frame).
#define SVX_INLINE inline __attribute__((always_inline))
#endif
