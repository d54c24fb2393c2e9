#include "tracer/cpu/avx512_tracer.h"

#include <algorithm>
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
void trace_range_avx512(const TreeRef&, const Ray*, Hit*, size_t, Query, LeafWait, const LeafBlocks*) {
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

}  // namespace kdt::tracer
#include "tracer/cpu/lane_common.h"  // here, to be compiled for this region's instruction set
namespace kdt::tracer {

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
  StackEntry stacked(int s, int k) const { return {uint32_t(stack_node[s][k]), stack_t0[s][k], stack_t1[s][k]}; }
  float plucker[kLanes][9];  // with leaf blocks: PluckerIntersector's o, d, m per lane (take_fed_ray)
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

// With leaf blocks the lanes take their rays from a RayFeed: start_lane's set-up (prepare_ray,
// clip_to_box, split_slack, the Plücker line) for 16 rays at once, with the same float operations
// in the same order, so the same values; a lane that frees up only copies one entry. (The
// scalar set-up of each new ray was about 15% of the time on small trees.) Rays that miss the box
// get their (miss) hit at once and never take a lane.
struct RayFeed {
  alignas(64) float o[3][kLanes], inv_d[3][kLanes], slack[3][kLanes], plucker[9][kLanes];
  alignas(64) float t0[kLanes], t1[kLanes], tmin[kLanes], tmax[kLanes];
  alignas(64) uint32_t parallel[3][kLanes];  // 0 or 1
  size_t index[kLanes];
  int size = 0, next = 0;  // entries [next, size) are still to be taken
};

// Prepares rays [FIRST, FIRST + N) (N <= 16) into FEED (emptied first); writes the hits of those
// that do not enter the box with MISS.
inline void feed_rays(const TreeRef& tree, const Ray* rays, Hit* hits, size_t first, int n, const Hit& miss,
                      RayFeed& feed) {
  static_assert(sizeof(Ray) == 8 * sizeof(float));
  const auto in = __mmask16(n >= kLanes ? 0xffffu : (1u << n) - 1);
  const __m512i at = _mm512_mullo_epi32(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
                                        _mm512_set1_epi32(8));
  const auto* base = reinterpret_cast<const float*>(rays + first);
  auto field = [&](int f) __attribute__((always_inline)) {  // float F of each ray (Ray: o, tmin, d, tmax)
    return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), in, _mm512_add_epi32(at, _mm512_set1_epi32(f)), base, 4);
  };
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f);
  const __m512 o[3] = {field(0), field(1), field(2)}, d[3] = {field(4), field(5), field(6)};
  const __m512 tmin = field(3), tmax = field(7);
  auto finite = [&](__m512 x) __attribute__((always_inline)) {  // is_finite: x - x == 0
    return _mm512_cmp_ps_mask(_mm512_sub_ps(x, x), zero, _CMP_EQ_OQ);
  };
  // prepare_ray
  __mmask16 valid = __mmask16(in & finite(o[0]) & finite(o[1]) & finite(o[2]) & finite(d[0]) & finite(d[1]) &
                              finite(d[2]) & finite(tmin) & _mm512_cmp_ps_mask(tmax, tmin, _CMP_GE_OQ));
  __m512 inv_d[3];
  __mmask16 parallel[3];
  for (int a = 0; a < 3; ++a) {
    const __mmask16 d_zero = _mm512_cmp_ps_mask(d[a], zero, _CMP_EQ_OQ);
    const __m512 inv = _mm512_div_ps(one, _mm512_mask_blend_ps(d_zero, d[a], one));
    const __mmask16 bounded = _mm512_cmp_ps_mask(_mm512_abs_ps(inv), _mm512_set1_ps(kFloatMax), _CMP_LE_OQ);
    parallel[a] = __mmask16(d_zero | ~bounded);
    inv_d[a] = _mm512_mask_blend_ps(parallel[a], inv, zero);
  }
  valid = __mmask16(valid & ~(parallel[0] & parallel[1] & parallel[2]));
  // clip_to_box
  __m512 t0 = tmin, t1 = tmax;
  __mmask16 outside = 0;
  for (int a = 0; a < 3; ++a) {
    const __m512 lo = _mm512_set1_ps(tree.bounds_min[a]), hi = _mm512_set1_ps(tree.bounds_max[a]);
    outside = __mmask16(outside | _mm512_mask_cmp_ps_mask(parallel[a], o[a], lo, _CMP_LT_OQ) |
                        _mm512_mask_cmp_ps_mask(parallel[a], o[a], hi, _CMP_GT_OQ));
    const __m512 t_lo = _mm512_mul_ps(_mm512_sub_ps(lo, o[a]), inv_d[a]), t_hi = _mm512_mul_ps(_mm512_sub_ps(hi, o[a]), inv_d[a]);
    const __mmask16 negative = _mm512_cmp_ps_mask(inv_d[a], zero, _CMP_LT_OQ);
    __m512 tn = _mm512_mask_blend_ps(negative, t_lo, t_hi), tf = _mm512_mask_blend_ps(negative, t_hi, t_lo);
    tn = _mm512_sub_ps(tn, _mm512_mul_ps(_mm512_abs_ps(tn), _mm512_set1_ps(kBoxClipMargin)));
    tf = _mm512_add_ps(tf, _mm512_mul_ps(_mm512_abs_ps(tf), _mm512_set1_ps(kBoxClipMargin)));
    const auto crossing = __mmask16(~parallel[a]);
    t0 = _mm512_mask_max_ps(t0, crossing, tn, t0);  // tn > t0 ? tn : t0, as the scalar clip
    t1 = _mm512_mask_min_ps(t1, crossing, tf, t1);  // tf < t1 ? tf : t1
  }
  const auto enter = __mmask16(valid & ~outside & _mm512_cmp_ps_mask(t0, t1, _CMP_LE_OQ));
  for (unsigned m = in & ~enter; m != 0; m &= m - 1) hits[first + __builtin_ctz(m)] = miss;
  // The entering rays, compressed to the front of FEED.
  auto put = [&](float* to, __m512 v) __attribute__((always_inline)) { _mm512_store_ps(to, _mm512_maskz_compress_ps(enter, v)); };
  const __m512i ones = _mm512_set1_epi32(1);
  for (int a = 0; a < 3; ++a) {
    const float extent = max_f(abs_f(tree.bounds_min[a]), abs_f(tree.bounds_max[a]));  // split_slack
    put(feed.o[a], o[a]);
    put(feed.inv_d[a], inv_d[a]);
    put(feed.slack[a], _mm512_mul_ps(_mm512_mul_ps(_mm512_add_ps(_mm512_abs_ps(o[a]), _mm512_set1_ps(extent)),
                                                   _mm512_abs_ps(inv_d[a])),
                                     _mm512_set1_ps(kSplitSlack)));
    _mm512_store_si512(feed.parallel[a], _mm512_maskz_compress_epi32(enter, _mm512_maskz_mov_epi32(parallel[a], ones)));
  }
  // PluckerIntersector's line: o - frame_origin, d, (o - frame_origin) x d.
  __m512 po[3];
  for (int a = 0; a < 3; ++a) po[a] = _mm512_sub_ps(o[a], _mm512_set1_ps(tree.frame_origin[a]));
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    put(feed.plucker[a], po[a]);
    put(feed.plucker[3 + a], d[a]);
    put(feed.plucker[6 + a], _mm512_sub_ps(_mm512_mul_ps(po[b], d[c]), _mm512_mul_ps(po[c], d[b])));
  }
  put(feed.t0, t0);
  put(feed.t1, t1);
  put(feed.tmin, tmin);
  put(feed.tmax, tmax);
  int size = 0;
  for (unsigned m = enter; m != 0; m &= m - 1) feed.index[size++] = first + __builtin_ctz(m);
  feed.size = size;
  feed.next = 0;
}

// Lane K takes FEED's next entry (there must be one): what start_lane sets, copied, with the
// lane's Plücker line in place of a PluckerIntersector (test_leaf_blocks reads the line).
template <class Q, int kStack>
[[gnu::always_inline]] inline void take_fed_ray(Lanes<Q, kStack>& lanes, int k, RayFeed& feed) {
  const int j = feed.next++;
  new (lanes.query[k]) Q(feed.tmin[j], feed.tmax[j]);
  lanes.ray_index[k] = feed.index[j];
  const auto bit = __mmask16(1u << k);
  for (int a = 0; a < 3; ++a) {
    lanes.o[a][k] = feed.o[a][j];
    lanes.inv_d[a][k] = feed.inv_d[a][j];
    lanes.slack[a][k] = feed.slack[a][j];
    lanes.parallel[a] = feed.parallel[a][j] ? __mmask16(lanes.parallel[a] | bit) : __mmask16(lanes.parallel[a] & ~bit);
  }
  for (int r = 0; r < 9; ++r) lanes.plucker[k][r] = feed.plucker[r][j];
  lanes.t0[k] = feed.t0[j];
  lanes.t1[k] = feed.t1[j];
  lanes.node[k] = 0;
  lanes.sp[k] = 0;
}

// test_leaf on the leaf's blocks (tracer/cpu/leaf_blocks.h): PluckerIntersector::intersect for up to
// 8 triangles at once, with the same float operations in the same order, so the same results.
// The (rare) triangles that pass go to the query one by one in reference order, each re-checked
// against the query's interval as it is then, exactly as the scalar loop would see them.
template <class Q>
[[gnu::always_inline]] inline bool test_leaf_blocks(const TreeRef& tree, const LeafBlocks& blocks, format::Node leaf,
                                                    const float* ray, Q& query) {
  const uint32_t count = leaf.ref_count();
  if (count == 0) return false;
  // The lambdas are forced inline: GCC otherwise calls `side` out of line (12% of the time).
  auto row = [&](int r) __attribute__((always_inline)) { return _mm256_set1_ps(ray[r]); };
  const __m256 ox = row(0), oy = row(1), oz = row(2), dx = row(3), dy = row(4), dz = row(5);
  const __m256 mx = row(6), my = row(7), mz = row(8);
  const __m256 zero = _mm256_setzero_ps(), edge_slack = _mm256_set1_ps(PluckerIntersector::kEdgeSlack);
  const float* block = blocks.fields.get() + size_t(leaf.first_ref) * kRecordFloats;
  for (uint32_t first = 0; first < count; first += 8) {
    const auto valid = __mmask8(count - first >= 8 ? 0xffu : (1u << (count - first)) - 1);
    auto f = [&](uint32_t j) __attribute__((always_inline)) { return _mm256_maskz_loadu_ps(valid, block + size_t(j) * count + first); };
    auto side = [&](uint32_t e) __attribute__((always_inline)) {  // PluckerIntersector::side of edge E
      const uint32_t b = 6 * e;
      const __m256 dm = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, f(b + 3)), _mm256_mul_ps(dy, f(b + 4))),
                                      _mm256_mul_ps(dz, f(b + 5)));
      const __m256 em = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(f(b), mx), _mm256_mul_ps(f(b + 1), my)),
                                      _mm256_mul_ps(f(b + 2), mz));
      return _mm256_add_ps(dm, em);
    };
    const __m256 s0 = side(0), s1 = side(1), s2 = side(2);
    const __m256 sum = _mm256_add_ps(_mm256_add_ps(s0, s1), s2);
    const __m256 slack = _mm256_mul_ps(edge_slack, _mm256_and_ps(sum, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff))));
    const __m256 neg_slack = _mm256_sub_ps(zero, slack);
    __mmask8 front = _mm256_mask_cmp_ps_mask(valid, sum, zero, _CMP_GT_OQ);
    front = _mm256_mask_cmp_ps_mask(front, s0, neg_slack, _CMP_GE_OQ);
    front = _mm256_mask_cmp_ps_mask(front, s1, neg_slack, _CMP_GE_OQ);
    front = _mm256_mask_cmp_ps_mask(front, s2, neg_slack, _CMP_GE_OQ);
    __mmask8 back = _mm256_mask_cmp_ps_mask(valid, sum, zero, _CMP_LT_OQ);
    back = _mm256_mask_cmp_ps_mask(back, s0, slack, _CMP_LE_OQ);
    back = _mm256_mask_cmp_ps_mask(back, s1, slack, _CMP_LE_OQ);
    back = _mm256_mask_cmp_ps_mask(back, s2, slack, _CMP_LE_OQ);
    // Distances for all 8 (the block's v0 and normal rows are loaded anyway); the scalar test
    // rejects den == 0 (a NaN den goes on and fails on t).
    const __m256 nx = f(21), ny = f(22), nz = f(23);
    const __m256 den = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(nx, dx), _mm256_mul_ps(ny, dy)), _mm256_mul_ps(nz, dz));
    __mmask8 hit = _mm256_mask_cmp_ps_mask(__mmask8(front | back), den, zero, _CMP_NEQ_UQ);
    const __m256 num = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(nx, _mm256_sub_ps(f(18), ox)),
                                                   _mm256_mul_ps(ny, _mm256_sub_ps(f(19), oy))),
                                     _mm256_mul_ps(nz, _mm256_sub_ps(f(20), oz)));
    const __m256 t = _mm256_div_ps(num, den);
    hit = _mm256_mask_cmp_ps_mask(hit, t, _mm256_set1_ps(query.tmin), _CMP_GE_OQ);
    hit = _mm256_mask_cmp_ps_mask(hit, t, _mm256_set1_ps(query.tmax), _CMP_LE_OQ);
    if (hit == 0) continue;
    if (accept_block_hits(tree, leaf, first, hit, t, s0, s2, sum, query)) return true;
  }
  return false;
}

// Lane K is at LEAF: traverse_stack's leaf code, then its pop. False when the ray is done.
// Inlined: out of line, its call costs 3-6% on small meshes.
template <class Q, int kStack>
[[gnu::always_inline]] inline bool leaf_lane(const TreeRef& tree, const LeafBlocks* blocks, Lanes<Q, kStack>& lanes,
                                             int k, format::Node leaf) {
  Q& query = lanes.query_of(k);
  const bool stop = blocks ? test_leaf_blocks(tree, *blocks, leaf, lanes.plucker[k], query)
                           : test_leaf(tree, leaf, lanes.isect_of(k), query);
  return pop_after_leaf(lanes, k, stop, query);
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
  const __m512i below = _mm512_srli_epi32(hi, kMarkedChildShift), above = _mm512_add_epi32(below, one);
  const __mmask16 empty_below = _mm512_test_epi32_mask(hi, _mm512_set1_epi32(int(kBelowEmptyBit)));
  const __mmask16 empty_above = _mm512_test_epi32_mask(hi, _mm512_set1_epi32(int(kAboveEmptyBit)));
  const __m512 t0 = _mm512_load_ps(lanes.t0), t1 = _mm512_load_ps(lanes.t1);

  // Crossing lanes: t_split, its slack, near/far by the direction's sign.
  const __m512 t_split = _mm512_mul_ps(_mm512_sub_ps(split, o), inv_d);
  const __m512 delta = _mm512_add_ps(slack, _mm512_mul_ps(_mm512_abs_ps(t_split), _mm512_set1_ps(kSplitSlack)));
  const __m512 split_lo = _mm512_sub_ps(t_split, delta), split_hi = _mm512_add_ps(t_split, delta);
  const __mmask16 positive = _mm512_cmp_ps_mask(inv_d, _mm512_setzero_ps(), _CMP_GT_OQ);
  const __m512i near_child = _mm512_mask_blend_epi32(positive, above, below);
  const __m512i far_child = _mm512_mask_blend_epi32(positive, below, above);
  const auto near_empty = __mmask16((positive & empty_below) | (~positive & empty_above));
  const auto far_empty = __mmask16((positive & empty_above) | (~positive & empty_below));
  const __mmask16 near_only = _mm512_cmp_ps_mask(split_lo, t1, _CMP_GT_OQ);
  const auto far_only = __mmask16(_mm512_cmp_ps_mask(split_hi, t0, _CMP_LT_OQ) & ~near_only);
  const auto both = __mmask16(~(near_only | far_only));
  // Parallel lanes: the origin's side of the plane; in the plane, both children.
  const __mmask16 origin_below = _mm512_cmp_ps_mask(o, split, _CMP_LT_OQ);
  const __mmask16 origin_above = _mm512_cmp_ps_mask(o, split, _CMP_GT_OQ);
  const auto in_plane = __mmask16(~(origin_below | origin_above));

  // Of two children on the path, an empty one is skipped, and nothing is pushed.
  const auto skip_near = __mmask16(crossing & both & near_empty);  // straight to the far child
  const auto plane_skip_below = __mmask16(in_plane & empty_below);
  __m512i next = _mm512_mask_blend_epi32(__mmask16(far_only | skip_near), near_child, far_child);
  next = _mm512_mask_blend_epi32(parallel, next,
                                 _mm512_mask_blend_epi32(__mmask16(origin_above | plane_skip_below), below, above));
  const __m512i sp = _mm512_load_si512(lanes.sp);
  const __mmask16 room = _mm512_cmplt_epi32_mask(sp, _mm512_set1_epi32(kStack));
  const auto push = __mmask16(room & ((crossing & both & ~(near_empty | far_empty)) |
                                      (parallel & in_plane & ~(empty_below | empty_above))));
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
  _mm512_store_ps(lanes.t0, _mm512_mask_blend_ps(skip_near, t0, _mm512_max_ps(t0, split_lo)));
  _mm512_store_ps(lanes.t1, _mm512_mask_blend_ps(__mmask16(crossing & both & ~skip_near), t1, _mm512_min_ps(t1, split_hi)));
}

// Three groups of 16 lanes, stepped in turn: each round first issues every group's node gathers,
// so that one group's memory latency overlaps the others' work (a gather waits for the slowest of
// 16 random nodes, which dominates on large meshes). On the dragon's diffuse rays, 2 cores: one
// group 1.8, two 2.2, three 2.6, four 2.5 Mrays/s.
//
// kWaitForLeaves: a lane that reaches a non-empty leaf first prefetches the leaf's references,
// one round later prefetches the triangles they name, and is tested one round after that, while
// the other lanes step on (with leaf blocks: prefetches the block, tested one round later).
// Worth it only when the leaves' data is far beyond the last-level cache (the lane idles two
// rounds per leaf): on 2 Zen 5 cores, +7-15% on the dragon's diffuse and ao rays (90 MB of
// triangles and references), 4-8% slower on armadillo (35 MB) and smaller meshes.
template <class Q, int kStack, bool kWaitForLeaves>
void trace_lanes(const TreeRef& tree, const LeafBlocks* blocks, const Ray* rays, Hit* hits, size_t count) {
  static_assert(sizeof(format::Node) == 2 * sizeof(int32_t));
  constexpr int kGroups = 3;
  auto owned = std::make_unique<Lanes<Q, kStack>[]>(kGroups);
  size_t next_ray = 0;
  RayFeed feed;
  const Hit miss = Q(0.0f, 0.0f).result(tree);  // a query that found nothing
  auto refill = [&](Lanes<Q, kStack>& lanes, int k) {  // lane K takes the next ray that enters the box
    if (blocks) {  // the vector set-up (RayFeed); it needs no PluckerIntersector
      while (feed.next == feed.size && next_ray < count) {
        const int n = int(std::min<size_t>(kLanes, count - next_ray));
        feed_rays(tree, rays, hits, next_ray, n, miss, feed);
        next_ray += size_t(n);
      }
      if (feed.next < feed.size) {
        take_fed_ray(lanes, k, feed);
        lanes.live = __mmask16(lanes.live | (1u << k));
      } else {
        lanes.live = __mmask16(lanes.live & ~(1u << k));
      }
      return;
    }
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
    if (!leaf_lane(tree, blocks, lanes, k, node)) {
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
        prefetch_leaf_triangles(tree, leaf_node);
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
          lanes.waiting_leaf[k] = node;
          if (blocks) {  // one wait: the block holds the triangles themselves
            prefetch_leaf_block(*blocks, node);
            lanes.wait_triangles = __mmask16(lanes.wait_triangles | (1u << k));
          } else {
            _mm_prefetch(reinterpret_cast<const char*>(tree.leaf_refs + node.first_ref), _MM_HINT_T0);
            lanes.wait_refs = __mmask16(lanes.wait_refs | (1u << k));
          }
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
                        LeafWait leaf_wait, const LeafBlocks* blocks) {
  if (!tree.marked_children) throw std::invalid_argument("trace_range_avx512: the nodes must be marked (node_children.h)");
  const size_t leaf_bytes =
      size_t(tree.triangle_count) * sizeof(format::TriangleRecord) + size_t(tree.ref_count) * sizeof(uint32_t);
  const bool wait = leaf_wait == LeafWait::kOn || (leaf_wait == LeafWait::kBySize && leaf_bytes >= kWaitForLeavesBytes);
  with_stack_size(tree.max_depth, [&](auto stack_size) {
    constexpr int kStack = decltype(stack_size)::value;
    if (query == Query::kAny) {
      wait ? trace_lanes<AnyHitQuery, kStack, true>(tree, blocks, rays, hits, count)
           : trace_lanes<AnyHitQuery, kStack, false>(tree, blocks, rays, hits, count);
    } else {
      wait ? trace_lanes<ClosestHitQuery, kStack, true>(tree, blocks, rays, hits, count)
           : trace_lanes<ClosestHitQuery, kStack, false>(tree, blocks, rays, hits, count);
    }
  });
}

#pragma GCC diagnostic pop
#pragma GCC pop_options

#endif

}  // namespace kdt::tracer
