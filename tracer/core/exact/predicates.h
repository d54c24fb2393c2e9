// The exact decisions of spec/ROBUST.md on float inputs, by expansion arithmetic (expansion.h):
// the side of a ray on an edge with the simulation-of-simplicity rule for zeros, and comparisons
// of crossing distances with each other and with the ray's interval. Slow (hundreds to thousands
// of flops) and meant to run rarely: tracer/core/robust.h calls them only where its float filter
// cannot decide.
#pragma once

#include "tracer/core/exact/double_filter.h"
#include "tracer/core/exact/expansion.h"
#include "tracer/core/hd.h"

namespace kdt::tracer::exact {

using Sum = Expansion<96>;

struct P3 {
  float x, y, z;
};

// Adds SIGN * x * y * z (floats) exactly: x*y is exact in double, and times z two doubles.
template <class S>
KDT_HD void add_triple(S& s, float x, float y, float z, double sign) {
  s.add_product(sign * (double(x) * double(y)), double(z));
}

// Adds SIGN * det[a; b; c] (the rows; = a . (b x c)) exactly.
template <class S>
KDT_HD void add_det(S& s, P3 a, P3 b, P3 c, double sign) {
  add_triple(s, a.x, b.y, c.z, sign);
  add_triple(s, a.y, b.z, c.x, sign);
  add_triple(s, a.z, b.x, c.y, sign);
  add_triple(s, a.z, b.y, c.x, -sign);
  add_triple(s, a.x, b.z, c.y, -sign);
  add_triple(s, a.y, b.x, c.z, -sign);
}

// Adds SIGN * T * det[a; b; c] exactly (four factors: (x y) (z T), each pair exact in double).
template <class S>
KDT_HD void add_scaled_det(S& s, P3 a, P3 b, P3 c, float t, double sign) {
  auto term = [&](float x, float y, float z, double sg) {
    s.add_product(sg * (double(x) * double(y)), double(z) * double(t));
  };
  term(a.x, b.y, c.z, sign);
  term(a.y, b.z, c.x, sign);
  term(a.z, b.x, c.y, sign);
  term(a.z, b.y, c.x, -sign);
  term(a.x, b.z, c.y, -sign);
  term(a.y, b.x, c.z, -sign);
}

// S(a, b) = det[a - o, b - o, d], expanded by rows: det[a;b;d] - det[o;b;d] - det[a;o;d].
template <class S>
KDT_HD void add_side(S& s, P3 a, P3 b, P3 o, P3 d) {
  add_det(s, a, b, d, 1.0);
  add_det(s, o, b, d, -1.0);
  add_det(s, a, o, d, -1.0);
}

// The sign of ((a - b) x d) . (e, e^2, e^3) for infinitesimal e: the first nonzero component.
KDT_HD_RARE int perturbation_sign(P3 a, P3 b, P3 d) {
  // ((a - b) x d)_x = a_y d_z - b_y d_z - a_z d_y + b_z d_y, and cyclically; each product exact.
  const float av[3] = {a.x, a.y, a.z}, bv[3] = {b.x, b.y, b.z}, dv[3] = {d.x, d.y, d.z};
  for (int axis = 0; axis < 3; ++axis) {
    const int j = (axis + 1) % 3, k = (axis + 2) % 3;
    Sum s;
    s.add(double(av[j]) * double(dv[k]));
    s.subtract(double(bv[j]) * double(dv[k]));
    s.subtract(double(av[k]) * double(dv[j]));
    s.add(double(bv[k]) * double(dv[j]));
    if (const int sg = s.sign()) return sg;
  }
  return 0;
}

// The sign of S(a, b) for the ray (o, d), zeros resolved by simulation of simplicity; 0 only for
// an edge parallel to the ray. Expansion arithmetic throughout (the reference of side_sign).
KDT_HD_RARE int side_sign_exact(P3 a, P3 b, P3 o, P3 d) {
  Sum s;
  add_side(s, a, b, o, d);
  if (const int sg = s.sign()) return sg;
  return perturbation_sign(a, b, d);
}

// side_sign, its double stage first (double_filter.h): the expansion only where that is undecided.
KDT_HD_RARE int side_sign(P3 a, P3 b, P3 o, P3 d) {
  DoubleFilter f;
  add_side(f, a, b, o, d);
  if (const int sg = f.sign()) return sg;
  return side_sign_exact(a, b, o, d);
}

struct Triangle {
  P3 v0, v1, v2;
};

// Whether the line (o, d) crosses the inside of the triangle (a, b, c) by the sides' rule: the
// three edge sides nonzero and equal. By value and out of line, so that a device caller keeps
// its own state in registers (no address of it escapes into the call).
KDT_HD_RARE bool line_crosses(Triangle t, P3 o, P3 d) {
  const int a = side_sign(t.v0, t.v1, o, d);
  if (a == 0) return false;
  if (side_sign(t.v1, t.v2, o, d) != a) return false;
  return side_sign(t.v2, t.v0, o, d) == a;
}

// The numerator and denominator of a crossing's distance t = N / D:
//   N = det[v0 - o, v1 - o, v2 - o] = det[v0;v1;v2] - det[o;v1;v2] - det[v0;o;v2] - det[v0;v1;o],
//   D = d . ((v1 - v0) x (v2 - v0)) = det[v0;v1;d] + det[v1;v2;d] + det[v2;v0;d].

template <class S>
KDT_HD void add_numerator(S& s, const Triangle& t, P3 o, double sign) {
  add_det(s, t.v0, t.v1, t.v2, sign);
  add_det(s, o, t.v1, t.v2, -sign);
  add_det(s, t.v0, o, t.v2, -sign);
  add_det(s, t.v0, t.v1, o, -sign);
}

template <class S>
KDT_HD void add_denominator(S& s, const Triangle& t, P3 d, double sign) {
  add_det(s, t.v0, t.v1, d, sign);
  add_det(s, t.v1, t.v2, d, sign);
  add_det(s, t.v2, t.v0, d, sign);
}

template <class S>
KDT_HD void add_scaled_denominator(S& s, const Triangle& t, P3 d, float scale, double sign) {
  add_scaled_det(s, t.v0, t.v1, d, scale, sign);
  add_scaled_det(s, t.v1, t.v2, d, scale, sign);
  add_scaled_det(s, t.v2, t.v0, d, scale, sign);
}

// The sign of t - T for the crossing of triangle TRI by the ray (o, d) (its D must be nonzero:
// a crossed triangle's): sign(N - T D) * sign(D). 0 when t = T exactly. Expansions throughout.
KDT_HD_RARE int compare_distance_exact(const Triangle& tri, P3 o, P3 d, float bound) {
  Sum den;
  add_denominator(den, tri, d, 1.0);
  Sum diff;
  add_numerator(diff, tri, o, 1.0);
  if (bound != 0.0f) add_scaled_denominator(diff, tri, d, bound, -1.0);
  return diff.sign() * den.sign();
}

// compare_distance, its double stage first (double_filter.h).
KDT_HD_RARE int compare_distance(const Triangle& tri, P3 o, P3 d, float bound) {
  DoubleFilter fden, fdiff;
  add_denominator(fden, tri, d, 1.0);
  add_numerator(fdiff, tri, o, 1.0);
  if (bound != 0.0f) add_scaled_denominator(fdiff, tri, d, bound, -1.0);
  if (const int sd = fden.sign())
    if (const int sn = fdiff.sign()) return sn * sd;
  return compare_distance_exact(tri, o, d, bound);
}

// The sign of t_a - t_b for the crossings of triangles A and B by the ray (o, d):
// sign(N_a D_b - N_b D_a) * sign(D_a D_b).
KDT_HD_RARE int compare_distances(const Triangle& a, const Triangle& b, P3 o, P3 d) {
  Sum na, da, nb, db;
  add_numerator(na, a, o, 1.0);
  add_denominator(da, a, d, 1.0);
  add_numerator(nb, b, o, 1.0);
  add_denominator(db, b, d, 1.0);
  na.compress();
  da.compress();
  nb.compress();
  db.compress();
  Sum diff;
  for (int i = 0; i < na.n; ++i)
    for (int j = 0; j < db.n; ++j) diff.add_product(na.c[i], db.c[j]);
  for (int i = 0; i < nb.n; ++i)
    for (int j = 0; j < da.n; ++j) diff.add_product(-nb.c[i], da.c[j]);
  return diff.sign() * da.sign() * db.sign();
}

// The crossing distance N / D of the line (o, d) and the triangle's plane, N and D each rounded
// once to double (for a grazing crossing, whose float estimate says nothing).
KDT_HD_RARE double estimate_distance(Triangle t, P3 o, P3 d) {
  Sum n, den;
  add_numerator(n, t, o, 1.0);
  add_denominator(den, t, d, 1.0);
  return n.estimate() / den.estimate();
}

}  // namespace kdt::tracer::exact
