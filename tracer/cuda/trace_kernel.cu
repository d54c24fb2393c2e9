// The trace kernel: one thread per ray, each running the shared core (tracer/core/trace.h) with
// its stack in local memory. No shared memory, no synchronization, no packets: the core decides
// everything; this file only gets each thread its ray and stores its hit.
#include "tracer/cuda/trace_kernel.h"

#include <type_traits>

#include "tracer/core/trace.h"
#include "tracer/cuda/cuda_check.h"

namespace kdt::tracer::cuda {
namespace {

// Ray sources: where thread i's ray comes from.
struct RayArray {
  const Ray* __restrict__ rays;
  // Two 16-byte loads through the read-only path (records are 32 bytes, buffers 256-aligned).
  __device__ __forceinline__ Ray operator()(uint32_t i) const {
    const float4* p = reinterpret_cast<const float4*>(rays + i);
    const float4 a = __ldg(p), b = __ldg(p + 1);
    return Ray{{a.x, a.y, a.z}, a.w, {b.x, b.y, b.z}, b.w};
  }
};

struct CameraRays {
  PinholeCamera cam;
  uint32_t first_pixel;
  __device__ __forceinline__ Ray operator()(uint32_t i) const {
    const uint32_t pixel = first_pixel + i;
    const float x = float(pixel % cam.width) + 0.5f, y = float(pixel / cam.width) + 0.5f;
    Ray r;
    float len2 = 0.0f;
    for (int a = 0; a < 3; ++a) {  // unrolled: constant indices, the arrays stay in registers
      r.o[a] = cam.eye[a];
      r.d[a] = cam.p00[a] + x * cam.du[a] + y * cam.dv[a];
      len2 += r.d[a] * r.d[a];
    }
    const float inv_len = 1.0f / sqrtf(len2);
    for (int a = 0; a < 3; ++a) r.d[a] *= inv_len;
    r.tmin = cam.tmin;
    r.tmax = cam.tmax;
    return r;
  }
};

// 128 threads a block, at least 8 blocks an SM: caps registers at 64 so that 1024 threads (half
// the SM's maximum) stay resident to hide the latency of the dependent node/triangle loads.
template <Query Q, int kStack, bool kMarked, class Source>
__global__ void __launch_bounds__(kTraceBlock, 8)
    trace_kernel(const TreeRef tree, const Source source, Hit* __restrict__ hits, uint32_t count) {
  const uint32_t i = blockIdx.x * uint32_t(kTraceBlock) + threadIdx.x;
  if (i >= count) return;
  const Hit h = trace_ray<Q, kStack, kMarked>(tree, source(i));
  reinterpret_cast<float4*>(hits)[i] = make_float4(h.t, __uint_as_float(h.prim), h.u, h.v);
}

template <class Source>
void launch(const TreeRef& tree, const Source& source, Hit* hits, uint32_t count, Query query,
            cudaStream_t stream) {
  if (count == 0) return;
  const unsigned blocks = (count + unsigned(kTraceBlock) - 1) / unsigned(kTraceBlock);
  auto run = [&](auto marked) {
    constexpr bool kMarked = decltype(marked)::value;
    with_stack_size(tree.max_depth, [&](auto stack) {
      constexpr int kStack = decltype(stack)::value;
      if (query == Query::kAny)
        trace_kernel<Query::kAny, kStack, kMarked, Source><<<blocks, kTraceBlock, 0, stream>>>(tree, source, hits, count);
      else
        trace_kernel<Query::kClosest, kStack, kMarked, Source><<<blocks, kTraceBlock, 0, stream>>>(tree, source, hits, count);
    });
  };
  if (tree.marked_children)
    run(std::true_type{});
  else
    run(std::false_type{});
  KDT_CUDA_CHECK(cudaGetLastError());
}

}  // namespace

void launch_trace_rays(const TreeRef& tree, const Ray* rays, Hit* hits, uint32_t count, Query query,
                       cudaStream_t stream) {
  launch(tree, RayArray{rays}, hits, count, query, stream);
}

void launch_trace_camera(const TreeRef& tree, const PinholeCamera& camera, uint32_t first_pixel,
                         Hit* hits, uint32_t count, Query query, cudaStream_t stream) {
  launch(tree, CameraRays{camera, first_pixel}, hits, count, query, stream);
}

}  // namespace kdt::tracer::cuda
