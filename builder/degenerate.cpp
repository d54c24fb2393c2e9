#include "builder/degenerate.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace kdt::builder {

bool is_degenerate(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  const auto p = [](const Vec3f& v) { return K::Point_3(v[0], v[1], v[2]); };
  return CGAL::collinear(p(a), p(b), p(c));
}

}  // namespace kdt::builder
