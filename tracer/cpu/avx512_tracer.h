// The CPU tracer's lane kernel with AVX-512: the lane driver (lane_driver.h) in 16 lanes per
// group, three groups per thread. The hits are bit-identical to trace_ray's
// (tests/tracer/test_wide_kernels.cpp).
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
// ROBUST: spec/ROBUST.md's exact answers (TREE needs its robust sections, BLOCKS their bounds).
void trace_range_avx512(const TreeRef& tree, const Ray* rays, Hit* hits, size_t count, Query query,
                        LeafWait leaf_wait = LeafWait::kBySize, const LeafBlocks* blocks = nullptr,
                      bool robust = false);

}  // namespace kdt::tracer
