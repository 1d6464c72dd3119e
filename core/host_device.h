#pragma once
// One annotation for code that runs on the host and on the GPU (pbrt's PBRT_CPU_GPU):
// under nvcc it expands to __host__ __device__, everywhere else to nothing.

#if defined(__CUDACC__)
#define SVX_HOST_DEVICE __host__ __device__
#define SVX_INLINE __host__ __device__ __forceinline__
#else
#define SVX_HOST_DEVICE
#define SVX_INLINE inline
#endif
