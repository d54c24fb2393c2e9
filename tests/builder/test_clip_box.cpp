// clip_bounds against CGAL's exact triangle ∩ box construction.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "builder/clip_box.h"
#include "exact_oracle.h"

namespace {

using kdt::builder::Box3f;
using kdt::builder::clip_bounds;
using kdt::test::Tri;

// Allowed looseness of the interval pass: a few float ulps beyond the exact bound.
float ulps_away(float f, int n, float towards) {
  for (int i = 0; i < n; ++i) f = std::nextafter(f, towards);
  return f;
}

void check_against_exact(const Tri& t, const Box3f& box) {
  Box3f out;
  const bool ours = clip_bounds(t[0], t[1], t[2], box, out);
  // CGAL 5.5's Triangle_3 ∩ Iso_cuboid_3 construction returns points outside a box of zero
  // thickness; for such boxes the exact predicate alone is the reference.
  const bool flat = box.lo[0] == box.hi[0] || box.lo[1] == box.hi[1] || box.lo[2] == box.hi[2];
  if (flat) {
    REQUIRE(ours == kdt::test::exactly_intersects(t, box));
    for (int k = 0; k < 3; ++k) CHECK((ours ? out.lo[k] >= box.lo[k] && out.hi[k] <= box.hi[k] : true));
    return;
  }
  const auto exact = kdt::test::exact_clip_bounds(t, box);
  INFO("triangle (" << t[0][0] << "," << t[0][1] << "," << t[0][2] << ") (" << t[1][0] << "," << t[1][1]
                    << "," << t[1][2] << ") (" << t[2][0] << "," << t[2][1] << "," << t[2][2] << ")");
  REQUIRE(ours == exact.has_value());
  REQUIRE(ours == kdt::test::exactly_intersects(t, box));
  if (!ours) return;
  for (int k = 0; k < 3; ++k) {
    // The exact float floor (ceiling) of the exact bounds: conservative, inside the box, and one
    // ulp further would cut the polygon (the sweep classifies by these bounds: lo < p iff the
    // exact minimum is < p).
    CHECK(CGAL::Exact_rational(double(out.lo[k])) <= exact->lo[k]);
    CHECK(CGAL::Exact_rational(double(out.hi[k])) >= exact->hi[k]);
    CHECK(out.lo[k] >= box.lo[k]);
    CHECK(out.hi[k] <= box.hi[k]);
    CHECK(CGAL::Exact_rational(double(ulps_away(out.lo[k], 1, INFINITY))) > exact->lo[k]);
    CHECK(CGAL::Exact_rational(double(ulps_away(out.hi[k], 1, -INFINITY))) < exact->hi[k]);
  }
}

}  // namespace

TEST_CASE("clip_bounds agrees with CGAL's exact intersection on random triangles and boxes",
          "[clip]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (float offset : {0.0f, 1e6f}) {
    for (int i = 0; i < 2000; ++i) {
      Tri t;
      for (auto& v : t)
        for (auto& x : v) x = offset + u(rng);
      Box3f box;
      for (int k = 0; k < 3; ++k) {
        float a = offset + u(rng) * 0.7f, b = offset + u(rng) * 0.7f;
        box.lo[k] = std::min(a, b), box.hi[k] = std::max(a, b);
      }
      check_against_exact(t, box);
    }
  }
}

TEST_CASE("clip_bounds on boxes whose planes pass through triangle vertices", "[clip]") {
  // Kd-tree planes are clipped-bound coordinates, so planes through vertices are the rule.
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 2000; ++i) {
    Tri t;
    for (auto& v : t)
      for (auto& x : v) x = u(rng);
    Box3f box;
    for (int k = 0; k < 3; ++k) {
      const float a = t[rng() % 3][k], b = (rng() % 2) ? t[rng() % 3][k] : u(rng);
      box.lo[k] = std::min(a, b), box.hi[k] = std::max(a, b);
    }
    check_against_exact(t, box);
  }
}

TEST_CASE("clip_bounds on touching, flat, tiny and huge cases", "[clip]") {
  const Box3f unit{{0, 0, 0}, {1, 1, 1}};
  // Touches the box only at its corner (1,1,1).
  check_against_exact({{{1, 1, 1}, {2, 1, 3}, {1, 2, 4}}}, unit);
  // Touches only along the edge x = 1, y = 0.
  check_against_exact({{{1, 0, 0.25f}, {1, 0, 0.75f}, {2, -1, 0.5f}}}, unit);
  // Passes just outside the corner (the plane x + y + z = 3 + eps).
  check_against_exact({{{3.0000002f, 0, 0}, {0, 3.0000002f, 0}, {0, 0, 3.0000002f}}}, unit);
  // Lies in the face z = 1 and sticks out.
  check_against_exact({{{-1, 0.5f, 1}, {2, 0.25f, 1}, {0.5f, 3, 1}}}, unit);
  // Flat box (a split plane's own box) cut by a slanted triangle.
  check_against_exact({{{-1, -1, -1}, {2, 0.5f, 2}, {0.5f, 2, 0.3f}}}, Box3f{{0.5f, 0, 0}, {0.5f, 1, 1}});
  // Tiny triangle in a huge box, huge triangle through a tiny box.
  check_against_exact({{{0.5f, 0.5f, 0.5f}, {0.5f + 1e-6f, 0.5f, 0.5f}, {0.5f, 0.5f + 1e-6f, 0.5f}}},
                      Box3f{{-1e6f, -1e6f, -1e6f}, {1e6f, 1e6f, 1e6f}});
  check_against_exact({{{-1e6f, -1e6f, 0}, {1e6f, -1e6f, 1}, {0, 1e6f, -1}}},
                      Box3f{{0.1f, 0.1f, -1e-3f}, {0.1000001f, 0.1000001f, 1e-3f}});
  // Computed vertices whose exact coordinate is a float though their intervals are not points
  // (y = 3 * (1/3) = 1 where the edges cross x = 0): the bounds must still be exactly 1.
  check_against_exact({{{-1, 0, 0}, {2, 3, 0}, {2, 3, 1}}}, Box3f{{0, -5, -5}, {5, 5, 5}});
  check_against_exact({{{-1, 0, 0}, {2, -3, 0}, {2, -3, 1}}}, Box3f{{0, -5, -5}, {5, 5, 5}});
  // Far from the origin.
  check_against_exact({{{1e6f, 1e6f, 1e6f}, {1e6f + 1, 1e6f, 1e6f + 0.5f}, {1e6f, 1e6f + 1, 1e6f + 1}}},
                      Box3f{{1e6f + 0.25f, 1e6f, 1e6f}, {1e6f + 2, 1e6f + 0.5f, 1e6f + 2}});
}
