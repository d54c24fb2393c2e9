// The core's entry: one ray through one tree with the stack traversal and the Plücker test.
// CPU threads and the CUDA kernel both call trace_ray<Q, kStack, kMarked>; pick kStack with
// stack_size_for() / with_stack_size() from the tree's recorded maximum depth. trace_ray_with
// takes the variant (spec/VARIANTS.md) and the counters as well.
#pragma once

#include <cstdint>

#include "tracer/core/all_hits.h"
#include "tracer/core/far_origin.h"
#include "tracer/core/hd.h"
#include "tracer/core/plucker.h"
#include "tracer/core/queries.h"
#include "tracer/core/ray.h"
#include "tracer/core/ray_counters.h"
#include "tracer/core/ray_setup.h"
#include "tracer/core/robust.h"
#include "tracer/core/robust_queries.h"
#include "tracer/core/traverse_restart.h"
#include "tracer/core/traverse_ropes.h"
#include "tracer/core/traverse_short_stack.h"
#include "tracer/core/traverse_stack.h"
#include "tracer/core/tree_ref.h"
#include "tracer/core/variants.h"

namespace kdt::tracer {

// A traversal as a type (kEntries: kShortStack's N), so that kernels instantiate each.
template <Traversal kTraversal, int kEntries = 0>
struct TraversalKind {
  static constexpr Traversal value = kTraversal;
  static constexpr int entries = kEntries;
};
using StackTraversal = TraversalKind<Traversal::kStack>;

// The traversal TRAV of TREE with RAY; kStack is the stack's size (the restarting walks' fallback).
template <class Trav, int kStack, bool kMarked, class Intersector, class QueryState, class Counters>
KDT_HD void traverse(const TreeRef& tree, const PreparedRay& ray, const Intersector& isect, QueryState& query,
                     Counters& counters) {
  if constexpr (Trav::value == Traversal::kRestart) {
    traverse_restart<kStack, kMarked>(tree, ray, isect, query, counters);
  } else if constexpr (Trav::value == Traversal::kShortStack) {
    traverse_short_stack<Trav::entries, kStack, kMarked>(tree, ray, isect, query, counters);
  } else if constexpr (Trav::value == Traversal::kRopes) {  // TREE's nodes in the file's order
    traverse_ropes<kMarked, kStack>(tree, ray, isect, query, counters);
  } else {
    static_assert(Trav::value == Traversal::kStack, "this traversal is not built into the core");
    traverse_stack<kStack, kMarked>(tree, ray, isect, query, counters);
  }
}

// kMarked must be TREE.marked_children (traverse_stack). Intersector: PluckerIntersector's
// interface (constructed from the tree and the prepared ray; usable(); intersect()).
template <Query Q, int kStack, bool kMarked, class Trav, class Intersector, class Counters>
KDT_HD Hit trace_ray_with(const TreeRef& tree, const Ray& ray, Counters& counters) {
  PreparedRay prepared = prepare_ray(ray);
  const double moved = prepared.valid && FarOriginTest(tree).far(prepared.o) ? move_far_origin(tree, prepared) : 0.0;
  const Intersector isect(tree, prepared);
  prepared.valid = prepared.valid && isect.usable();
  typename QueryFor<Q>::type query(moved_distance(ray.tmin, moved), moved_distance(ray.tmax, moved));
  traverse<Trav, kStack, kMarked>(tree, prepared, isect, query, counters);
  return unmoved_hit(query.result(tree), moved);
}

// The default variant, uncounted: the timed path.
template <Query Q, int kStack, bool kMarked>
KDT_HD Hit trace_ray(const TreeRef& tree, const Ray& ray) {
  NoCounters none;
  return trace_ray_with<Q, kStack, kMarked, StackTraversal, PluckerIntersector>(tree, ray, none);
}

// The same in robust mode (spec/ROBUST.md, tracer/core/robust.h): TREE must have its robust
// sections (TreeRef::robust); exact answers. With FilterOnlyIntersector (the GPU's first pass),
// *GAVE_UP tells whether the ray needed an exact decision: its hit is then void.
template <Query Q, int kStack, bool kMarked, class Isect = RobustIntersector>
KDT_HD Hit trace_ray_robust(const TreeRef& tree, const Ray& ray, bool* gave_up = nullptr) {
  PreparedRay prepared = prepare_ray(ray);
  const double moved = prepared.valid && FarOriginTest(tree).far(prepared.o) ? move_far_origin(tree, prepared) : 0.0;
  const Isect isect(tree, prepared, ray, moved);
  prepared.valid = prepared.valid && isect.usable();
  float slack = 0.0f;
  for (int a = 0; a < 3; ++a) slack = max_f(slack, split_slack(tree, prepared, a));
  typename RobustQueryFor<Q, Isect>::type query(moved_down(ray.tmin, moved), moved_up(ray.tmax, moved), slack, &isect);
  traverse_stack<kStack, kMarked>(tree, prepared, isect, query);
  if (gave_up) *gave_up = query.gave_up;
  return unmoved_hit(query.result(tree), moved);
}

// Every crossing of RAY in [tmin, tmax] (all_hits.h): returns their number and writes the KEEP
// nearest to HITS (sorted by (t, prim), the rest misses), FLAGS as in KDTHITS2. SCRATCH holds KEEP
// candidates. kRobust: exact (the tree must have its robust sections). kRecent: all_hits.h.
template <int kStack, bool kMarked, bool kRobust, int kRecent = kGpuRecentCrossings>
KDT_HD uint32_t trace_ray_all(const TreeRef& tree, const Ray& ray, Hit* hits, Candidate* scratch, int keep,
                              uint32_t& flags) {
  PreparedRay prepared = prepare_ray(ray);
  const double moved = prepared.valid && FarOriginTest(tree).far(prepared.o) ? move_far_origin(tree, prepared) : 0.0;
  float slack = 0.0f;
  for (int a = 0; a < 3; ++a) slack = max_f(slack, split_slack(tree, prepared, a));
  auto finish = [&](const auto& query) {
    for (int i = 0; i < keep; ++i)
      hits[i] = i < query.kept_count ? unmoved_hit(Hit{query.kept[i].t, tree.face_id(query.kept[i].record),
                                                       query.kept[i].u, query.kept[i].v},
                                                   moved)
                                     : Hit{kInfinity, kNoHit, 0.0f, 0.0f};
    flags = query.flags;
    return query.count;
  };
  if constexpr (kRobust) {
    const RobustIntersector isect(tree, prepared, ray, moved);
    prepared.valid = prepared.valid && isect.usable();
    AllHitsQuery<RobustOrder, kRecent> query(moved_down(ray.tmin, moved), moved_up(ray.tmax, moved), slack,
                                    RobustOrder{&isect}, scratch, keep);
    traverse_stack<kStack, kMarked>(tree, prepared, isect, query);
    return finish(query);
  } else {
    const PluckerIntersector isect(tree, prepared);
    prepared.valid = prepared.valid && isect.usable();
    AllHitsQuery<FastOrder, kRecent> query(moved_distance(ray.tmin, moved), moved_distance(ray.tmax, moved), slack,
                                  FastOrder{&tree}, scratch, keep);
    traverse_stack<kStack, kMarked>(tree, prepared, isect, query);
    return finish(query);
  }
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
