// Zero-area triangles, decided exactly.
#pragma once

#include "builder/triangle_soup.h"

namespace kdt::builder {

// True when a, b and c are collinear (including repeated points), decided with CGAL's exact
// predicate on the float coordinates: such a triangle has no area and no ray can hit it.
bool is_degenerate(const Vec3f& a, const Vec3f& b, const Vec3f& c);

}  // namespace kdt::builder
