// The CPU's lane kernels, written once: rays in W-wide vector lanes, kGroups groups per thread
// stepped in turn, on an instruction-set policy ISA (avx2_tracer.cpp: 8 lanes, avx512_tracer.cpp:
// 16) that supplies only what differs between instruction sets:
//   kLanes, kGroups; vfloat, vint, vbool (simd_avx2.h, simd_avx512.h);
//   load_rays(rays, n, field)       the 8 fields of n <= kLanes rays, one vector per field;
//   fetch_nodes(nodes, index, active, lo, hi)   the two words of each active lane's node;
//   push(stack, sp, push, node, t0, t1, t1_low)  stores the pushing lanes' entries at their sp.
// The inner-node step of tracer/core/traverse_stack.h runs for all lanes of a group at once (the
// same float operations in the same order, so the same decisions); a lane at a leaf runs the
// core's leaf code in scalar, or, given the tree's leaf blocks (leaf_blocks.h), the same Plücker
// test on 8 of the leaf's triangles at once; a lane whose ray is done takes the next ray. The hits
// are bit-identical to trace_ray's (tests/tracer/test_wide_kernels.cpp).
//
// Why lanes: one ray at a time, each node visit waits on an unpredictable branch and on a
// dependent load; several independent rays per step hide both (bench/LOG.md has the measurements).
//
// Included by each kernel's file inside its `#pragma GCC target` region, after its policy's
// vector types; everything here has internal linkage, so that the instruction sets' copies never
// merge at link time.
#pragma once

#include <immintrin.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>

#include "tracer/core/far_origin.h"
#include "tracer/core/plucker.h"
#include "tracer/core/queries.h"
#include "tracer/core/robust.h"
#include "tracer/core/robust_queries.h"
#include "tracer/core/traverse_stack.h"
#include "tracer/core/tree_ref.h"
#include "tracer/cpu/leaf_blocks.h"
#include "tracer/cpu/leaf_wait.h"
#include "tracer/cpu/simd_avx2.h"  // the 8-wide types of the leaf-block test, for either policy

namespace kdt::tracer {
namespace {

// One stack entry in 16 bytes, so that a push is one store per lane and a pop reads one line.
struct alignas(16) StackSlot {
  StackEntry entry;  // node, t0, t1
  float t1_low;      // robust queries: BoundedStackEntry::t1_low (else a copy of t1)
};
static_assert(sizeof(StackSlot) == 16);

// The state of one group's rays, lane-major where the vector step reads it. Value-initialised
// (all node indices 0), so that the node loads of idle lanes always read a real node.
template <class Isa, class Q, int kStack>
struct Lanes {
  static constexpr int W = Isa::kLanes;
  static constexpr bool kRobust = kIsRobustQuery<Q>;
  alignas(64) float o[3][W];      // PreparedRay::o
  alignas(64) float inv_d[3][W];  // PreparedRay::inv_d
  alignas(64) float slack[3][W];  // traverse_stack's per-axis split slack
  alignas(64) int32_t parallel[3][W];  // PreparedRay::parallel: -1 or 0
  alignas(64) float t0[W], t1[W];
  alignas(64) float t1_low[W];  // robust queries: traverse_stack's t1_low
  alignas(64) int32_t node[W], sp[W];
  // One row more than kStack: a policy may write every lane's slot sp, pushing or not, and a full
  // stack's sp is kStack.
  StackSlot stack[kStack + 1][W];
  float plucker[W][9];  // PluckerIntersector's line per lane: o - frame_origin, d, moment
  double moved[W];      // how far the ray's origin was moved (far_origin.h), 0 for most rays
  alignas(16) unsigned char query[W][sizeof(Q)];
  size_t ray_index[W];
  unsigned live = 0;
  unsigned overlapping = 0;  // traverse_stack's flag of the same name, per lane
  // With kWaitForLeaves, a lane at a non-empty leaf waits while its leaf's memory is prefetched.
  unsigned wait_refs = 0, wait_triangles = 0;
  format::Node waiting_leaf[W];  // the leaf a waiting lane is at

  // The lanes that take a node step or reach a leaf this round: live and not waiting.
  unsigned stepping() const { return live & ~(wait_refs | wait_triangles); }
  // Robust queries: each lane's intersector (the queries point to it).
  alignas(16) unsigned char robust[kRobust ? W : 1][kRobust ? sizeof(RobustIntersector) : 1];

  StackEntry stacked(int s, int k) const { return stack[s][k].entry; }
  Q& query_of(int k) { return *std::launder(reinterpret_cast<Q*>(query[k])); }
  const RobustIntersector& robust_of(int k) const {
    return *std::launder(reinterpret_cast<const RobustIntersector*>(robust[k]));
  }
};

// Rays prepared W at a time: traverse_stack's set-up (prepare_ray, clip_to_box, split_slack, the
// Plücker line) in vectors, with the same float operations in the same order, so the same values.
// Rays that miss the box get their (miss) hit at once and never take a lane. Entries stay at
// their ray's position; ORDER lists those that enter.
template <class Isa>
struct RayFeed {
  static constexpr int W = Isa::kLanes;
  alignas(64) float o[3][W], inv_d[3][W], slack[3][W], plucker[9][W];
  alignas(64) float t0[W], t1[W], tmin[W], tmax[W];
  alignas(64) int32_t parallel[3][W];  // -1 or 0
  alignas(64) float terms[5][W];       // robust mode: RobustRayTerms (o_err x 3, d_max, m_max)
  double moved[W];                     // far_origin.h
  size_t first = 0;                    // ray index of entry 0
  int order[W];
  int size = 0, next = 0;  // order[next, size) are still to be taken
};

// Entry J of FEED for RAY, whose origin is far from the box (far_origin.h), by the scalar core's
// own set-up: prepare_ray, move_far_origin, the Plücker line, clip_to_box, split_slack (with the
// interval moved as trace_ray_robust, or trace_ray, moves it). False when the ray misses.
template <bool kRobust, class Isa>
bool feed_far_ray(const TreeRef& tree, const Ray& ray, RayFeed<Isa>& feed, int j) {
  PreparedRay p = prepare_ray(ray);
  const double moved = move_far_origin(tree, p);
  const PluckerIntersector isect(tree, p);
  const float tmin = kRobust ? moved_down(ray.tmin, moved) : moved_distance(ray.tmin, moved);
  const float tmax = kRobust ? moved_up(ray.tmax, moved) : moved_distance(ray.tmax, moved);
  Interval root;
  if (!p.valid || !isect.usable() || !clip_to_box(p, tmin, min_f(tmax, kFloatMax), tree.bounds_min, tree.bounds_max, root))
    return false;
  float line[9];
  isect.line(line);
  for (int r = 0; r < 9; ++r) feed.plucker[r][j] = line[r];
  if constexpr (kRobust) {
    const RobustRayTerms terms = RobustIntersector::ray_terms(tree, isect, p.o, moved);
    for (int a = 0; a < 3; ++a) feed.terms[a][j] = terms.o_err[a];
    feed.terms[3][j] = terms.d_max;
    feed.terms[4][j] = terms.m_max;
  }
  for (int a = 0; a < 3; ++a) {
    feed.o[a][j] = p.o[a];
    feed.inv_d[a][j] = p.inv_d[a];
    feed.slack[a][j] = split_slack(tree, p, a);
    feed.parallel[a][j] = p.parallel[a] ? -1 : 0;
  }
  feed.t0[j] = root.t0;
  feed.t1[j] = root.t1;
  feed.tmin[j] = tmin;
  feed.tmax[j] = tmax;
  feed.moved[j] = moved;
  return true;
}

// Prepares rays [FIRST, FIRST + N) (N <= W) into FEED (emptied first); writes the hits of those
// that do not enter the box with MISS.
template <bool kRobust, class Isa>
[[gnu::always_inline]] inline void feed_rays(const TreeRef& tree, const Ray* rays, Hit* hits, size_t first, int n,
                                             const Hit& miss, RayFeed<Isa>& feed) {
  using vfloat = typename Isa::vfloat;
  using vint = typename Isa::vint;
  using vbool = typename Isa::vbool;
  vfloat field[8];  // Ray: o, tmin, d, tmax
  Isa::load_rays(rays + first, n, field);
  const vfloat o[3] = {field[0], field[1], field[2]}, d[3] = {field[4], field[5], field[6]};
  const vfloat tmin = field[3], tmax = field[7];
  const vfloat zero = vfloat::broadcast(0.0f), one = vfloat::broadcast(1.0f);
  auto finite = [&](vfloat x) __attribute__((always_inline)) { return x - x == zero; };  // is_finite
  // prepare_ray
  vbool valid = vint::iota() < vint::broadcast(n);
  for (int a = 0; a < 3; ++a) valid = valid & finite(o[a]);
  for (int a = 0; a < 3; ++a) valid = valid & finite(d[a]);
  valid = valid & finite(tmin) & (tmax >= tmin);
  vfloat inv_d[3];
  vbool parallel[3];
  for (int a = 0; a < 3; ++a) {
    const vbool d_zero = d[a] == zero;
    const vfloat inv = one / select(d_zero, one, d[a]);
    parallel[a] = d_zero | !(abs(inv) <= vfloat::broadcast(kFloatMax));
    inv_d[a] = select(parallel[a], zero, inv);
  }
  valid = and_not(valid, parallel[0] & parallel[1] & parallel[2]);
  // Far origins (far_origin.h) take the scalar set-up below.
  const FarOriginTest far_test(tree);
  vbool far = vbool::none();
  for (int a = 0; a < 3; ++a)
    far = far | (abs(o[a] - vfloat::broadcast(far_test.centre[a])) > vfloat::broadcast(far_test.limit));
  far = far & valid;
  // clip_to_box, from the query's interval (its tmax capped at the largest float)
  vfloat t0 = tmin, t1 = min(tmax, vfloat::broadcast(kFloatMax));
  vbool outside = vbool::none();
  for (int a = 0; a < 3; ++a) {
    const vfloat lo = vfloat::broadcast(tree.bounds_min[a]), hi = vfloat::broadcast(tree.bounds_max[a]);
    outside = outside | (parallel[a] & ((o[a] < lo) | (o[a] > hi)));
    const vfloat t_lo = (lo - o[a]) * inv_d[a], t_hi = (hi - o[a]) * inv_d[a];
    const vbool negative = inv_d[a] < zero;
    vfloat tn = select(negative, t_hi, t_lo), tf = select(negative, t_lo, t_hi);
    const vfloat tn_widened = tn - abs(tn) * vfloat::broadcast(kBoxClipMargin);  // widened()
    const vfloat tf_widened = tf + abs(tf) * vfloat::broadcast(kBoxClipMargin);
    tn = select(tn_widened == tn_widened, tn_widened, tn);
    tf = select(tf_widened == tf_widened, tf_widened, tf);
    t0 = select(parallel[a], t0, max(tn, t0));  // tn > t0 ? tn : t0, as the scalar clip
    t1 = select(parallel[a], t1, min(tf, t1));  // tf < t1 ? tf : t1
  }
  // PluckerIntersector's line: o - frame_origin and d in the records' unit, (o - frame_origin) x d;
  // a line too large for the test makes the ray a miss (PluckerIntersector::usable).
  const vfloat unit = vfloat::broadcast(tree.record_unit), max_line = vfloat::broadcast(PluckerIntersector::kMaxLine);
  vfloat po[3], pd[3], pm[3];
  for (int a = 0; a < 3; ++a) {
    po[a] = (o[a] - vfloat::broadcast(tree.frame_origin[a])) * unit;
    pd[a] = d[a] * unit;
  }
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    pm[a] = po[b] * pd[c] - po[c] * pd[b];
    valid = valid & (abs(pd[a]) <= max_line) & (abs(pm[a]) <= max_line);
  }
  if constexpr (kRobust) {  // RobustIntersector::ray_terms for an origin as given (far ones: feed_far_ray)
    vfloat oe[3], de[3];
    for (int a = 0; a < 3; ++a) {
      oe[a] = abs(po[a]);
      de[a] = abs(pd[a]);
      oe[a].store(feed.terms[a]);
    }
    max(max(de[0], de[1]), de[2]).store(feed.terms[3]);
    vfloat m_max = zero;
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, c = (a + 2) % 3;
      m_max = max(m_max, oe[b] * de[c] + oe[c] * de[b]);
    }
    m_max.store(feed.terms[4]);
  }
  unsigned enter = (and_not(valid, outside) & (t0 <= t1)).bits();
  for (int a = 0; a < 3; ++a) {
    po[a].store(feed.plucker[a]);
    pd[a].store(feed.plucker[3 + a]);
    pm[a].store(feed.plucker[6 + a]);
    const float extent = max_f(abs_f(tree.bounds_min[a]), abs_f(tree.bounds_max[a]));  // split_slack
    o[a].store(feed.o[a]);
    inv_d[a].store(feed.inv_d[a]);
    ((abs(o[a]) + vfloat::broadcast(extent)) * abs(inv_d[a]) * vfloat::broadcast(kSplitSlack)).store(feed.slack[a]);
    to_ints(parallel[a]).store(feed.parallel[a]);
  }
  t0.store(feed.t0);
  t1.store(feed.t1);
  tmin.store(feed.tmin);
  tmax.store(feed.tmax);
  for (int j = 0; j < Isa::kLanes; ++j) feed.moved[j] = 0.0;
  for (unsigned m = far.bits(); m != 0; m &= m - 1) {
    const int j = __builtin_ctz(m);
    enter = feed_far_ray<kRobust>(tree, rays[first + size_t(j)], feed, j) ? enter | (1u << j) : enter & ~(1u << j);
  }
  for (unsigned m = ((1u << n) - 1) & ~enter; m != 0; m &= m - 1) hits[first + unsigned(__builtin_ctz(m))] = miss;
  int size = 0;
  for (unsigned m = enter; m != 0; m &= m - 1) feed.order[size++] = __builtin_ctz(m);
  feed.first = first;
  feed.size = size;
  feed.next = 0;
}

// Lane K takes FEED's next entry (there must be one) of RAYS.
template <class Isa, class Q, int kStack>
[[gnu::always_inline]] inline void take_fed_ray(const TreeRef& tree, const Ray* rays, Lanes<Isa, Q, kStack>& lanes,
                                                int k, RayFeed<Isa>& feed) {
  const int j = feed.order[feed.next++];
  lanes.ray_index[k] = feed.first + size_t(j);
  if constexpr (Lanes<Isa, Q, kStack>::kRobust) {  // trace_ray_robust's set-up, from the feed's values
    const Ray& ray = rays[lanes.ray_index[k]];
    const double moved = feed.moved[j];
    float line[9];
    for (int r = 0; r < 9; ++r) line[r] = feed.plucker[r][j];
    const RobustRayTerms terms{{feed.terms[0][j], feed.terms[1][j], feed.terms[2][j]}, feed.terms[3][j], feed.terms[4][j]};
    const auto* isect = new (lanes.robust[k]) RobustIntersector(tree, PluckerIntersector::of_line(line), ray, moved, terms);
    const float slack = max_f(max_f(max_f(0.0f, feed.slack[0][j]), feed.slack[1][j]), feed.slack[2][j]);
    new (lanes.query[k]) Q(moved_down(ray.tmin, moved), moved_up(ray.tmax, moved), slack, isect);
    feed.t0[j] -= slack;  // traverse_stack's root margin for robust queries (the entry is taken once)
    feed.t1[j] += slack;
  } else {
    new (lanes.query[k]) Q(feed.tmin[j], feed.tmax[j]);
  }
  for (int a = 0; a < 3; ++a) {
    lanes.o[a][k] = feed.o[a][j];
    lanes.inv_d[a][k] = feed.inv_d[a][j];
    lanes.slack[a][k] = feed.slack[a][j];
    lanes.parallel[a][k] = feed.parallel[a][j];
  }
  for (int r = 0; r < 9; ++r) lanes.plucker[k][r] = feed.plucker[r][j];
  lanes.t0[k] = feed.t0[j];
  lanes.t1[k] = feed.t1[j];
  if constexpr (Lanes<Isa, Q, kStack>::kRobust) {  // traverse_stack's root t1_low
    const float slack = max_f(max_f(max_f(0.0f, feed.slack[0][j]), feed.slack[1][j]), feed.slack[2][j]);
    lanes.t1_low[k] = feed.t1[j] - 3.0f * kBoxClipMargin * abs_f(feed.t1[j]) - 2.0f * slack;
  }
  lanes.moved[k] = feed.moved[j];
  lanes.overlapping &= ~(1u << k);
  lanes.node[k] = 0;
  lanes.sp[k] = 0;
}

// The triangles of one 8-wide block test that passed it (bit i of HITS: the leaf's triangle
// FIRST + i, with distance T[i] and side products S0, S2, SUM), to the query one by one in
// reference order, each re-checked against the query's interval as it is then, exactly as the
// scalar loop of test_leaf would see them. True when the query ends the traversal.
template <class Q>
[[gnu::always_inline]] inline bool accept_block_hits(const TreeRef& tree, format::Node leaf, uint32_t first,
                                                     unsigned hits, vfloat8 t, vfloat8 s0, vfloat8 s2, vfloat8 sum,
                                                     Q& query) {
  alignas(32) float t_v[8], s0_v[8], s2_v[8], sum_v[8];
  t.store(t_v);
  s0.store(s0_v);
  s2.store(s2_v);
  sum.store(sum_v);
  for (unsigned m = hits; m != 0; m &= m - 1) {
    const int i = __builtin_ctz(m);
    if (!(t_v[i] >= query.tmin && t_v[i] <= query.tmax)) continue;  // an earlier one came nearer
    const float inv_sum = 1.0f / sum_v[i];
    const Candidate c{t_v[i], s2_v[i] * inv_sum, s0_v[i] * inv_sum, tree.leaf_refs[leaf.first_ref + first + uint32_t(i)]};
    if (query.accept(c)) return true;
  }
  return false;
}

// A lane's Plücker line broadcast to 8 lanes, and one leaf's fields in blocks of 8 (leaf_blocks.h):
// what both leaf-block tests read, with PluckerIntersector::side's operations in its order.
struct BlockLine {
  vfloat8 ox, oy, oz, dx, dy, dz, mx, my, mz;
  [[gnu::always_inline]] explicit BlockLine(const float* ray)
      : ox(vfloat8::broadcast(ray[0])), oy(vfloat8::broadcast(ray[1])), oz(vfloat8::broadcast(ray[2])),
        dx(vfloat8::broadcast(ray[3])), dy(vfloat8::broadcast(ray[4])), dz(vfloat8::broadcast(ray[5])),
        mx(vfloat8::broadcast(ray[6])), my(vfloat8::broadcast(ray[7])), mz(vfloat8::broadcast(ray[8])) {}
};

struct LeafBlock {
  const float* fields;  // the leaf's first field
  uint32_t count, first;
  // Field J of triangles [FIRST, FIRST + 8). Plain loads: past the leaf's last triangle they read
  // the next field's (or leaf's) floats, or the blocks' zeroed slack; the tests mask those lanes.
  [[gnu::always_inline]] vfloat8 field(uint32_t j) const { return vfloat8::loadu(fields + size_t(j) * count + first); }
  [[gnu::always_inline]] vbool8 valid() const { return vint8::iota() < vint8::broadcast(int32_t(count - first)); }
  // PluckerIntersector::side of edge E for the 8 triangles.
  [[gnu::always_inline]] vfloat8 side(const BlockLine& l, uint32_t e) const {
    const uint32_t b = 6 * e;
    return (l.dx * field(b + 3) + l.dy * field(b + 4) + l.dz * field(b + 5)) +
           (field(b) * l.mx + field(b + 1) * l.my + field(b + 2) * l.mz);
  }
};

// test_leaf on the leaf's blocks (leaf_blocks.h): PluckerIntersector::intersect for up to 8
// triangles at once, with the same float operations in the same order, so the same results. RAY
// is the lane's Plücker line.
template <class Q>
[[gnu::always_inline]] inline bool test_leaf_blocks(const TreeRef& tree, const LeafBlocks& blocks, format::Node leaf,
                                                    const float* ray, Q& query) {
  const uint32_t count = leaf.ref_count();
  if (count == 0) return false;
  const BlockLine l(ray);
  const vfloat8 zero = vfloat8::broadcast(0.0f), edge_slack = vfloat8::broadcast(PluckerIntersector::kEdgeSlack);
  const float* fields = blocks.fields.get() + size_t(leaf.first_ref) * kRecordFloats;
  for (uint32_t first = 0; first < count; first += 8) {
    const LeafBlock b{fields, count, first};
    const vbool8 valid = b.valid();
    const vfloat8 s0 = b.side(l, 0), s1 = b.side(l, 1), s2 = b.side(l, 2);
    const vfloat8 sum = s0 + s1 + s2;
    const vfloat8 slack = edge_slack * abs(sum);
    const vfloat8 neg_slack = zero - slack;
    const vbool8 front = valid & (sum > zero) & (s0 >= neg_slack) & (s1 >= neg_slack) & (s2 >= neg_slack);
    const vbool8 back = valid & (sum < zero) & (s0 <= slack) & (s1 <= slack) & (s2 <= slack);
    const vbool8 inside = front | back;
    if (inside.bits() == 0) continue;  // most blocks: no triangle passes the inside test
    // The scalar test rejects den == 0 (a NaN den goes on and fails on t).
    const vfloat8 nx = b.field(21), ny = b.field(22), nz = b.field(23);
    const vfloat8 den = nx * l.dx + ny * l.dy + nz * l.dz;
    const vfloat8 num = nx * (b.field(18) - l.ox) + ny * (b.field(19) - l.oy) + nz * (b.field(20) - l.oz);
    const vfloat8 t = num / den;
    const vbool8 hit = inside & (den != zero) & (t >= vfloat8::broadcast(query.tmin)) & (t <= vfloat8::broadcast(query.tmax));
    const unsigned hits = hit.bits();
    if (hits == 0) continue;
    if (accept_block_hits(tree, leaf, first, hits, t, s0, s2, sum, query)) return true;
  }
  return false;
}

// The robust mode's test_leaf on the leaf's blocks: RobustIntersector::intersect for up to 8
// triangles at once, with the same float operations in the same order. The side filter rejects
// nearly all of them; a triangle that the line certainly crosses goes on with its vector distance
// to RobustIntersector::crossing, so that neither its record nor its robust record is loaded; the
// rest (uncertain sides, origins moved far, far_origin.h) go through the lane's intersector one by
// one. Either way in reference order, as the scalar test_leaf passes them. RAY is the lane's
// Plücker line.
template <class Q>
[[gnu::always_inline]] inline bool test_leaf_blocks_robust(const TreeRef& tree, const LeafBlocks& blocks,
                                                           format::Node leaf, const RobustIntersector& isect,
                                                           const float* ray, Q& query) {
  const uint32_t count = leaf.ref_count();
  if (count == 0) return false;
  const BlockLine l(ray);
  const vfloat8 zero = vfloat8::broadcast(0.0f), error = vfloat8::broadcast(kSideError);
  const vfloat8 derr = vfloat8::broadcast(kDistanceError);
  const vfloat8 oex = vfloat8::broadcast(isect.origin_error()[0]), oey = vfloat8::broadcast(isect.origin_error()[1]),
                oez = vfloat8::broadcast(isect.origin_error()[2]);
  const bool moved = isect.moved() != 0.0;
  const vfloat8 d_max = vfloat8::broadcast(isect.direction_max()), m_max = vfloat8::broadcast(isect.moment_max());
  const float* fields = blocks.fields.get() + size_t(leaf.first_ref) * kRecordFloats;
  const float* bounds = blocks.bounds.get() + size_t(leaf.first_ref) * 2;
  for (uint32_t first = 0; first < count; first += 8) {
    const LeafBlock b{fields, count, first};
    const vbool8 valid = b.valid();
    const vfloat8 s0 = b.side(l, 0), s1 = b.side(l, 1), s2 = b.side(l, 2);
    const vfloat8 edge_bound = vfloat8::loadu(bounds + count + first);
    const vfloat8 bound = error * (d_max * vfloat8::loadu(bounds + first) + m_max * edge_bound);
    const vfloat8 neg_bound = zero - bound;
    const vbool8 pos0 = s0 > bound, pos1 = s1 > bound, pos2 = s2 > bound;
    const vbool8 neg0 = s0 < neg_bound, neg1 = s1 < neg_bound, neg2 = s2 < neg_bound;
    const vbool8 maybe = and_not(valid, (pos0 | pos1 | pos2) & (neg0 | neg1 | neg2));
    if (maybe.bits() == 0) continue;  // most blocks: every triangle certainly missed
    unsigned certain = 0;
    alignas(32) float t_v[8], err_v[8], s_v[3][8];
    if (!moved) {
      // RobustIntersector::float_distance.
      const vfloat8 nx = b.field(21), ny = b.field(22), nz = b.field(23), v0x = b.field(18), v0y = b.field(19),
                    v0z = b.field(20);
      const vfloat8 thin = vfloat8::broadcast(kThinNormal) * edge_bound * edge_bound;
      const vfloat8 nax = abs(nx) + thin, nay = abs(ny) + thin, naz = abs(nz) + thin;
      const vfloat8 num = nx * (v0x - l.ox) + ny * (v0y - l.oy) + nz * (v0z - l.oz), den = nx * l.dx + ny * l.dy + nz * l.dz;
      const vfloat8 num_err = derr * (nax * (abs(v0x) + oex) + nay * (abs(v0y) + oey) + naz * (abs(v0z) + oez));
      const vfloat8 den_err = derr * (nax * abs(l.dx) + nay * abs(l.dy) + naz * abs(l.dz));
      const vfloat8 t = num / den;
      const vfloat8 err = (num_err + abs(t) * den_err) / (abs(den) - den_err) * vfloat8::broadcast(1.0f + 8.0f * kUnitRoundoff) +
                          vfloat8::broadcast(kUnitRoundoff) * abs(t);
      const vbool8 clear = abs(den) > (den_err + den_err);
      select(clear, t, zero).store(t_v);
      select(clear, err, vfloat8::broadcast(kInfinity)).store(err_v);
      s0.store(s_v[0]);
      s1.store(s_v[1]);
      s2.store(s_v[2]);
      certain = maybe.bits() & ((pos0 & pos1 & pos2) | (neg0 & neg1 & neg2)).bits();
    }
    for (unsigned m = maybe.bits(); m != 0; m &= m - 1) {
      const int i = __builtin_ctz(m);
      const uint32_t record = tree.leaf_refs[leaf.first_ref + first + uint32_t(i)];
      Candidate c;
      bool crossed;
      if ((certain >> i) & 1u) {
        const float s[3] = {s_v[0][i], s_v[1][i], s_v[2][i]};
        crossed = isect.crossing(record, t_v[i], err_v[i], s, query.tmax, c);
      } else {
        crossed = isect.intersect(tree.triangles[record], record, query.tmin, query.tmax, c);
      }
      if (crossed && query.accept(c)) return true;
    }
  }
  return false;
}

// Lane K after its leaf (STOP: the leaf test ended the query): traverse_stack's end test, then its
// pop, skipping entries that start beyond the best hit. False when the ray is done.
template <class L, class Q>
[[gnu::always_inline]] inline bool pop_after_leaf(L& lanes, int k, bool stop, const Q& query) {
  if (stop) return false;
  const bool overlapping = (lanes.overlapping >> k) & 1u;
  if constexpr (kBoundedExit<Q>) {
    if (query.done_after_leaf(overlapping ? -kInfinity : lanes.t1[k], overlapping ? -kInfinity : lanes.t1_low[k])) return false;
  } else {
    if (query.done_after_leaf(overlapping ? -kInfinity : lanes.t1[k])) return false;
  }
  while (lanes.sp[k] > 0) {
    const int s = --lanes.sp[k];
    const StackEntry e = lanes.stacked(s, k);
    if (e.t0 <= query.tmax) {
      lanes.node[k] = int32_t(e.node);
      lanes.t0[k] = e.t0;
      lanes.t1[k] = e.t1;
      if constexpr (kBoundedExit<Q>) lanes.t1_low[k] = lanes.stack[s][k].t1_low;
      return true;
    }
  }
  return false;
}

// Lane K is at LEAF: traverse_stack's leaf code, then its pop. False when the ray is done.
template <class Isa, class Q, int kStack>
[[gnu::always_inline]] inline bool leaf_lane(const TreeRef& tree, const LeafBlocks* blocks,
                                             Lanes<Isa, Q, kStack>& lanes, int k, format::Node leaf) {
  Q& query = lanes.query_of(k);
  bool stop;
  if constexpr (Lanes<Isa, Q, kStack>::kRobust) {
    const RobustIntersector& isect = lanes.robust_of(k);
    stop = blocks ? test_leaf_blocks_robust(tree, *blocks, leaf, isect, lanes.plucker[k], query)
                  : test_leaf(tree, leaf, isect, query);
  } else {
    stop = blocks ? test_leaf_blocks(tree, *blocks, leaf, lanes.plucker[k], query)
                  : test_leaf(tree, leaf, PluckerIntersector::of_line(lanes.plucker[k]), query);
  }
  return pop_after_leaf(lanes, k, stop, query);
}

// The prefetches of a lane waiting at LEAF: the triangles its references name (after the
// references' own prefetch), or its whole block.
inline void prefetch_leaf_triangles(const TreeRef& tree, format::Node leaf) {
  const uint32_t* refs = tree.leaf_refs + leaf.first_ref;
  for (uint32_t i = 0, n = leaf.ref_count(); i < n; ++i) {
    const auto* t = reinterpret_cast<const char*>(tree.triangles + refs[i]);
    _mm_prefetch(t, _MM_HINT_T0);
    _mm_prefetch(t + sizeof(format::TriangleRecord) - 1, _MM_HINT_T0);  // a record spans two lines
  }
}

inline void prefetch_leaf_block(const LeafBlocks& blocks, format::Node leaf) {
  const auto* block = reinterpret_cast<const char*>(blocks.fields.get() + size_t(leaf.first_ref) * kRecordFloats);
  const size_t bytes = size_t(leaf.ref_count()) * kRecordFloats * sizeof(float);
  for (size_t at = 0; at < bytes; at += 64) _mm_prefetch(block + at, _MM_HINT_T0);
  _mm_prefetch(block + bytes - 1, _MM_HINT_T0);
}

// One inner-node step for the lanes in INNER: traverse_stack's inner loop body, lane-wise. HI is
// the marked word (node_children.h), LO the split.
template <class Isa, class Q, int kStack>
[[gnu::always_inline]] inline void inner_step(Lanes<Isa, Q, kStack>& lanes, typename Isa::vbool inner,
                                              typename Isa::vint node, typename Isa::vint lo, typename Isa::vint hi,
                                              typename Isa::vint axis) {
  using vfloat = typename Isa::vfloat;
  using vint = typename Isa::vint;
  using vbool = typename Isa::vbool;
  const vint one = vint::broadcast(1);
  const vbool x = axis == vint::broadcast(0), y = axis == one;
  auto on_axis = [&](const auto (&v)[3][Isa::kLanes]) __attribute__((always_inline)) {  // select_axis, per lane
    using V = std::conditional_t<std::is_same_v<std::remove_cvref_t<decltype(v[0][0])>, float>, vfloat, vint>;
    return select(x, V::load(v[0]), select(y, V::load(v[1]), V::load(v[2])));
  };
  const vfloat o = on_axis(lanes.o), inv_d = on_axis(lanes.inv_d), slack = on_axis(lanes.slack);
  const vbool parallel = inner & sign_lanes(on_axis(lanes.parallel));
  const vbool crossing = and_not(inner, parallel);
  const vfloat split = as_float(lo);
  const vint below = hi >> int(kMarkedChildShift), above = below + one;
  auto marked = [&](uint32_t bit) __attribute__((always_inline)) {
    return (hi & vint::broadcast(int32_t(bit))) == vint::broadcast(int32_t(bit));
  };
  const vbool empty_below = marked(kBelowEmptyBit), empty_above = marked(kAboveEmptyBit);
  const vfloat t0 = vfloat::load(lanes.t0), t1 = vfloat::load(lanes.t1);

  // Crossing lanes: t_split, its slack, near/far by the direction's sign.
  const vfloat t_split = (split - o) * inv_d;
  const vfloat delta = slack + abs(t_split) * vfloat::broadcast(kSplitSlack);
  const vfloat split_lo = t_split - delta, split_hi = t_split + delta;
  const vbool positive = inv_d > vfloat::broadcast(0.0f);
  const vint near_child = select(positive, below, above), far_child = select(positive, above, below);
  const vbool near_empty = (positive & empty_below) | and_not(empty_above, positive);
  const vbool far_empty = (positive & empty_above) | and_not(empty_below, positive);
  const vbool near_only = split_lo > t1;
  const vbool far_only = and_not(split_hi < t0, near_only);
  const vbool both = and_not(crossing, near_only | far_only);
  // Parallel lanes: the origin's side of the plane; in the plane, both children.
  const vbool origin_above = o > split;
  const vbool in_plane = and_not(parallel, (o < split) | origin_above);

  // Of two children on the path, an empty one is skipped, and nothing is pushed.
  const vbool skip_near = both & near_empty;  // straight to the far child
  const vbool push_both = and_not(both, near_empty | far_empty);
  const vbool push_plane = and_not(in_plane, empty_below | empty_above);
  vint next = select(far_only | skip_near, far_child, near_child);
  next = select(parallel, select(origin_above | (in_plane & empty_below), above, below), next);
  const vint sp = vint::load(lanes.sp);
  const vbool push = (sp < vint::broadcast(kStack)) & (push_both | push_plane);
  lanes.overlapping |= (push & push_plane).bits();
  constexpr bool kBounded = kBoundedExit<Q>;
  const vfloat t1_low = kBounded ? vfloat::load(lanes.t1_low) : t1;
  Isa::push(lanes.stack, sp, push, select(parallel, above, far_child), select(parallel, t0, max(t0, split_lo)), t1,
            t1_low);
  select(push, sp + one, sp).store(lanes.sp);
  select(inner, next, node).store(lanes.node);
  select(skip_near, max(t0, split_lo), t0).store(lanes.t0);
  select(and_not(both, skip_near), min(t1, split_hi), t1).store(lanes.t1);
  if constexpr (kBounded) select(and_not(both, skip_near), min(t1_low, split_lo), t1_low).store(lanes.t1_low);
}

// Leaf data (triangles and references) from which lanes wait for their leaves' memory: worth it
// only for trees far beyond the last-level cache (the lane idles a round or two per leaf).
constexpr size_t kWaitForLeavesBytes = size_t(64) << 20;

// kGroups groups of W lanes, stepped in turn: each round first issues every group's node loads,
// so that one group's memory latency overlaps the others' work.
//
// kWaitForLeaves: a lane that reaches a non-empty leaf first prefetches the leaf's references,
// one round later the triangles they name, and is tested one round after that, while the other
// lanes step on (with leaf blocks: prefetches the block, tested one round later).
template <class Isa, class Q, int kStack, bool kWaitForLeaves>
void trace_lanes(const TreeRef& tree, const LeafBlocks* blocks, const Ray* rays, Hit* hits, size_t count) {
  using vint = typename Isa::vint;
  using L = Lanes<Isa, Q, kStack>;
  constexpr int W = Isa::kLanes, kGroups = Isa::kGroups;
  static_assert(sizeof(format::Node) == 2 * sizeof(int32_t));
  auto owned = std::make_unique<L[]>(kGroups);  // value-initialised: see Lanes
  size_t next_ray = 0;
  RayFeed<Isa> feed;
  const Hit miss{kInfinity, kNoHit, 0.0f, 0.0f};
  auto refill = [&](L& lanes, int k) {  // lane K takes the next ray that enters the box
    while (feed.next == feed.size && next_ray < count) {
      const int n = int(std::min<size_t>(W, count - next_ray));
      feed_rays<L::kRobust>(tree, rays, hits, next_ray, n, miss, feed);
      next_ray += size_t(n);
    }
    if (feed.next < feed.size) {
      take_fed_ray(tree, rays, lanes, k, feed);
      lanes.live |= 1u << k;
    } else {
      lanes.live &= ~(1u << k);
    }
  };
  for (int g = 0; g < kGroups; ++g)
    for (int k = 0; k < W; ++k) refill(owned[g], k);

  const auto* nodes64 = reinterpret_cast<const long long*>(tree.nodes);  // a node: split/first_ref, bits
  struct Fetched {
    vint node, lo, hi;
  };
  auto fetch = [&](const L& lanes) __attribute__((always_inline)) {
    Fetched f;
    f.node = vint::load(lanes.node);
    Isa::fetch_nodes(nodes64, lanes.node, kWaitForLeaves ? lanes.stepping() : lanes.live, f.lo, f.hi);
    return f;
  };
  auto finish_leaf = [&](L& lanes, int k, format::Node node) __attribute__((always_inline)) {
    if (!leaf_lane(tree, blocks, lanes, k, node)) {  // a done ray makes room
      hits[lanes.ray_index[k]] = unmoved_hit(lanes.query_of(k).result(tree), lanes.moved[k]);
      refill(lanes, k);
    }
  };
  auto advance = [&](L& lanes, const Fetched& f) {
    const unsigned active = kWaitForLeaves ? lanes.stepping() : lanes.live;  // no lane waits otherwise
    const vint axis = f.hi & vint::broadcast(3);
    const unsigned leaf = active & (axis == vint::broadcast(int32_t(format::kLeafFlag))).bits();
    const unsigned inner = active & ~leaf;
    if (inner) inner_step(lanes, Isa::vbool::from_bits(inner), f.node, f.lo, f.hi, axis);
    if constexpr (kWaitForLeaves) {
      for (unsigned m = lanes.wait_triangles; m != 0; m &= m - 1) {  // second wait over
        const int k = __builtin_ctz(m);
        finish_leaf(lanes, k, lanes.waiting_leaf[k]);
      }
      for (unsigned m = lanes.wait_refs; m != 0; m &= m - 1)  // first wait over: prefetch the triangles
        prefetch_leaf_triangles(tree, lanes.waiting_leaf[__builtin_ctz(m)]);
      lanes.wait_triangles = lanes.wait_refs;
      lanes.wait_refs = 0;
    }
    if (leaf) {
      alignas(64) uint32_t words_lo[W], words_hi[W];  // first_ref, bits
      f.lo.store(words_lo);
      f.hi.store(words_hi);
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

// The kernel's entry (trace_range_avx2, trace_range_avx512): the instantiation for QUERY, the
// tree's stack size and the leaf wait.
template <class Isa>
void trace_range_lanes(const TreeRef& tree, const Ray* rays, Hit* hits, size_t count, Query query, bool robust,
                       LeafWait leaf_wait, const LeafBlocks* blocks) {
  const size_t leaf_bytes =
      size_t(tree.triangle_count) * sizeof(format::TriangleRecord) + size_t(tree.ref_count) * sizeof(uint32_t);
  const bool wait = leaf_wait == LeafWait::kOn || (leaf_wait == LeafWait::kBySize && leaf_bytes >= kWaitForLeavesBytes);
  with_stack_size(tree.max_depth, [&](auto stack_size) {
    constexpr int kStack = decltype(stack_size)::value;
    auto run = [&](auto q) {
      using Q = typename decltype(q)::type;
      wait ? trace_lanes<Isa, Q, kStack, true>(tree, blocks, rays, hits, count)
           : trace_lanes<Isa, Q, kStack, false>(tree, blocks, rays, hits, count);
    };
    if (robust) {
      query == Query::kAny ? run(RobustQueryFor<Query::kAny>{}) : run(RobustQueryFor<Query::kClosest>{});
    } else {
      query == Query::kAny ? run(QueryFor<Query::kAny>{}) : run(QueryFor<Query::kClosest>{});
    }
  });
}

}  // namespace
// The exported entry of one instruction set's kernel, as an ISA file defines it (Embree's
// per-width files: an include and the instantiations).
#define KDT_LANE_KERNEL_ENTRY(NAME, ISA)                                                                       \
  void NAME(const TreeRef& tree, const Ray* rays, Hit* hits, size_t count, Query query, LeafWait leaf_wait,   \
            const LeafBlocks* blocks, bool robust) {                                                          \
    if (!tree.marked_children) throw std::invalid_argument(#NAME ": the nodes must be marked (node_children.h)"); \
    trace_range_lanes<ISA>(tree, rays, hits, count, query, robust, leaf_wait, blocks);                          \
  }

}  // namespace kdt::tracer
