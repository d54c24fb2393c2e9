// The CPU tracer's wide kernel for CPUs without AVX-512: the same lane scheme as avx512_tracer.h
// in AVX2, 8 lanes per group. The inner-node step of tracer/core/traverse_stack.h runs for all
// lanes of a group at once (same float operations in the same order, so the same decisions);
// each lane that reaches a leaf runs the core's leaf code (Plücker test, query, stack pop) in
// scalar, or, given the tree's leaf blocks (leaf_blocks.h), the same Plücker test on 8 of the
// leaf's triangles at once; a lane whose ray is done takes the next ray.
// The hits are bit-identical to trace_ray's (tests/tracer/test_wide_kernels.cpp checks that).
//
// Why: one ray at a time, each node visit waits on an unpredictable branch and on a dependent
// load; several independent rays per step hide both (bench/RESULTS.md has the measurements).
#pragma once

#include <cstddef>

#include "tracer/core/ray.h"
#include "tracer/core/tree_ref.h"
#include "tracer/cpu/leaf_blocks.h"
#include "tracer/cpu/leaf_wait.h"

namespace kdt::tracer {

// True when this CPU runs the AVX2 kernel and it was compiled in.
bool avx2_kernel_available();

// True when this CPU executes 256-bit AVX instructions as two 128-bit halves: AMD Zen 1 and Zen+
// (family 17h below model 30h) and Hygon Dhyana (family 18h). On those the kernel's leaf blocks
// did not pay (2 Zen 1 cores: 0.8-1.0x); on full-width AVX2 they did (2 Zen 2 cores: 1.1-1.4x,
// bench/RESULTS.md).
bool avx2_splits_vectors();

// Traces RAYS[0, COUNT) into HITS on the calling thread. Requires avx2_kernel_available().
// BLOCKS (optional, from make_leaf_blocks(TREE)): leaves are tested 8 triangles at a time.
void trace_range_avx2(const TreeRef& tree, const Ray* rays, Hit* hits, size_t count, Query query,
                      LeafWait leaf_wait = LeafWait::kBySize, const LeafBlocks* blocks = nullptr);

}  // namespace kdt::tracer
