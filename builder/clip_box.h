// Exact clipping of a triangle to an axis-aligned box: the heart of "perfect splits".
#pragma once

#include <array>

#include "builder/triangle_soup.h"

namespace kdt::builder {

// A closed axis-aligned box with float corners (node boxes and triangle bounds).
struct Box3f {
  std::array<float, 3> lo, hi;
};

// Bounds of triangle (a, b, c) ∩ BOX, where BOX is closed (a triangle touching it only at an
// edge or a vertex intersects it). Returns false when the intersection is empty. Otherwise OUT is
// the exact bounding box of the intersection rounded outward to float: OUT.lo[k] is the largest
// float <= the exact minimum, OUT.hi[k] the smallest float >= the exact maximum. So OUT always
// contains the exact clipped polygon, lies inside BOX, and is the same whatever arithmetic found
// it (interval fast path or exact rationals), which keeps builds reproducible and testable.
bool clip_bounds(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Box3f& box, Box3f& out);

// A triangle straddling the plane at P on axis K (its clipped bounds have lo < P < hi), clipped
// to the children's boxes BELOW and ABOVE into PIECES[0] and [1]. Returns the children it goes
// to (bit 0 below, bit 1 above): those where its piece reaches off the plane; a piece empty or
// flat in the plane needs no reference (Wald & Havran). The one rule of every split.
inline unsigned straddler_pieces(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Box3f& below,
                                 const Box3f& above, int k, float p, Box3f pieces[2]) {
  unsigned children = 0;
  if (clip_bounds(a, b, c, below, pieces[0]) && pieces[0].lo[k] < p) children |= 1;
  if (clip_bounds(a, b, c, above, pieces[1]) && pieces[1].hi[k] > p) children |= 2;
  return children;
}

// Counters of the fallback, for tests and profiling (per thread, not synchronised).
struct ClipCounters {
  unsigned long long calls = 0, exact_fallbacks = 0;
};
ClipCounters& clip_counters();

}  // namespace kdt::builder
