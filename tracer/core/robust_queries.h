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
struct RobustQueryBase {
  float tmin, tmax;         // moved frame; tmax shrinks to the best hit's upper bound
  float root_margin;        // traverse_stack widens the root interval by this (the largest slack)
  const RobustIntersector* isect;
  Candidate best;
  bool found;

  KDT_HD RobustQueryBase(float t0, float t1, float slack, const RobustIntersector* i)
      : tmin(t0), tmax(min_f(t1, kFloatMax)), root_margin(slack), isect(i), best{}, found(false) {}

  // In the moved frame, as every query's (far_origin.h's unmoved_hit takes it back).
  KDT_HD Hit result(const TreeRef& tree) const {
    if (!found) return Hit{kInfinity, kNoHit, 0.0f, 0.0f};
    return Hit{best.t, tree.face_id(best.record), best.u, best.v};
  }
};

struct RobustClosestQuery : RobustQueryBase {
  using RobustQueryBase::RobustQueryBase;

  KDT_HD bool accept(const Candidate& c) {
    if (!found || nearer(c)) {
      best = c;
      found = true;
      tmax = min_f(best.t + best.t_error, kFloatMax);
    }
    return false;
  }
  // A later cell holds no nearer hit once the best one lies before this cell's exact exit for
  // certain: before EXIT_LOW (traverse_stack's lower bound of it).
  KDT_HD bool done_after_leaf(float /*cell_far*/, float exit_low) const {
    return found && best.t + best.t_error < exit_low;
  }

 private:
  KDT_HD bool nearer(const Candidate& c) const {
    if (c.record == best.record) return false;
    if (c.t + c.t_error < best.t - best.t_error) return true;
    if (c.t - c.t_error > best.t + best.t_error) return false;
    const int order = isect->compare(c.record, best.record);
    return order < 0 || (order == 0 && isect->face_id(c.record) < isect->face_id(best.record));
  }
};

struct RobustAnyQuery : RobustQueryBase {
  using RobustQueryBase::RobustQueryBase;
  KDT_HD bool accept(const Candidate& c) {
    best = c;
    found = true;
    return true;
  }
  KDT_HD bool done_after_leaf(float, float) const { return found; }
};

template <class Q>
inline constexpr bool kIsRobustQuery = requires(Q q) { q.isect; };

template <Query Q>
struct RobustQueryFor;
template <>
struct RobustQueryFor<Query::kClosest> {
  using type = RobustClosestQuery;
};
template <>
struct RobustQueryFor<Query::kAny> {
  using type = RobustAnyQuery;
};

}  // namespace kdt::tracer
