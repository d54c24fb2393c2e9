// KDT_HD: marks the core's functions for both processors (pbrt-v4's PBRT_CPU_GPU): host and device
// under nvcc, plain inline functions for the host compiler.
#pragma once

#if defined(__CUDACC__)
#define KDT_HD __host__ __device__ __forceinline__
#else
#define KDT_HD inline
#endif
