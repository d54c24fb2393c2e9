// The per-triangle records of the file: canonical Plücker edges, v0 and the normal.
#pragma once

#include <array>

#include "builder/triangle_soup.h"
#include "format/layout.h"

namespace kdt::builder {

// Record of triangle (a, b, c) relative to ORIGIN (format::SceneInfo::frame_origin), in units of
// 2^SCALE_LOG2 (format::RecordScale).
// Each edge's line is computed in double from its two endpoints taken in a canonical order
// (lexicographically smaller point first), rounded to float, and negated when the triangle
// runs the edge the other way; so the two triangles of a shared edge store the same bits up to
// sign. Negation is exact, so the ray's permuted inner products with the two copies are
// exact negatives of each other: no ray slips between two triangles through their edge.
format::TriangleRecord make_record(const Vec3f& a, const Vec3f& b, const Vec3f& c,
                                   const std::array<float, 3>& origin, int scale_log2 = 0);

}  // namespace kdt::builder
