#include "tracer/cpu/avx2_tracer.h"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>

#include "tracer/core/trace.h"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define KDT_AVX2_KERNEL 1
#include <cpuid.h>
#include <immintrin.h>
#endif

namespace kdt::tracer {

#if !defined(KDT_AVX2_KERNEL)

bool avx2_kernel_available() { return false; }
bool avx2_splits_vectors() { return false; }
void trace_range_avx2(const TreeRef&, const Ray*, Hit*, size_t, Query, LeafWait, const LeafBlocks*) {
  throw std::logic_error("trace_range_avx2: not compiled in (needs GCC on x86-64)");
}

#else

bool avx2_kernel_available() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}

namespace {
bool read_avx2_splits_vectors() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  if (!__get_cpuid(0, &eax, &ebx, &ecx, &edx)) return false;
  const bool amd = ebx == 0x68747541 && edx == 0x69746e65 && ecx == 0x444d4163;    // "AuthenticAMD"
  const bool hygon = ebx == 0x6f677948 && edx == 0x6e65476e && ecx == 0x656e6975;  // "HygonGenuine"
  if (!(amd || hygon) || !__get_cpuid(1, &eax, &ebx, &ecx, &edx)) return false;
  const unsigned base_family = (eax >> 8) & 0xf;
  const unsigned family = base_family == 0xf ? base_family + ((eax >> 20) & 0xff) : base_family;
  const unsigned model = ((eax >> 4) & 0xf) | (base_family == 0xf ? ((eax >> 12) & 0xf0) : 0);
  return (family == 0x17 && model < 0x30) || family == 0x18;
}
}  // namespace

// Read once: CPUID traps to the hypervisor in a VM, and every kernel choice asks.
bool avx2_splits_vectors() {
  static const bool splits = read_avx2_splits_vectors();
  return splits;
}

// Only what follows is compiled for AVX2 (not FMA: no a*b+c may be contracted, and -ffp-contract
// is off anyway). The core's inline functions were all defined above this line, so their
// out-of-line copies (shared with the rest of the program) stay baseline x86-64.
#pragma GCC push_options
#pragma GCC target("avx2")
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

}  // namespace kdt::tracer
#include "tracer/cpu/lane_common.h"  // here, to be compiled for this region's instruction set
namespace kdt::tracer {

namespace {

constexpr int kLanes = 8;
using Bits = unsigned;  // one bit per lane

// AVX2 has no mask registers: a mask is a vector of all-ones / all-zero lanes, and Bits its
// movemask for the scalar loops.
[[gnu::always_inline]] inline Bits bits_of(__m256 m) { return Bits(_mm256_movemask_ps(m)); }
[[gnu::always_inline]] inline Bits bits_of(__m256i m) { return bits_of(_mm256_castsi256_ps(m)); }
[[gnu::always_inline]] inline __m256i mask_of(Bits b) {
  const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
  return _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(int(b)), lane_bit), lane_bit);
}
[[gnu::always_inline]] inline __m256 as_ps(__m256i m) { return _mm256_castsi256_ps(m); }
[[gnu::always_inline]] inline __m256i as_si(__m256 m) { return _mm256_castps_si256(m); }
[[gnu::always_inline]] inline __m256 abs_ps(__m256 x) {
  return _mm256_and_ps(x, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)));
}
// blend(a, b, m): b where M, else a.
[[gnu::always_inline]] inline __m256 blend(__m256 a, __m256 b, __m256 m) { return _mm256_blendv_ps(a, b, m); }
[[gnu::always_inline]] inline __m256i blend(__m256i a, __m256i b, __m256i m) {
  return as_si(_mm256_blendv_ps(as_ps(a), as_ps(b), as_ps(m)));
}

// The state of 8 rays, lane-major where the vector step reads it. Value-initialised (all node
// indices 0), so the node loads of idle lanes always read a real node.
template <class Q, int kStack>
struct Lanes {
  alignas(32) float o[3][kLanes];      // PreparedRay::o
  alignas(32) float inv_d[3][kLanes];  // PreparedRay::inv_d
  alignas(32) float slack[3][kLanes];  // traverse_stack's per-axis split slack
  alignas(32) int32_t parallel[3][kLanes];  // PreparedRay::parallel: -1 or 0
  alignas(32) float t0[kLanes], t1[kLanes];
  alignas(32) int32_t node[kLanes], sp[kLanes];
  // One 16-byte slot per entry, so that a push is one store per lane and a pop reads one line.
  // One row more than kStack: inner_step writes every lane's slot sp, pushing or not, and a full
  // stack's sp is kStack.
  struct alignas(16) Slot {
    StackEntry entry;  // node, t0, t1, then 4 bytes of padding
  };
  Slot stack[kStack + 1][kLanes];
  float plucker[kLanes][9];  // with leaf blocks: PluckerIntersector's o, d, m per lane (take_fed_ray)
  Bits live;
  alignas(16) unsigned char isect[kLanes][sizeof(PluckerIntersector)];
  alignas(16) unsigned char query[kLanes][sizeof(Q)];
  size_t ray_index[kLanes];
  // With kWaitForLeaves, a lane at a non-empty leaf waits while its leaf's memory is prefetched.
  Bits wait_refs, wait_triangles;
  format::Node waiting_leaf[kLanes];  // the leaf a waiting lane is at

  // The lanes that take a node step or reach a leaf this round: live and not waiting.
  Bits stepping() const { return live & ~(wait_refs | wait_triangles); }
  StackEntry stacked(int s, int k) const { return stack[s][k].entry; }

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
  for (int a = 0; a < 3; ++a) {
    lanes.slack[a][k] = split_slack(tree, p, a);
    lanes.o[a][k] = p.o[a];
    lanes.inv_d[a][k] = p.inv_d[a];
    lanes.parallel[a][k] = p.parallel[a] ? -1 : 0;
  }
  lanes.t0[k] = root.t0;
  lanes.t1[k] = root.t1;
  lanes.node[k] = 0;
  lanes.sp[k] = 0;
  return true;
}

// With leaf blocks the lanes take their rays from a RayFeed: start_lane's set-up (prepare_ray,
// clip_to_box, split_slack, the Plücker line) for 8 rays at once, with the same float operations
// in the same order, so the same values. Rays that miss the box get their (miss) hit at once and
// never take a lane. Entries stay at their ray's position; ORDER lists those that enter.
struct RayFeed {
  alignas(32) float o[3][kLanes], inv_d[3][kLanes], slack[3][kLanes], plucker[9][kLanes];
  alignas(32) float t0[kLanes], t1[kLanes], tmin[kLanes], tmax[kLanes];
  alignas(32) int32_t parallel[3][kLanes];  // -1 or 0
  size_t first = 0;                         // ray index of entry 0
  int order[kLanes];
  int size = 0, next = 0;  // order[next, size) are still to be taken
};

// The 8 rays' fields, one vector per field (Ray: o, tmin, d, tmax): an 8 x 8 transpose.
[[gnu::always_inline]] inline void load_ray_fields(const Ray* rays, int n, __m256 (&field)[8]) {
  static_assert(sizeof(Ray) == 8 * sizeof(float));
  __m256 r[8];
  for (int i = 0; i < 8; ++i)
    r[i] = i < n ? _mm256_loadu_ps(reinterpret_cast<const float*>(rays + i)) : _mm256_setzero_ps();
  __m256 t[8], u[8];
  for (int i = 0; i < 8; i += 2) {
    t[i] = _mm256_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm256_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int i = 0; i < 8; i += 4) {
    u[i] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(1, 0, 1, 0));
    u[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], _MM_SHUFFLE(3, 2, 3, 2));
    u[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(1, 0, 1, 0));
    u[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  for (int i = 0; i < 4; ++i) {
    field[i] = _mm256_permute2f128_ps(u[i], u[i + 4], 0x20);
    field[i + 4] = _mm256_permute2f128_ps(u[i], u[i + 4], 0x31);
  }
}

// Prepares rays [FIRST, FIRST + N) (N <= 8) into FEED (emptied first); writes the hits of those
// that do not enter the box with MISS.
inline void feed_rays(const TreeRef& tree, const Ray* rays, Hit* hits, size_t first, int n, const Hit& miss,
                      RayFeed& feed) {
  __m256 field[8];
  load_ray_fields(rays + first, n, field);
  const __m256 o[3] = {field[0], field[1], field[2]}, d[3] = {field[4], field[5], field[6]};
  const __m256 tmin = field[3], tmax = field[7];
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const __m256 in = as_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
  auto finite = [&](__m256 x) __attribute__((always_inline)) {  // is_finite: x - x == 0
    return _mm256_cmp_ps(_mm256_sub_ps(x, x), zero, _CMP_EQ_OQ);
  };
  // prepare_ray
  __m256 valid = _mm256_and_ps(in, _mm256_and_ps(_mm256_and_ps(finite(o[0]), finite(o[1])), finite(o[2])));
  valid = _mm256_and_ps(valid, _mm256_and_ps(_mm256_and_ps(finite(d[0]), finite(d[1])), finite(d[2])));
  valid = _mm256_and_ps(valid, _mm256_and_ps(finite(tmin), _mm256_cmp_ps(tmax, tmin, _CMP_GE_OQ)));
  __m256 inv_d[3], parallel[3];
  for (int a = 0; a < 3; ++a) {
    const __m256 d_zero = _mm256_cmp_ps(d[a], zero, _CMP_EQ_OQ);
    const __m256 inv = _mm256_div_ps(one, blend(d[a], one, d_zero));
    const __m256 bounded = _mm256_cmp_ps(abs_ps(inv), _mm256_set1_ps(kFloatMax), _CMP_LE_OQ);
    parallel[a] = _mm256_or_ps(d_zero, _mm256_andnot_ps(bounded, as_ps(_mm256_set1_epi32(-1))));
    inv_d[a] = blend(inv, zero, parallel[a]);
  }
  valid = _mm256_andnot_ps(_mm256_and_ps(_mm256_and_ps(parallel[0], parallel[1]), parallel[2]), valid);
  // clip_to_box
  __m256 t0 = tmin, t1 = tmax, outside = zero;
  for (int a = 0; a < 3; ++a) {
    const __m256 lo = _mm256_set1_ps(tree.bounds_min[a]), hi = _mm256_set1_ps(tree.bounds_max[a]);
    outside = _mm256_or_ps(outside, _mm256_and_ps(parallel[a], _mm256_or_ps(_mm256_cmp_ps(o[a], lo, _CMP_LT_OQ),
                                                                            _mm256_cmp_ps(o[a], hi, _CMP_GT_OQ))));
    const __m256 t_lo = _mm256_mul_ps(_mm256_sub_ps(lo, o[a]), inv_d[a]);
    const __m256 t_hi = _mm256_mul_ps(_mm256_sub_ps(hi, o[a]), inv_d[a]);
    const __m256 negative = _mm256_cmp_ps(inv_d[a], zero, _CMP_LT_OQ);
    __m256 tn = blend(t_lo, t_hi, negative), tf = blend(t_hi, t_lo, negative);
    tn = _mm256_sub_ps(tn, _mm256_mul_ps(abs_ps(tn), _mm256_set1_ps(kBoxClipMargin)));
    tf = _mm256_add_ps(tf, _mm256_mul_ps(abs_ps(tf), _mm256_set1_ps(kBoxClipMargin)));
    t0 = blend(_mm256_max_ps(tn, t0), t0, parallel[a]);  // tn > t0 ? tn : t0, as the scalar clip
    t1 = blend(_mm256_min_ps(tf, t1), t1, parallel[a]);  // tf < t1 ? tf : t1
  }
  const Bits enter = bits_of(_mm256_and_ps(_mm256_andnot_ps(outside, valid), _mm256_cmp_ps(t0, t1, _CMP_LE_OQ)));
  for (Bits m = Bits((1u << n) - 1) & ~enter; m != 0; m &= m - 1) hits[first + unsigned(__builtin_ctz(m))] = miss;
  for (int a = 0; a < 3; ++a) {
    const float extent = max_f(abs_f(tree.bounds_min[a]), abs_f(tree.bounds_max[a]));  // split_slack
    _mm256_store_ps(feed.o[a], o[a]);
    _mm256_store_ps(feed.inv_d[a], inv_d[a]);
    _mm256_store_ps(feed.slack[a], _mm256_mul_ps(_mm256_mul_ps(_mm256_add_ps(abs_ps(o[a]), _mm256_set1_ps(extent)),
                                                               abs_ps(inv_d[a])),
                                                 _mm256_set1_ps(kSplitSlack)));
    _mm256_store_si256(reinterpret_cast<__m256i*>(feed.parallel[a]), as_si(parallel[a]));
  }
  // PluckerIntersector's line: o - frame_origin, d, (o - frame_origin) x d.
  __m256 po[3];
  for (int a = 0; a < 3; ++a) po[a] = _mm256_sub_ps(o[a], _mm256_set1_ps(tree.frame_origin[a]));
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    _mm256_store_ps(feed.plucker[a], po[a]);
    _mm256_store_ps(feed.plucker[3 + a], d[a]);
    _mm256_store_ps(feed.plucker[6 + a], _mm256_sub_ps(_mm256_mul_ps(po[b], d[c]), _mm256_mul_ps(po[c], d[b])));
  }
  _mm256_store_ps(feed.t0, t0);
  _mm256_store_ps(feed.t1, t1);
  _mm256_store_ps(feed.tmin, tmin);
  _mm256_store_ps(feed.tmax, tmax);
  int size = 0;
  for (Bits m = enter; m != 0; m &= m - 1) feed.order[size++] = __builtin_ctz(m);
  feed.first = first;
  feed.size = size;
  feed.next = 0;
}

// Lane K takes FEED's next entry (there must be one): what start_lane sets, copied, with the
// lane's Plücker line in place of a PluckerIntersector (test_leaf_blocks reads the line).
template <class Q, int kStack>
[[gnu::always_inline]] inline void take_fed_ray(Lanes<Q, kStack>& lanes, int k, RayFeed& feed) {
  const int j = feed.order[feed.next++];
  new (lanes.query[k]) Q(feed.tmin[j], feed.tmax[j]);
  lanes.ray_index[k] = feed.first + size_t(j);
  for (int a = 0; a < 3; ++a) {
    lanes.o[a][k] = feed.o[a][j];
    lanes.inv_d[a][k] = feed.inv_d[a][j];
    lanes.slack[a][k] = feed.slack[a][j];
    lanes.parallel[a][k] = feed.parallel[a][j];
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
  auto row = [&](int r) __attribute__((always_inline)) { return _mm256_set1_ps(ray[r]); };
  const __m256 ox = row(0), oy = row(1), oz = row(2), dx = row(3), dy = row(4), dz = row(5);
  const __m256 mx = row(6), my = row(7), mz = row(8);
  const __m256 zero = _mm256_setzero_ps(), edge_slack = _mm256_set1_ps(PluckerIntersector::kEdgeSlack);
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const float* block = blocks.fields.get() + size_t(leaf.first_ref) * kRecordFloats;
  for (uint32_t first = 0; first < count; first += 8) {
    const __m256i valid_i = _mm256_cmpgt_epi32(_mm256_set1_epi32(int(count - first)), iota);
    const __m256 valid = as_ps(valid_i);
    // Plain loads: past the leaf's last triangle they read the next field's (or leaf's) floats,
    // or the blocks' zeroed slack, and VALID masks those lanes out of every result. On 2 Zen 2
    // cores 1.00-1.03x of vmaskmovps (bench/RESULTS.md).
    auto f = [&](uint32_t j) __attribute__((always_inline)) { return _mm256_loadu_ps(block + size_t(j) * count + first); };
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
    const __m256 slack = _mm256_mul_ps(edge_slack, abs_ps(sum));
    const __m256 neg_slack = _mm256_sub_ps(zero, slack);
    __m256 front = _mm256_and_ps(valid, _mm256_cmp_ps(sum, zero, _CMP_GT_OQ));
    front = _mm256_and_ps(front, _mm256_and_ps(_mm256_cmp_ps(s0, neg_slack, _CMP_GE_OQ),
                                               _mm256_and_ps(_mm256_cmp_ps(s1, neg_slack, _CMP_GE_OQ),
                                                             _mm256_cmp_ps(s2, neg_slack, _CMP_GE_OQ))));
    __m256 back = _mm256_and_ps(valid, _mm256_cmp_ps(sum, zero, _CMP_LT_OQ));
    back = _mm256_and_ps(back, _mm256_and_ps(_mm256_cmp_ps(s0, slack, _CMP_LE_OQ),
                                             _mm256_and_ps(_mm256_cmp_ps(s1, slack, _CMP_LE_OQ),
                                                           _mm256_cmp_ps(s2, slack, _CMP_LE_OQ))));
    const __m256 inside = _mm256_or_ps(front, back);
    if (bits_of(inside) == 0) continue;  // most blocks: no triangle passes the inside test
    // The scalar test rejects den == 0 (a NaN den goes on and fails on t).
    const __m256 nx = f(21), ny = f(22), nz = f(23);
    const __m256 den = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(nx, dx), _mm256_mul_ps(ny, dy)), _mm256_mul_ps(nz, dz));
    const __m256 num = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(nx, _mm256_sub_ps(f(18), ox)),
                                                   _mm256_mul_ps(ny, _mm256_sub_ps(f(19), oy))),
                                     _mm256_mul_ps(nz, _mm256_sub_ps(f(20), oz)));
    const __m256 t = _mm256_div_ps(num, den);
    __m256 hit = _mm256_and_ps(inside, _mm256_cmp_ps(den, zero, _CMP_NEQ_UQ));
    hit = _mm256_and_ps(hit, _mm256_and_ps(_mm256_cmp_ps(t, _mm256_set1_ps(query.tmin), _CMP_GE_OQ),
                                           _mm256_cmp_ps(t, _mm256_set1_ps(query.tmax), _CMP_LE_OQ)));
    const Bits hits = bits_of(hit);
    if (hits == 0) continue;
    if (accept_block_hits(tree, leaf, first, hits, t, s0, s2, sum, query)) return true;
  }
  return false;
}

// Lane K is at LEAF: traverse_stack's leaf code, then its pop. False when the ray is done.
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
[[gnu::always_inline]] inline void inner_step(Lanes<Q, kStack>& lanes, __m256i inner, __m256i node, __m256i lo,
                                              __m256i hi, __m256i axis) {
  const __m256i one = _mm256_set1_epi32(1);
  const __m256i x = _mm256_cmpeq_epi32(axis, _mm256_setzero_si256());
  const __m256i y = _mm256_cmpeq_epi32(axis, one);
  auto on_axis = [&](const auto (&v)[3][kLanes]) __attribute__((always_inline)) {  // select_axis, per lane
    const auto* p = reinterpret_cast<const float*>(v);
    return blend(blend(_mm256_load_ps(p + 2 * kLanes), _mm256_load_ps(p + kLanes), as_ps(y)), _mm256_load_ps(p),
                 as_ps(x));
  };
  const __m256 o = on_axis(lanes.o), inv_d = on_axis(lanes.inv_d), slack = on_axis(lanes.slack);
  const __m256 parallel = _mm256_and_ps(on_axis(lanes.parallel), as_ps(inner));
  const __m256 crossing = _mm256_andnot_ps(parallel, as_ps(inner));
  const __m256 split = _mm256_castsi256_ps(lo);
  const __m256i below = _mm256_srli_epi32(hi, kMarkedChildShift), above = _mm256_add_epi32(below, one);
  auto marked = [&](uint32_t bit) __attribute__((always_inline)) {
    const __m256i b = _mm256_set1_epi32(int(bit));
    return _mm256_cmpeq_epi32(_mm256_and_si256(hi, b), b);
  };
  const __m256i empty_below = marked(kBelowEmptyBit), empty_above = marked(kAboveEmptyBit);
  const __m256 t0 = _mm256_load_ps(lanes.t0), t1 = _mm256_load_ps(lanes.t1);

  // Crossing lanes: t_split, its slack, near/far by the direction's sign.
  const __m256 t_split = _mm256_mul_ps(_mm256_sub_ps(split, o), inv_d);
  const __m256 delta = _mm256_add_ps(slack, _mm256_mul_ps(abs_ps(t_split), _mm256_set1_ps(kSplitSlack)));
  const __m256 split_lo = _mm256_sub_ps(t_split, delta), split_hi = _mm256_add_ps(t_split, delta);
  const __m256i positive = as_si(_mm256_cmp_ps(inv_d, _mm256_setzero_ps(), _CMP_GT_OQ));
  const __m256i near_child = blend(above, below, positive);
  const __m256i far_child = blend(below, above, positive);
  const __m256 near_empty = as_ps(blend(empty_above, empty_below, positive));
  const __m256 far_empty = as_ps(blend(empty_below, empty_above, positive));
  const __m256 near_only = _mm256_cmp_ps(split_lo, t1, _CMP_GT_OQ);
  const __m256 far_only = _mm256_andnot_ps(near_only, _mm256_cmp_ps(split_hi, t0, _CMP_LT_OQ));
  const __m256 both = _mm256_andnot_ps(_mm256_or_ps(near_only, far_only), crossing);  // crossing lanes only
  // Parallel lanes: the origin's side of the plane; in the plane, both children.
  const __m256 origin_above = _mm256_cmp_ps(o, split, _CMP_GT_OQ);
  const __m256 in_plane = _mm256_andnot_ps(_mm256_or_ps(_mm256_cmp_ps(o, split, _CMP_LT_OQ), origin_above), parallel);

  // Of two children on the path, an empty one is skipped, and nothing is pushed.
  const __m256 skip_near = _mm256_and_ps(both, near_empty);  // straight to the far child
  const __m256 plane_skip_below = _mm256_and_ps(in_plane, as_ps(empty_below));
  const __m256 push_both = _mm256_andnot_ps(_mm256_or_ps(near_empty, far_empty), both);
  const __m256 push_plane = _mm256_andnot_ps(as_ps(_mm256_or_si256(empty_below, empty_above)), in_plane);

  __m256i next = blend(near_child, far_child, as_si(_mm256_or_ps(far_only, skip_near)));
  next = blend(next, blend(below, above, as_si(_mm256_or_ps(origin_above, plane_skip_below))), as_si(parallel));
  const __m256i sp = _mm256_load_si256(reinterpret_cast<const __m256i*>(lanes.sp));
  const __m256i room = _mm256_cmpgt_epi32(_mm256_set1_epi32(kStack), sp);
  const __m256i push = _mm256_and_si256(room, as_si(_mm256_or_ps(push_both, push_plane)));
  // Every lane writes its free slot sp: only the pushing lanes then count it (sp + 1), so the
  // others' writes land above their stack tops. No loop over the pushing lanes: its trip count
  // is unpredictable. Each lane's entry (node, t0, t1) is one 16-byte store: 8 stores a step
  // instead of 24, 1.02-1.31x while the shared host was busy, 0.97-1.02x when it was quiet
  // (bench/RESULTS.md).
  const __m256i push_node = blend(far_child, above, as_si(parallel));
  const __m256 push_t0 = blend(_mm256_max_ps(t0, split_lo), t0, parallel);
  {
    const __m256 nodes = as_ps(push_node);
    const __m256 node_t0_lo = _mm256_unpacklo_ps(nodes, push_t0), node_t0_hi = _mm256_unpackhi_ps(nodes, push_t0);
    const __m256 t1_lo = _mm256_unpacklo_ps(t1, t1), t1_hi = _mm256_unpackhi_ps(t1, t1);
    // entry[i]: the entries of lanes i (low half) and i + 4 (high half), as (node, t0, t1, t1).
    const __m256 entry[4] = {_mm256_shuffle_ps(node_t0_lo, t1_lo, _MM_SHUFFLE(1, 0, 1, 0)),
                             _mm256_shuffle_ps(node_t0_lo, t1_lo, _MM_SHUFFLE(3, 2, 3, 2)),
                             _mm256_shuffle_ps(node_t0_hi, t1_hi, _MM_SHUFFLE(1, 0, 1, 0)),
                             _mm256_shuffle_ps(node_t0_hi, t1_hi, _MM_SHUFFLE(3, 2, 3, 2))};
    alignas(32) int32_t sp_v[kLanes];
    _mm256_store_si256(reinterpret_cast<__m256i*>(sp_v), sp);
    auto slot = [&](int k) __attribute__((always_inline)) { return reinterpret_cast<float*>(&lanes.stack[sp_v[k]][k]); };
    for (int i = 0; i < 4; ++i) {
      _mm_store_ps(slot(i), _mm256_castps256_ps128(entry[i]));
      _mm_store_ps(slot(i + 4), _mm256_extractf128_ps(entry[i], 1));
    }
  }
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes.sp), _mm256_sub_epi32(sp, push));  // push lanes are -1
  _mm256_store_si256(reinterpret_cast<__m256i*>(lanes.node), blend(node, next, inner));
  _mm256_store_ps(lanes.t0, blend(t0, _mm256_max_ps(t0, split_lo), skip_near));
  _mm256_store_ps(lanes.t1, blend(t1, _mm256_min_ps(t1, split_hi), _mm256_andnot_ps(skip_near, both)));
}

// kGroups groups of 8 lanes, stepped in turn: each round first issues every group's node loads,
// so that one group's memory latency overlaps the others' work.
//
// kWaitForLeaves: a lane that reaches a non-empty leaf prefetches the leaf's memory and is tested
// a round or two later, while the other lanes step on (see avx512_tracer.cpp, which measured it).
template <class Q, int kStack, bool kWaitForLeaves, int kGroups>
void trace_lanes(const TreeRef& tree, const LeafBlocks* blocks, const Ray* rays, Hit* hits, size_t count) {
  static_assert(sizeof(format::Node) == 2 * sizeof(int32_t));
  static_assert(sizeof(typename Lanes<Q, kStack>::Slot) == 16);
  auto owned = std::make_unique<Lanes<Q, kStack>[]>(kGroups);  // value-initialised: see Lanes
  size_t next_ray = 0;
  RayFeed feed;
  const Hit miss = Q(0.0f, 0.0f).result(tree);  // a query that found nothing
  auto refill = [&](Lanes<Q, kStack>& lanes, int k) {  // lane K takes the next ray that enters the box
    const Bits bit = 1u << k;
    if (blocks) {  // the vector set-up (RayFeed); it needs no PluckerIntersector
      while (feed.next == feed.size && next_ray < count) {
        const int n = int(std::min<size_t>(kLanes, count - next_ray));
        feed_rays(tree, rays, hits, next_ray, n, miss, feed);
        next_ray += size_t(n);
      }
      if (feed.next < feed.size) {
        take_fed_ray(lanes, k, feed);
        lanes.live |= bit;
      } else {
        lanes.live &= ~bit;
      }
      return;
    }
    while (next_ray < count) {
      const size_t i = next_ray++;
      if (start_lane(tree, lanes, k, rays[i], i)) {
        lanes.live |= bit;
        return;
      }
      hits[i] = lanes.query_of(k).result(tree);
    }
    lanes.live &= ~bit;
  };
  for (int g = 0; g < kGroups; ++g)
    for (int k = 0; k < kLanes; ++k) refill(owned[g], k);

  const auto* nodes64 = reinterpret_cast<const long long*>(tree.nodes);  // a node: split/first_ref, bits
  const __m256i halves = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);  // a node pair's low words, then high
  struct Fetched {
    __m256i node, lo, hi;
  };
  auto fetch = [&](const Lanes<Q, kStack>& lanes) __attribute__((always_inline)) {
    Fetched f;
    f.node = _mm256_load_si256(reinterpret_cast<const __m256i*>(lanes.node));
    // Whole 8-byte nodes, by scalar loads: they beat two 4-qword gathers by 5-18% on Zen 1 and
    // 4-12% on Zen 2 (bench/RESULTS.md). Idle lanes read a stale (real) node.
    const int32_t* at = lanes.node;
    auto pair = [&](int k) __attribute__((always_inline)) {
      return _mm_insert_epi64(_mm_cvtsi64_si128(nodes64[at[k]]), nodes64[at[k + 1]], 1);
    };
    const __m256i a = _mm256_permutevar8x32_epi32(_mm256_inserti128_si256(_mm256_castsi128_si256(pair(0)), pair(2), 1), halves);
    const __m256i b = _mm256_permutevar8x32_epi32(_mm256_inserti128_si256(_mm256_castsi128_si256(pair(4)), pair(6), 1), halves);
    f.lo = _mm256_permute2x128_si256(a, b, 0x20);
    f.hi = _mm256_permute2x128_si256(a, b, 0x31);
    return f;
  };
  auto finish_leaf = [&](Lanes<Q, kStack>& lanes, int k, format::Node node) __attribute__((always_inline)) {
    if (!leaf_lane(tree, blocks, lanes, k, node)) {  // a done ray makes room
      hits[lanes.ray_index[k]] = lanes.query_of(k).result(tree);
      refill(lanes, k);
    }
  };
  auto advance = [&](Lanes<Q, kStack>& lanes, const Fetched& f) {
    const Bits active = kWaitForLeaves ? lanes.stepping() : lanes.live;  // no lane waits otherwise
    const __m256i axis = _mm256_and_si256(f.hi, _mm256_set1_epi32(3));
    const Bits leaf = active & bits_of(_mm256_cmpeq_epi32(axis, _mm256_set1_epi32(int32_t(format::kLeafFlag))));
    const Bits inner = active & ~leaf;
    if (inner) inner_step(lanes, mask_of(inner), f.node, f.lo, f.hi, axis);
    if constexpr (kWaitForLeaves) {
      for (Bits m = lanes.wait_triangles; m != 0; m &= m - 1) {  // second wait over
        const int k = __builtin_ctz(m);
        finish_leaf(lanes, k, lanes.waiting_leaf[k]);
      }
      for (Bits m = lanes.wait_refs; m != 0; m &= m - 1) {  // first wait over: prefetch the triangles
        const format::Node leaf_node = lanes.waiting_leaf[__builtin_ctz(m)];
        prefetch_leaf_triangles(tree, leaf_node);
      }
      lanes.wait_triangles = lanes.wait_refs;
      lanes.wait_refs = 0;
    }
    if (leaf) {
      alignas(32) uint32_t words_lo[kLanes], words_hi[kLanes];  // first_ref, bits
      _mm256_store_si256(reinterpret_cast<__m256i*>(words_lo), f.lo);
      _mm256_store_si256(reinterpret_cast<__m256i*>(words_hi), f.hi);
      for (Bits m = leaf; m != 0; m &= m - 1) {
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
            lanes.wait_triangles |= 1u << k;
          } else {
            _mm_prefetch(reinterpret_cast<const char*>(tree.leaf_refs + node.first_ref), _MM_HINT_T0);
            lanes.wait_refs |= 1u << k;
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

#ifndef KDT_AVX2_GROUPS
#define KDT_AVX2_GROUPS 4  // on Zen 1, 3 groups were 0.8-1.05x of 4 (bench/RESULTS.md)
#endif
#ifndef KDT_AVX2_WAIT_BYTES_MB
#define KDT_AVX2_WAIT_BYTES_MB 64
#endif
// Leaf data (triangles and references) from which lanes wait for their leaves' memory (the
// AVX-512 kernel's threshold, not measured for this one).
constexpr size_t kWaitForLeavesBytes = size_t(KDT_AVX2_WAIT_BYTES_MB) << 20;

void trace_range_avx2(const TreeRef& tree, const Ray* rays, Hit* hits, size_t count, Query query,
                      LeafWait leaf_wait, const LeafBlocks* blocks) {
  if (!tree.marked_children) throw std::invalid_argument("trace_range_avx2: the nodes must be marked (node_children.h)");
  constexpr int kGroups = KDT_AVX2_GROUPS;
  const size_t leaf_bytes =
      size_t(tree.triangle_count) * sizeof(format::TriangleRecord) + size_t(tree.ref_count) * sizeof(uint32_t);
  const bool wait = leaf_wait == LeafWait::kOn || (leaf_wait == LeafWait::kBySize && leaf_bytes >= kWaitForLeavesBytes);
  with_stack_size(tree.max_depth, [&](auto stack_size) {
    constexpr int kStack = decltype(stack_size)::value;
    if (query == Query::kAny) {
      wait ? trace_lanes<AnyHitQuery, kStack, true, kGroups>(tree, blocks, rays, hits, count)
           : trace_lanes<AnyHitQuery, kStack, false, kGroups>(tree, blocks, rays, hits, count);
    } else {
      wait ? trace_lanes<ClosestHitQuery, kStack, true, kGroups>(tree, blocks, rays, hits, count)
           : trace_lanes<ClosestHitQuery, kStack, false, kGroups>(tree, blocks, rays, hits, count);
    }
  });
}

#pragma GCC diagnostic pop
#pragma GCC pop_options

#endif

}  // namespace kdt::tracer
