// The launches of the trace kernel, callable from gpu_tracer.cu (CUDA code only: it names streams).
#pragma once

#include <cuda_runtime.h>

#include <cstdint>

#include "tracer/core/ray.h"
#include "tracer/core/tree_ref.h"
#include "tracer/cuda/gpu_tracer.h"

namespace kdt::tracer::cuda {

inline constexpr int kTraceBlock = 128;  // threads per block (see trace_kernel.cu)

// hits[i] = trace of rays[i], i < count, on STREAM. TREE points to device memory.
void launch_trace_rays(const TreeRef& tree, const Ray* rays, Hit* hits, uint32_t count, Query query,
                       cudaStream_t stream);

// hits[i] = trace of the camera ray of pixel first_pixel + i, i < count.
void launch_trace_camera(const TreeRef& tree, const PinholeCamera& camera, uint32_t first_pixel,
                         Hit* hits, uint32_t count, Query query, cudaStream_t stream);

}  // namespace kdt::tracer::cuda
