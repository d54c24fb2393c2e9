// Queries: what the traversal does with each accepted candidate. A query holds the acceptance
// interval, decides when the traversal may stop, and produces the Hit. New queries (all hits,
// k nearest, ...) are new structs with the same four members; the traversal does not change.
#pragma once

#include "tracer/core/hd.h"
#include "tracer/core/intersection.h"
#include "tracer/core/ray.h"
#include "tracer/core/tree_ref.h"
#include "tracer/core/vec.h"

namespace kdt::tracer {

// Nearest hit in [tmin, tmax].
struct ClosestHitQuery {
  float tmin, tmax;  // tmax shrinks to the best hit so far
  Candidate best;
  bool found;

  // TMAX is capped at the largest float: a distance that overflowed to inf is no hit.
  KDT_HD ClosestHitQuery(float t0, float t1) : tmin(t0), tmax(min_f(t1, kFloatMax)), best{}, found(false) {}
  // Returns true when the traversal must stop now.
  KDT_HD bool accept(const Candidate& c) {
    best = c;
    tmax = c.t;
    found = true;
    return false;
  }
  // After a leaf whose cell ends at CELL_FAR: no later cell can hold a nearer hit.
  KDT_HD bool done_after_leaf(float cell_far) const { return found && best.t <= cell_far; }
  KDT_HD Hit result(const TreeRef& tree) const {
    if (!found) return Hit{kInfinity, kNoHit, 0.0f, 0.0f};
    return Hit{best.t, tree.face_id(best.record), best.u, best.v};
  }
};

// Any hit in [tmin, tmax] (occlusion): the first one found ends the traversal.
struct AnyHitQuery {
  float tmin, tmax;
  Candidate best;
  bool found;

  KDT_HD AnyHitQuery(float t0, float t1) : tmin(t0), tmax(min_f(t1, kFloatMax)), best{}, found(false) {}
  KDT_HD bool accept(const Candidate& c) {
    best = c;
    found = true;
    return true;
  }
  KDT_HD bool done_after_leaf(float) const { return found; }
  KDT_HD Hit result(const TreeRef& tree) const {
    if (!found) return Hit{kInfinity, kNoHit, 0.0f, 0.0f};
    return Hit{best.t, tree.face_id(best.record), best.u, best.v};
  }
};

template <Query Q>
struct QueryFor;
template <>
struct QueryFor<Query::kClosest> {
  using type = ClosestHitQuery;
};
template <>
struct QueryFor<Query::kAny> {
  using type = AnyHitQuery;
};

}  // namespace kdt::tracer
