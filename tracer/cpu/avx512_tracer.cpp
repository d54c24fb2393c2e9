#include "tracer/cpu/avx512_tracer.h"

#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>

#include "tracer/core/trace.h"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define KDT_AVX512_KERNEL 1
#include <immintrin.h>
#endif

namespace kdt::tracer {

#if !defined(KDT_AVX512_KERNEL)

bool avx512_kernel_available() { return false; }
void trace_range_avx512(const TreeRef&, const Ray*, Hit*, size_t, Query, LeafWait) {
  throw std::logic_error("trace_range_avx512: not compiled in (needs GCC on x86-64)");
}

#else

bool avx512_kernel_available() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
}

// Only what follows is compiled for AVX-512. The core's inline functions were all defined above
// this line, so their out-of-line copies (shared with the rest of the program) stay baseline x86-64.
#pragma GCC push_options
#pragma GCC target("avx512f,avx512dq,avx512bw,avx512vl")
// GCC 12's avx512fintrin.h starts some intrinsics from _mm512_undefined_*(), which its own
// -Wuninitialized then reports inside every caller (a false positive of the header).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace {

constexpr int kLanes = 16;

// The state of 16 rays, lane-major where the vector step reads it.
template <class Q, int kStack>
struct Lanes {
  alignas(64) float o[3][kLanes];      // PreparedRay::o
  alignas(64) float inv_d[3][kLanes];  // PreparedRay::inv_d
  alignas(64) float slack[3][kLanes];  // traverse_stack's per-axis split slack
  alignas(64) float t0[kLanes], t1[kLanes];
  alignas(64) int32_t node[kLanes], sp[kLanes];
  alignas(64) int32_t stack_node[kStack][kLanes];
  alignas(64) float stack_t0[kStack][kLanes], stack_t1[kStack][kLanes];
  __mmask16 parallel[3] = {0, 0, 0};
  __mmask16 live = 0;
  alignas(16) unsigned char isect[kLanes][sizeof(PluckerIntersector)];
  alignas(16) unsigned char query[kLanes][sizeof(Q)];
  size_t ray_index[kLanes];
  // With kWaitForLeaves, a lane at a non-empty leaf waits two rounds while the leaf's references,
  // then its triangles, are prefetched (see trace_lanes).
  __mmask16 wait_refs = 0, wait_triangles = 0;
  format::Node waiting_leaf[kLanes];  // the leaf a waiting lane is at

  // The lanes that take a node step or reach a leaf this round: live and not waiting.
  __mmask16 stepping() const { return __mmask16(live & ~(wait_refs | wait_triangles)); }

  PluckerIntersector& isect_of(int k) { return *std::launder(reinterpret_cast<PluckerIntersector*>(isect[k])); }
  Q& query_of(int k) { return *std::launder(reinterpret_cast<Q*>(query[k])); }
};

// Lane K takes ray R: traverse_stack's set-up. False when the ray misses the box (or is invalid):
// its result is then final.
template <class Q, int kStack>
bool start_lane(const TreeRef& tree, Lanes<Q, kStack>& lanes, int k, const Ray& r, size_t index) {
  const PreparedRay p = prepare_ray(r);
  new (lanes.isect[k]) PluckerIntersector(tree, p);
  new (lanes.query[k]) Q(r.tmin, r.tmax);
  lanes.ray_index[k] = index;
  if (!p.valid) return false;
  Interval root;
  if (!clip_to_box(p, r.tmin, r.tmax, tree.bounds_min, tree.bounds_max, root)) return false;
  const auto bit = __mmask16(1u << k);
  for (int a = 0; a < 3; ++a) {
    lanes.slack[a][k] = split_slack(tree, p, a);
    lanes.o[a][k] = p.o[a];
    lanes.inv_d[a][k] = p.inv_d[a];
    lanes.parallel[a] = p.parallel[a] ? __mmask16(lanes.parallel[a] | bit) : __mmask16(lanes.parallel[a] & ~bit);
  }
  lanes.t0[k] = root.t0;
  lanes.t1[k] = root.t1;
  lanes.node[k] = 0;
  lanes.sp[k] = 0;
  return true;
}

// Lane K is at LEAF: traverse_stack's leaf code, then its pop. False when the ray is done.
// Inlined: out of line, its call costs 3-6% on small meshes.
template <class Q, int kStack>
[[gnu::always_inline]] inline bool leaf_lane(const TreeRef& tree, Lanes<Q, kStack>& lanes, int k, format::Node leaf) {
  Q& query = lanes.query_of(k);
  if (test_leaf(tree, leaf, lanes.isect_of(k), query) || query.done_after_leaf(lanes.t1[k])) return false;
  while (lanes.sp[k] > 0) {
    const int s = --lanes.sp[k];
    if (lanes.stack_t0[s][k] <= query.tmax) {
      lanes.node[k] = lanes.stack_node[s][k];
      lanes.t0[k] = lanes.stack_t0[s][k];
      lanes.t1[k] = lanes.stack_t1[s][k];
      return true;
    }
  }
  return false;
}

// One inner-node step for the lanes in INNER: traverse_stack's inner loop body, lane-wise.
template <class Q, int kStack>
void inner_step(Lanes<Q, kStack>& lanes, __mmask16 inner, __m512i node, __m512i lo, __m512i hi, __m512i axis) {
  const __m512i one = _mm512_set1_epi32(1);
  const __mmask16 x = _mm512_cmpeq_epi32_mask(axis, _mm512_setzero_si512());
  const __mmask16 y = _mm512_cmpeq_epi32_mask(axis, one);
  const auto z = __mmask16(~(x | y));
  auto on_axis = [&](const float (&v)[3][kLanes]) {  // select_axis, per lane
    return _mm512_mask_blend_ps(x, _mm512_mask_blend_ps(y, _mm512_load_ps(v[2]), _mm512_load_ps(v[1])),
                                _mm512_load_ps(v[0]));
  };
  const __m512 o = on_axis(lanes.o), inv_d = on_axis(lanes.inv_d), slack = on_axis(lanes.slack);
  const auto parallel = __mmask16(inner & ((x & lanes.parallel[0]) | (y & lanes.parallel[1]) | (z & lanes.parallel[2])));
  const auto crossing = __mmask16(inner & ~parallel);
  const __m512 split = _mm512_castsi512_ps(lo);
  const __m512i below = _mm512_srli_epi32(hi, 2), above = _mm512_add_epi32(below, one);
  const __m512 t0 = _mm512_load_ps(lanes.t0), t1 = _mm512_load_ps(lanes.t1);

  // Crossing lanes: t_split, its slack, near/far by the direction's sign.
  const __m512 t_split = _mm512_mul_ps(_mm512_sub_ps(split, o), inv_d);
  const __m512 delta = _mm512_add_ps(slack, _mm512_mul_ps(_mm512_abs_ps(t_split), _mm512_set1_ps(kSplitSlack)));
  const __m512 split_lo = _mm512_sub_ps(t_split, delta), split_hi = _mm512_add_ps(t_split, delta);
  const __mmask16 positive = _mm512_cmp_ps_mask(inv_d, _mm512_setzero_ps(), _CMP_GT_OQ);
  const __m512i near_child = _mm512_mask_blend_epi32(positive, above, below);
  const __m512i far_child = _mm512_mask_blend_epi32(positive, below, above);
  const __mmask16 near_only = _mm512_cmp_ps_mask(split_lo, t1, _CMP_GT_OQ);
  const auto far_only = __mmask16(_mm512_cmp_ps_mask(split_hi, t0, _CMP_LT_OQ) & ~near_only);
  const auto both = __mmask16(~(near_only | far_only));
  // Parallel lanes: the origin's side of the plane; in the plane, both children.
  const __mmask16 origin_below = _mm512_cmp_ps_mask(o, split, _CMP_LT_OQ);
  const __mmask16 origin_above = _mm512_cmp_ps_mask(o, split, _CMP_GT_OQ);
  const auto in_plane = __mmask16(~(origin_below | origin_above));

  __m512i next = _mm512_mask_blend_epi32(far_only, near_child, far_child);
  next = _mm512_mask_blend_epi32(parallel, next, _mm512_mask_blend_epi32(origin_above, below, above));
  const __m512i sp = _mm512_load_si512(lanes.sp);
  const __mmask16 room = _mm512_cmplt_epi32_mask(sp, _mm512_set1_epi32(kStack));
  const auto push = __mmask16(room & ((crossing & both) | (parallel & in_plane)));
  if (push) {
    const __m512i push_node = _mm512_mask_blend_epi32(parallel, far_child, above);
    const __m512 push_t0 = _mm512_mask_blend_ps(parallel, _mm512_max_ps(t0, split_lo), t0);
    // Scalar stores for the pushing lanes: three 16-lane scatters cost more on Zen.
    alignas(64) int32_t node_v[kLanes], sp_v[kLanes];
    alignas(64) float t0_v[kLanes], t1_v[kLanes];
    _mm512_store_si512(node_v, push_node);
    _mm512_store_si512(sp_v, sp);
    _mm512_store_ps(t0_v, push_t0);
    _mm512_store_ps(t1_v, t1);
    for (unsigned m = push; m != 0; m &= m - 1) {
      const int k = __builtin_ctz(m), s = sp_v[k];
      lanes.stack_node[s][k] = node_v[k];
      lanes.stack_t0[s][k] = t0_v[k];
      lanes.stack_t1[s][k] = t1_v[k];
    }
    _mm512_store_si512(lanes.sp, _mm512_mask_add_epi32(sp, push, sp, one));
  }
  _mm512_store_si512(lanes.node, _mm512_mask_blend_epi32(inner, node, next));
  _mm512_store_ps(lanes.t1, _mm512_mask_blend_ps(__mmask16(crossing & both), t1, _mm512_min_ps(t1, split_hi)));
}

// Three groups of 16 lanes, stepped in turn: each round first issues every group's node gathers,
// so that one group's memory latency overlaps the others' work (a gather waits for the slowest of
// 16 random nodes, which dominates on large meshes). On the dragon's diffuse rays, 2 cores: one
// group 1.8, two 2.2, three 2.6, four 2.5 Mrays/s.
//
// kWaitForLeaves: a lane that reaches a non-empty leaf first prefetches the leaf's references,
// one round later prefetches the triangles they name, and is tested one round after that, while
// the other lanes step on. Worth it only when the leaves' data is far beyond the last-level cache
// (the lane idles two rounds per leaf): on 2 Zen 5 cores, +7-15% on the dragon's diffuse and ao
// rays (90 MB of triangles and references), 4-8% slower on armadillo (35 MB) and smaller meshes.
template <class Q, int kStack, bool kWaitForLeaves>
void trace_lanes(const TreeRef& tree, const Ray* rays, Hit* hits, size_t count) {
  static_assert(sizeof(format::Node) == 2 * sizeof(int32_t));
  constexpr int kGroups = 3;
  auto owned = std::make_unique<Lanes<Q, kStack>[]>(kGroups);
  size_t next_ray = 0;
  auto refill = [&](Lanes<Q, kStack>& lanes, int k) {  // lane K takes the next ray that enters the box
    while (next_ray < count) {
      const size_t i = next_ray++;
      if (start_lane(tree, lanes, k, rays[i], i)) {
        lanes.live = __mmask16(lanes.live | (1u << k));
        return;
      }
      hits[i] = lanes.query_of(k).result(tree);
    }
    lanes.live = __mmask16(lanes.live & ~(1u << k));
  };
  for (int g = 0; g < kGroups; ++g)
    for (int k = 0; k < kLanes; ++k) refill(owned[g], k);

  const auto* nodes64 = reinterpret_cast<const long long*>(tree.nodes);  // a node: split/first_ref, bits
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_add_epi32(even, _mm512_set1_epi32(1));
  const __m512i leaf_flag = _mm512_set1_epi32(int32_t(format::kLeafFlag));
  struct Fetched {
    __m512i node, lo, hi;
  };
  auto fetch = [&](const Lanes<Q, kStack>& lanes) {
    Fetched f;
    f.node = _mm512_load_si512(lanes.node);
    // Whole 8-byte nodes, 8 lanes per gather: half the elements of two 16-lane dword gathers.
    const __mmask16 active = kWaitForLeaves ? lanes.stepping() : lanes.live;  // no lane waits otherwise
    const __m512i a = _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), __mmask8(active),
                                                  _mm512_castsi512_si256(f.node), nodes64, 8);
    const __m512i b = _mm512_mask_i32gather_epi64(_mm512_setzero_si512(), __mmask8(active >> 8),
                                                  _mm512_extracti64x4_epi64(f.node, 1), nodes64, 8);
    f.lo = _mm512_permutex2var_epi32(a, even, b);
    f.hi = _mm512_permutex2var_epi32(a, odd, b);
    return f;
  };
  auto finish_leaf = [&](Lanes<Q, kStack>& lanes, int k, format::Node node) {  // a done ray makes room
    if (!leaf_lane(tree, lanes, k, node)) {
      hits[lanes.ray_index[k]] = lanes.query_of(k).result(tree);
      refill(lanes, k);
    }
  };
  auto advance = [&](Lanes<Q, kStack>& lanes, const Fetched& f) {
    const __mmask16 active = kWaitForLeaves ? lanes.stepping() : lanes.live;  // no lane waits otherwise
    const __m512i axis = _mm512_and_si512(f.hi, _mm512_set1_epi32(3));
    const __mmask16 leaf = _mm512_mask_cmpeq_epi32_mask(active, axis, leaf_flag);
    const auto inner = __mmask16(active & ~leaf);
    if (inner) inner_step(lanes, inner, f.node, f.lo, f.hi, axis);
    if constexpr (kWaitForLeaves) {
      // Second wait over: the leaf's triangles should be in cache now.
      for (unsigned m = lanes.wait_triangles; m != 0; m &= m - 1) {
        const int k = __builtin_ctz(m);
        finish_leaf(lanes, k, lanes.waiting_leaf[k]);
      }
      // First wait over: the references are in cache; prefetch the triangles they name.
      for (unsigned m = lanes.wait_refs; m != 0; m &= m - 1) {
        const format::Node leaf_node = lanes.waiting_leaf[__builtin_ctz(m)];
        const uint32_t* refs = tree.leaf_refs + leaf_node.first_ref;
        for (uint32_t i = 0, n = leaf_node.ref_count(); i < n; ++i) {
          const auto* t = reinterpret_cast<const char*>(tree.triangles + refs[i]);
          _mm_prefetch(t, _MM_HINT_T0);
          _mm_prefetch(t + sizeof(format::TriangleRecord) - 1, _MM_HINT_T0);  // a record spans two lines
        }
      }
      lanes.wait_triangles = lanes.wait_refs;
      lanes.wait_refs = 0;
    }
    if (leaf) {
      alignas(64) uint32_t words_lo[kLanes], words_hi[kLanes];  // first_ref, bits
      _mm512_store_si512(words_lo, f.lo);
      _mm512_store_si512(words_hi, f.hi);
      for (unsigned m = leaf; m != 0; m &= m - 1) {
        const int k = __builtin_ctz(m);
        format::Node node;
        node.first_ref = words_lo[k];
        node.bits = words_hi[k];
        if (!kWaitForLeaves || node.ref_count() == 0) {
          finish_leaf(lanes, k, node);
        } else {
          _mm_prefetch(reinterpret_cast<const char*>(tree.leaf_refs + node.first_ref), _MM_HINT_T0);
          lanes.waiting_leaf[k] = node;
          lanes.wait_refs = __mmask16(lanes.wait_refs | (1u << k));
        }
      }
    }
  };
  for (;;) {
    bool any = false;
    Fetched f[kGroups];
    for (int g = 0; g < kGroups; ++g) {
      any = any || owned[g].live;
      f[g] = fetch(owned[g]);
    }
    if (!any) break;
    for (int g = 0; g < kGroups; ++g)
      if (owned[g].live) advance(owned[g], f[g]);
  }
}

}  // namespace

// Leaf data (triangles and references) from which lanes wait for their leaves' memory. Measured
// on a 2-core Zen 5 VM (32 MB of L3 per CCD): the dragon's 90 MB gains, armadillo's 35 MB loses.
constexpr size_t kWaitForLeavesBytes = size_t(64) << 20;

void trace_range_avx512(const TreeRef& tree, const Ray* rays, Hit* hits, size_t count, Query query,
                        LeafWait leaf_wait) {
  const size_t leaf_bytes =
      size_t(tree.triangle_count) * sizeof(format::TriangleRecord) + size_t(tree.ref_count) * sizeof(uint32_t);
  const bool wait = leaf_wait == LeafWait::kOn || (leaf_wait == LeafWait::kBySize && leaf_bytes >= kWaitForLeavesBytes);
  with_stack_size(tree.max_depth, [&](auto stack_size) {
    constexpr int kStack = decltype(stack_size)::value;
    if (query == Query::kAny) {
      wait ? trace_lanes<AnyHitQuery, kStack, true>(tree, rays, hits, count)
           : trace_lanes<AnyHitQuery, kStack, false>(tree, rays, hits, count);
    } else {
      wait ? trace_lanes<ClosestHitQuery, kStack, true>(tree, rays, hits, count)
           : trace_lanes<ClosestHitQuery, kStack, false>(tree, rays, hits, count);
    }
  });
}

#pragma GCC diagnostic pop
#pragma GCC pop_options

#endif

}  // namespace kdt::tracer
