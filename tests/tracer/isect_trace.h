// The core's closest-hit trace with a chosen ray/triangle test (Isect, variants.h), one ray at a
// time on the stack traversal: trace_ray_with (trace.h) with the test chosen at run time, for the
// tests and bench/isect_variants.
#pragma once

#include <span>
#include <vector>

#include "tracer/core/moller_trumbore.h"
#include "tracer/core/plucker.h"
#include "tracer/core/trace.h"
#include "tracer/core/variants.h"
#include "tracer/core/watertight.h"

namespace kdt::test {

template <class Intersector, int kStack, bool kMarked>
tracer::Hit trace_closest_with(const tracer::TreeRef& tree, const tracer::Ray& ray) {
  tracer::NoCounters none;
  return tracer::trace_ray_with<tracer::Query::kClosest, kStack, kMarked, tracer::StackTraversal, Intersector>(tree, ray,
                                                                                                             none);
}

// Closest hits of RAYS in TREE (its own nodes or a marked copy) with the test ISECT.
inline void trace_closest(const tracer::TreeRef& tree, tracer::Isect isect, std::span<const tracer::Ray> rays,
                          std::span<tracer::Hit> hits) {
  using namespace tracer;
  auto run = [&]<class Intersector, bool kMarked>(auto stack) {
    constexpr int kStack = decltype(stack)::value;
    for (size_t i = 0; i < rays.size(); ++i) hits[i] = trace_closest_with<Intersector, kStack, kMarked>(tree, rays[i]);
  };
  auto with_test = [&]<bool kMarked>(auto stack) {
    switch (isect) {
      case Isect::kPlucker: return run.template operator()<PluckerIntersector, kMarked>(stack);
      case Isect::kMollerTrumbore: return run.template operator()<MollerTrumboreIntersector, kMarked>(stack);
      case Isect::kWatertight: return run.template operator()<WatertightIntersector, kMarked>(stack);
    }
  };
  with_stack_size(tree.max_depth, [&](auto stack) {
    if (tree.marked_children)
      with_test.template operator()<true>(stack);
    else
      with_test.template operator()<false>(stack);
  });
}

inline std::vector<tracer::Hit> trace_closest(const tracer::TreeRef& tree, tracer::Isect isect,
                                              std::span<const tracer::Ray> rays) {
  std::vector<tracer::Hit> hits(rays.size());
  trace_closest(tree, isect, rays, hits);
  return hits;
}

inline const char* isect_name(tracer::Isect isect) {
  switch (isect) {
    case tracer::Isect::kPlucker: return "plucker";
    case tracer::Isect::kMollerTrumbore: return "moller-trumbore";
    case tracer::Isect::kWatertight: return "watertight";
  }
  return "?";
}

}  // namespace kdt::test
