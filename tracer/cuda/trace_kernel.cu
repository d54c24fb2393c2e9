// The trace kernel: one thread per ray, each running the shared core (tracer/core/trace.h) with
// its stack in local memory. No shared memory, no synchronization, no packets: the core decides
// everything; this file only gets each thread its ray and stores its hit.
#include "tracer/cuda/trace_kernel.h"

#include <stdexcept>
#include <type_traits>

#include "tracer/core/trace.h"
#include "tracer/cuda/cuda_check.h"
#include "tracer/variant_dispatch.h"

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
// KDT_ROBUST_MIN_BLOCKS sets the robust first pass's cap (6: 80 registers), for the A/B of
// bench/gpu-kernel-ab.
// Trav, Intersector: the variant (spec/VARIANTS.md; the default's are trace_ray's).
#ifndef KDT_ROBUST_MIN_BLOCKS
#define KDT_ROBUST_MIN_BLOCKS 8
#endif

// The robust mode in two passes (robust.h's FilterOnlyIntersector): every ray first with the
// float filter's decisions alone, its hit stored, or the mark below where the ray needed an exact
// decision; then the marked rays again, with the exact decisions (retrace_kernel). Few rays need
// one, so the kernel that every ray runs holds no exact code, and the exact path's long,
// divergent steps cost only the second pass's few warps.
constexpr uint32_t kRetraceMark = 0xFFFFFFFEu;  // the prim of a marked hit, whose t is a NaN (no hit's)

__device__ __forceinline__ void store_hit(Hit* hits, uint32_t i, const Hit& h) {
  reinterpret_cast<float4*>(hits)[i] = make_float4(h.t, __uint_as_float(h.prim), h.u, h.v);
}

template <Query Q, int kStack, bool kMarked, bool kRobust, class Source, class Trav = StackTraversal,
          class Intersector = PluckerIntersector>
__global__ void __launch_bounds__(kTraceBlock, kRobust ? KDT_ROBUST_MIN_BLOCKS : 8)
    trace_kernel(const TreeRef tree, const Source source, Hit* __restrict__ hits, uint32_t count) {
  const uint32_t i = blockIdx.x * uint32_t(kTraceBlock) + threadIdx.x;
  if (i >= count) return;
  const Ray ray = source(i);
  if constexpr (kRobust) {
    bool gave_up = false;
    const Hit h = trace_ray_robust<Q, kStack, kMarked, FilterOnlyIntersector>(tree, ray, &gave_up);
    store_hit(hits, i, gave_up ? Hit{__uint_as_float(0x7FC00000u), kRetraceMark, 0.0f, 0.0f} : h);
  } else {
    NoCounters none;
    store_hit(hits, i, trace_ray_with<Q, kStack, kMarked, Trav, Intersector>(tree, ray, none));
  }
}

// The robust mode's second pass: the rays the first one marked, with the exact decisions.
template <Query Q, int kStack, bool kMarked, class Source>
__global__ void __launch_bounds__(kTraceBlock, 4)
    retrace_kernel(const TreeRef tree, const Source source, Hit* __restrict__ hits, uint32_t count) {
  const uint32_t i = blockIdx.x * uint32_t(kTraceBlock) + threadIdx.x;
  if (i >= count) return;
  const float4 first = reinterpret_cast<const float4*>(hits)[i];
  if (!(first.x != first.x && __float_as_uint(first.y) == kRetraceMark)) return;
  store_hit(hits, i, trace_ray_robust<Q, kStack, kMarked>(tree, source(i)));
}

// All hits (or their count, KEEP = 0): one thread per ray, the kept candidates in local memory.
template <int kStack, bool kMarked, bool kRobust>
__global__ void __launch_bounds__(kTraceBlock, 4)
    trace_all_kernel(const TreeRef tree, const RayArray source, Hit* __restrict__ hits, uint32_t* __restrict__ counts,
                     uint32_t* __restrict__ flags, uint32_t count, int keep) {
  const uint32_t i = blockIdx.x * uint32_t(kTraceBlock) + threadIdx.x;
  if (i >= count) return;
  Candidate scratch[kMaxKeptOnDevice];
  uint32_t f = 0;
  counts[i] = trace_ray_all<kStack, kMarked, kRobust>(tree, source(i), hits + size_t(i) * size_t(keep), scratch, keep, f);
  flags[i] = f;
}

// Calls F(marked, stack size, robust) as compile-time values for TREE and ROBUST (kWithRobust:
// whether robust instantiations exist at all; the camera's kernels have none). The robust and
// all-hits kernels come in two stack sizes only (64 covers kdbuild's default depths), to keep the
// build's time in check.
template <bool kWithRobust = true, class F>
void with_kernel_params(const TreeRef& tree, bool robust, F&& f) {
  auto with_marked = [&](auto marked) {
    if constexpr (kWithRobust) {
      if (robust) {
        if (tree.max_depth <= 64) return f(marked, StackSize<64>{}, std::true_type{});
        return f(marked, StackSize<256>{}, std::true_type{});
      }
    }
    with_stack_size(tree.max_depth, [&](auto stack) { f(marked, stack, std::false_type{}); });
  };
  if (tree.marked_children)
    with_marked(std::true_type{});
  else
    with_marked(std::false_type{});
}

template <class Source>
void launch(const TreeRef& tree, const Source& source, Hit* hits, uint32_t count, Query query, bool robust,
            cudaStream_t stream) {
  if (count == 0) return;
  const unsigned blocks = (count + unsigned(kTraceBlock) - 1) / unsigned(kTraceBlock);
  with_kernel_params<!std::is_same_v<Source, CameraRays>>(tree, robust, [&](auto marked, auto stack, auto exact) {
    constexpr bool kMarked = decltype(marked)::value, kRobust = decltype(exact)::value;
    constexpr int kStack = decltype(stack)::value;
    auto run = [&](auto q) {
      constexpr Query kQuery = decltype(q)::value;
      trace_kernel<kQuery, kStack, kMarked, kRobust, Source><<<blocks, kTraceBlock, 0, stream>>>(tree, source, hits, count);
      if constexpr (kRobust)
        retrace_kernel<kQuery, kStack, kMarked, Source><<<blocks, kTraceBlock, 0, stream>>>(tree, source, hits, count);
    };
    if (query == Query::kAny)
      run(std::integral_constant<Query, Query::kAny>{});
    else
      run(std::integral_constant<Query, Query::kClosest>{});
  });
  KDT_CUDA_CHECK(cudaGetLastError());
}

// A variant other than the default (fast mode, rays from memory): its kernels come in two stack
// sizes only (the stack is the restarting walks' fallback), as the robust ones.
void launch_variant(const TreeRef& tree, const RayArray& source, Hit* hits, uint32_t count, Query query,
                    const Variant& variant, cudaStream_t stream) {
  if (count == 0) return;
  const unsigned blocks = (count + unsigned(kTraceBlock) - 1) / unsigned(kTraceBlock);
  with_variant(variant, [&](auto trav, auto isect) {
    using Trav = decltype(trav);
    using Intersector = typename decltype(isect)::type;
    auto run = [&](auto marked, auto stack) {
      constexpr bool kMarked = decltype(marked)::value;
      constexpr int kStack = decltype(stack)::value;
      if (query == Query::kAny)
        trace_kernel<Query::kAny, kStack, kMarked, false, RayArray, Trav, Intersector>
            <<<blocks, kTraceBlock, 0, stream>>>(tree, source, hits, count);
      else
        trace_kernel<Query::kClosest, kStack, kMarked, false, RayArray, Trav, Intersector>
            <<<blocks, kTraceBlock, 0, stream>>>(tree, source, hits, count);
    };
    auto with_marked = [&](auto marked) {
      if (tree.max_depth <= 64)
        run(marked, StackSize<64>{});
      else
        run(marked, StackSize<256>{});
    };
    if (tree.marked_children)
      with_marked(std::true_type{});
    else
      with_marked(std::false_type{});
  });
  KDT_CUDA_CHECK(cudaGetLastError());
}

}  // namespace

void launch_trace_rays(const TreeRef& tree, const Ray* rays, Hit* hits, uint32_t count, Query query, bool robust,
                       cudaStream_t stream, const Variant& variant) {
  if (!variant.is_default()) {
    if (robust) throw std::invalid_argument("robust tracing uses the default traversal and ray/triangle test");
    launch_variant(tree, RayArray{rays}, hits, count, query, variant, stream);
    return;
  }
  launch(tree, RayArray{rays}, hits, count, query, robust, stream);
}

void launch_trace_camera(const TreeRef& tree, const PinholeCamera& camera, uint32_t first_pixel,
                         Hit* hits, uint32_t count, Query query, cudaStream_t stream) {
  launch(tree, CameraRays{camera, first_pixel}, hits, count, query, false, stream);
}

void launch_trace_all(const TreeRef& tree, const Ray* rays, Hit* hits, uint32_t* counts, uint32_t* flags,
                      uint32_t count, int keep, bool robust, cudaStream_t stream) {
  if (count == 0) return;
  const unsigned blocks = (count + unsigned(kTraceBlock) - 1) / unsigned(kTraceBlock);
  auto run = [&](auto marked, auto stack, auto exact) {
    trace_all_kernel<decltype(stack)::value, decltype(marked)::value, decltype(exact)::value>
        <<<blocks, kTraceBlock, 0, stream>>>(tree, RayArray{rays}, hits, counts, flags, count, keep);
  };
  auto with_marked = [&](auto marked) {
    const bool small = tree.max_depth <= 64;
    if (robust)
      small ? run(marked, StackSize<64>{}, std::true_type{}) : run(marked, StackSize<256>{}, std::true_type{});
    else
      small ? run(marked, StackSize<64>{}, std::false_type{}) : run(marked, StackSize<256>{}, std::false_type{});
  };
  if (tree.marked_children)
    with_marked(std::true_type{});
  else
    with_marked(std::false_type{});
  KDT_CUDA_CHECK(cudaGetLastError());
}

}  // namespace kdt::tracer::cuda
