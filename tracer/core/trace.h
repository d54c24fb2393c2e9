// The core's entry: one ray through one tree with the stack traversal and the Plücker test.
// CPU threads and the CUDA kernel both call trace_ray<Q, kStack, kMarked>; pick kStack with
// stack_size_for() / with_stack_size() from the tree's recorded maximum depth.
#pragma once

#include <cstdint>

#include "tracer/core/far_origin.h"
#include "tracer/core/hd.h"
#include "tracer/core/plucker.h"
#include "tracer/core/queries.h"
#include "tracer/core/ray.h"
#include "tracer/core/ray_setup.h"
#include "tracer/core/traverse_stack.h"
#include "tracer/core/tree_ref.h"

namespace kdt::tracer {

// kMarked must be TREE.marked_children (traverse_stack).
template <Query Q, int kStack, bool kMarked>
KDT_HD Hit trace_ray(const TreeRef& tree, const Ray& ray) {
  PreparedRay prepared = prepare_ray(ray);
  const double moved = prepared.valid && FarOriginTest(tree).far(prepared.o) ? move_far_origin(tree, prepared) : 0.0;
  const PluckerIntersector isect(tree, prepared);
  prepared.valid = prepared.valid && isect.usable();
  typename QueryFor<Q>::type query(moved_distance(ray.tmin, moved), moved_distance(ray.tmax, moved));
  traverse_stack<kStack, kMarked>(tree, prepared, isect, query);
  return unmoved_hit(query.result(tree), moved);
}

// The stack sizes instantiated: 32, 64, 128, 256 entries (format::kMaxTreeDepth is 255).
KDT_HD int stack_size_for(uint32_t max_depth) {
  return max_depth <= 32 ? 32 : max_depth <= 64 ? 64 : max_depth <= 128 ? 128 : 256;
}

// The stack size as a type, so that generic lambdas can take it: [&](auto k) { ... decltype(k)::value }.
template <int K>
struct StackSize {
  static constexpr int value = K;
};

// Calls F(StackSize<kStack>{}) with the smallest instantiated stack for MAX_DEPTH (host code: a
// back end picks its kernel or loop once per batch, not per ray).
template <class F>
decltype(auto) with_stack_size(uint32_t max_depth, F&& f) {
  switch (stack_size_for(max_depth)) {
    case 32: return f(StackSize<32>{});
    case 64: return f(StackSize<64>{});
    case 128: return f(StackSize<128>{});
    default: return f(StackSize<256>{});
  }
}

}  // namespace kdt::tracer
