// Checking every CUDA call: a failure becomes a GpuError naming the call, the place and the error.
#pragma once

#include <cuda_runtime.h>

#include <string>

#include "tracer/cuda/gpu_error.h"

namespace kdt::tracer::cuda {

[[noreturn]] inline void throw_cuda_error(cudaError_t error, const char* call, const char* file,
                                          int line) {
  throw GpuError(std::string("CUDA error in ") + call + " (" + file + ":" + std::to_string(line) +
                 "): " + cudaGetErrorName(error) + ": " + cudaGetErrorString(error));
}

}  // namespace kdt::tracer::cuda

#define KDT_CUDA_CHECK(call)                                                        \
  do {                                                                              \
    const cudaError_t kdt_cuda_status_ = (call);                                    \
    if (kdt_cuda_status_ != cudaSuccess)                                            \
      ::kdt::tracer::cuda::throw_cuda_error(kdt_cuda_status_, #call, __FILE__, __LINE__); \
  } while (0)
