// Independent references for the builder tests: exact CGAL predicates and constructions on
// triangles and boxes, and a walk over the leaves of a built tree.
#pragma once

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Exact_rational.h>
#include <CGAL/intersections.h>

#include <array>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "builder/clip_box.h"
#include "format/kdt_file.h"

namespace kdt::test {

using builder::Box3f;
using builder::Vec3f;
using Tri = std::array<Vec3f, 3>;

// Exact predicate: does the closed box meet the triangle?
inline bool exactly_intersects(const Tri& t, const Box3f& b) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  const auto p = [](const Vec3f& v) { return K::Point_3(v[0], v[1], v[2]); };
  const K::Iso_cuboid_3 box(K::Point_3(b.lo[0], b.lo[1], b.lo[2]), K::Point_3(b.hi[0], b.hi[1], b.hi[2]));
  return CGAL::do_intersect(K::Triangle_3(p(t[0]), p(t[1]), p(t[2])), box);
}

// The vertices of triangle ∩ closed box (CGAL's exact construction: a point, a segment or a
// convex polygon), as exact rationals; empty when they do not meet.
using ExactPoint = std::array<CGAL::Exact_rational, 3>;
std::vector<ExactPoint> exact_clip_points(const Tri& t, const Box3f& b);

// Exact bounds of triangle ∩ closed box, as exact rationals; nullopt when empty.
struct ExactBounds {
  std::array<CGAL::Exact_rational, 3> lo, hi;
};
std::optional<ExactBounds> exact_clip_bounds(const Tri& t, const Box3f& b);

// Calls VISIT(leaf node index, leaf box, references) for every leaf, boxes from the scene box.
void for_each_leaf(const format::TreeData& tree,
                   const std::function<void(uint32_t, const Box3f&, std::span<const uint32_t>)>& visit);

// The SAH cost of a tree, computed here from its nodes: sum over inner nodes of K_T * area and
// over leaves of K_I * refs * area, areas relative to the root box.
double tree_sah_cost(const format::TreeData& tree, double traversal_cost, double intersection_cost);

// The kept triangles of a soup in record order (as build_tree keeps them).
std::vector<Tri> kept_triangles(const builder::TriangleSoup& soup, const format::TreeData& tree);

}  // namespace kdt::test
