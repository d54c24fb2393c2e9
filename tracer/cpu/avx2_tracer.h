// The CPU tracer's lane kernel for CPUs without AVX-512: the lane driver (lane_driver.h) in AVX2,
// 8 lanes per group. The hits are bit-identical to trace_ray's (tests/tracer/test_wide_kernels.cpp).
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
// do not pay (bench/LOG.md).
bool avx2_splits_vectors();

// Traces RAYS[0, COUNT) into HITS on the calling thread. Requires avx2_kernel_available().
// BLOCKS (optional, from make_leaf_blocks(TREE)): leaves are tested 8 triangles at a time.
// ROBUST: spec/ROBUST.md's exact answers (TREE needs its robust sections, BLOCKS their bounds).
void trace_range_avx2(const TreeRef& tree, const Ray* rays, Hit* hits, size_t count, Query query,
                      LeafWait leaf_wait = LeafWait::kBySize, const LeafBlocks* blocks = nullptr,
                      bool robust = false);

}  // namespace kdt::tracer
