// The CPU tracer's wide kernel: rays in AVX-512 lanes, three groups of 16 per thread stepped in
// turn (one group's node gathers overlap the others' work). The inner-node step of
// tracer/core/traverse_stack.h runs for all 16 lanes at once (same float operations in the same
// order, so the same decisions); each lane that reaches a leaf runs the core's own leaf code
// (Plücker test, query, stack pop) in scalar, or, given the tree's leaf blocks (leaf_blocks.h),
// the same Plücker test on 8 of the leaf's triangles at once; a lane whose ray is done takes the
// next ray.
// The hits are bit-identical to trace_ray's (tests/tracer/test_avx512_lanes.cpp checks that).
//
// Why: one ray at a time, every node visit waits on an unpredictable branch or, branch-free, on
// a ~25-cycle dependent chain; 16 independent rays per step hide that. Measured on 2 Zen 5 cores:
// 1.5-1.9x the scalar kernel on incoherent rays of the larger meshes, 0.7-1.1x on primary rays of
// the small ones (bench/RESULTS.md).
#pragma once

#include <cstddef>

#include "tracer/core/ray.h"
#include "tracer/core/tree_ref.h"
#include "tracer/cpu/leaf_blocks.h"
#include "tracer/cpu/leaf_wait.h"

namespace kdt::tracer {

// True when this CPU runs the wide kernel (AVX-512 F, DQ, BW, VL) and it was compiled in.
bool avx512_kernel_available();

// Traces RAYS[0, COUNT) into HITS on the calling thread. Requires avx512_kernel_available().
// BLOCKS (optional, from make_leaf_blocks(TREE)): leaves are tested 8 triangles at a time.
void trace_range_avx512(const TreeRef& tree, const Ray* rays, Hit* hits, size_t count, Query query,
                        LeafWait leaf_wait = LeafWait::kBySize, const LeafBlocks* blocks = nullptr);

}  // namespace kdt::tracer
