// Queries of the robust mode (spec/ROBUST.md): like queries.h, but a candidate's distance is an
// interval (Candidate::t_error) and the nearest is decided exactly where intervals overlap, ties
// going to the smaller face id. The traversal stops after a leaf only when the best hit lies
// certainly before the cell's exact exit: the cell's far distance is widened by the traversal's
// slacks, so it is narrowed here by twice as much.
#pragma once

#include "tracer/core/far_origin.h"
#include "tracer/core/hd.h"
#include "tracer/core/intersection.h"
#include "tracer/core/ray.h"
#include "tracer/core/robust.h"
#include "tracer/core/traverse_stack.h"
#include "tracer/core/tree_ref.h"
#include "tracer/core/vec.h"

namespace kdt::tracer {

// The ray's interval in the moved frame (far_origin.h), rounded outwards.
KDT_HD float moved_down(float t, double moved) {
  if (moved == 0.0) return t;
  const double x = double(t) - moved;
  const float f = float(x);
  return double(f) <= x ? f : nextafterf(f, -kInfinity);
}
KDT_HD float moved_up(float t, double moved) {
  if (moved == 0.0 || !(t < kInfinity)) return t;
  const double x = double(t) - moved;
  const float f = float(x);
  return double(f) >= x ? f : nextafterf(f, kInfinity);
}

// What both robust queries share: the intersector (for exact comparisons), the slacks, the result.
// Isect: RobustIntersector, or FilterOnlyIntersector (robust.h), whose queries give up on the ray
// (gave_up: its answer is void) where it or they would need an exact decision, and stop there.
template <class Isect>
struct RobustQueryBase {
  float tmin, tmax;         // moved frame; tmax shrinks to the best hit's upper bound
  float root_margin;        // traverse_stack widens the root interval by this (the largest slack)
  const Isect* isect;
  Candidate best;
  bool found;
  bool gave_up = false;     // FilterOnlyIntersector only

  KDT_HD RobustQueryBase(float t0, float t1, float slack, const Isect* i)
      : tmin(t0), tmax(min_f(t1, kFloatMax)), root_margin(slack), isect(i), best{}, found(false) {}

  // Whether the traversal ends on C, a mark of giving up (robust.h); notes it.
  KDT_HD bool gives_up_on(const Candidate& c) {
    if (!Isect::gave_up(c)) return false;
    gave_up = true;
    return true;
  }

  // In the moved frame, as every query's (far_origin.h's unmoved_hit takes it back).
  KDT_HD Hit result(const TreeRef& tree) const {
    if (!found) return Hit{kInfinity, kNoHit, 0.0f, 0.0f};
    return Hit{best.t, tree.face_id(best.record), best.u, best.v};
  }
};

template <class Isect = RobustIntersector>
struct RobustClosestQuery : RobustQueryBase<Isect> {
  using RobustQueryBase<Isect>::RobustQueryBase;

  KDT_HD bool accept(const Candidate& c) {
    if (this->gives_up_on(c)) return true;
    if (!this->found || nearer(c)) {
      this->best = c;
      this->found = true;
      this->tmax = min_f(c.t + c.t_error, kFloatMax);
    }
    return this->gave_up;
  }
  // A later cell holds no nearer hit once the best one lies before this cell's exact exit for
  // certain: before EXIT_LOW (traverse_stack's lower bound of it).
  KDT_HD bool done_after_leaf(float /*cell_far*/, float exit_low) const {
    return (this->found && this->best.t + this->best.t_error < exit_low) || this->gave_up;
  }

 private:
  KDT_HD bool nearer(const Candidate& c) {
    const Candidate& b = this->best;
    if (c.record == b.record) return false;
    if (c.t + c.t_error < b.t - b.t_error) return true;
    if (c.t - c.t_error > b.t + b.t_error) return false;
    if constexpr (Isect::kDefersExact) {  // overlapping intervals: only the exact order decides
      this->gave_up = true;
      return false;
    } else {
      const int order = this->isect->compare(c.record, b.record);
      return order < 0 || (order == 0 && this->isect->face_id(c.record) < this->isect->face_id(b.record));
    }
  }
};

template <class Isect = RobustIntersector>
struct RobustAnyQuery : RobustQueryBase<Isect> {
  using RobustQueryBase<Isect>::RobustQueryBase;
  KDT_HD bool accept(const Candidate& c) {
    if (this->gives_up_on(c)) return true;
    this->best = c;
    this->found = true;
    return true;
  }
  KDT_HD bool done_after_leaf(float, float) const { return this->found || this->gave_up; }
};

template <class Q>
inline constexpr bool kIsRobustQuery = requires(Q q) { q.isect; };

template <Query Q, class Isect = RobustIntersector>
struct RobustQueryFor;
template <class Isect>
struct RobustQueryFor<Query::kClosest, Isect> {
  using type = RobustClosestQuery<Isect>;
};
template <class Isect>
struct RobustQueryFor<Query::kAny, Isect> {
  using type = RobustAnyQuery<Isect>;
};

}  // namespace kdt::tracer
