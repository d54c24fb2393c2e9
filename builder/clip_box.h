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

// Counters of the fallback, for tests and profiling (per thread, not synchronised).
struct ClipCounters {
  unsigned long long calls = 0, exact_fallbacks = 0;
};
ClipCounters& clip_counters();

}  // namespace kdt::builder
