// What the two lane kernels (avx512_tracer.cpp, avx2_tracer.cpp) share that does not depend on
// their vector width: the scalar parts of a lane's leaf visit. Each kernel includes this inside
// its own `#pragma GCC target` region, and everything here has internal linkage, so that the two
// instruction sets' copies of these functions never merge at link time.
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "tracer/core/intersection.h"
#include "tracer/core/traverse_stack.h"  // StackEntry
#include "tracer/core/tree_ref.h"
#include "tracer/cpu/leaf_blocks.h"

namespace kdt::tracer {
namespace {

// The triangles of one 8-wide block test that passed it (bit i of HITS: the leaf's triangle
// FIRST + i, with distance T[i] and side products S0, S2, SUM), to the query one by one in
// reference order, each re-checked against the query's interval as it is then, exactly as the
// scalar loop of test_leaf would see them. True when the query ends the traversal.
template <class Q>
[[gnu::always_inline]] inline bool accept_block_hits(const TreeRef& tree, format::Node leaf, uint32_t first,
                                                     unsigned hits, __m256 t, __m256 s0, __m256 s2, __m256 sum,
                                                     Q& query) {
  alignas(32) float t_v[8], s0_v[8], s2_v[8], sum_v[8];
  _mm256_store_ps(t_v, t);
  _mm256_store_ps(s0_v, s0);
  _mm256_store_ps(s2_v, s2);
  _mm256_store_ps(sum_v, sum);
  for (unsigned m = hits; m != 0; m &= m - 1) {
    const int i = __builtin_ctz(m);
    if (!(t_v[i] >= query.tmin && t_v[i] <= query.tmax)) continue;  // an earlier one came nearer
    const float inv_sum = 1.0f / sum_v[i];
    const Candidate c{t_v[i], s2_v[i] * inv_sum, s0_v[i] * inv_sum, tree.leaf_refs[leaf.first_ref + first + uint32_t(i)]};
    if (query.accept(c)) return true;
  }
  return false;
}

// Lane K after its leaf (STOP: the leaf test ended the query): traverse_stack's end test, then its
// pop, skipping entries that start beyond the best hit. False when the ray is done.
template <class Lanes, class Q>
[[gnu::always_inline]] inline bool pop_after_leaf(Lanes& lanes, int k, bool stop, const Q& query) {
  if (stop || query.done_after_leaf(lanes.t1[k])) return false;
  while (lanes.sp[k] > 0) {
    const int s = --lanes.sp[k];
    const StackEntry e = lanes.stacked(s, k);
    if (e.t0 <= query.tmax) {
      lanes.node[k] = int32_t(e.node);
      lanes.t0[k] = e.t0;
      lanes.t1[k] = e.t1;
      return true;
    }
  }
  return false;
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

}  // namespace
}  // namespace kdt::tracer
